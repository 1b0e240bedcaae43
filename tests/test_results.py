"""orchestrator.results: streamed CSV/HDF5 results, read back exactly, kept when killed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest

from conftest import REPO
from orchestrator.results import ResultsError, open_writer, read_results

FORMATS = ["csv", "h5", "hdf5"]
NAMES = ["airframe.altitude", "airframe.speed", "engine.thrust"]
UNITS = ["m", "m/s", None]


def _row(i: int) -> list[float]:
    # values with long decimal expansions, so that a lossy float format would show
    return [1000.0 + i / 3, 0.1 * i, -i * 1e-7 + 1 / 7]


@pytest.mark.parametrize("suffix", FORMATS)
def test_rows_read_back_bit_exact_with_names_units_and_metadata(tmp_path, suffix):
    path = tmp_path / f"run.{suffix}"
    metadata = {"system": "ssp/x.ssp", "step_size": 0.01}
    with open_writer(path, NAMES, UNITS, metadata=metadata) as writer:
        for i in range(5):
            writer.write(i * 0.01, _row(i))
    results = read_results(path)
    assert results.time.tolist() == [i * 0.01 for i in range(5)]
    assert results.names == NAMES
    assert results.units == UNITS
    assert results.metadata == metadata
    assert results["airframe.altitude"].tolist() == [1000.0 + i / 3 for i in range(5)]
    assert results.values.tolist() == [_row(i) for i in range(5)]
    assert results.unit("airframe.speed") == "m/s"


@pytest.mark.parametrize("suffix", FORMATS)
def test_decimation_keeps_the_first_and_every_nth_row(tmp_path, suffix):
    path = tmp_path / f"run.{suffix}"
    with open_writer(path, NAMES, UNITS, decimation=3) as writer:
        for i in range(10):
            writer.write(float(i), _row(i))
    # calls 0..9 -> rows 0, 3, 6, 9
    assert read_results(path).time.tolist() == [0.0, 3.0, 6.0, 9.0]


@pytest.mark.parametrize("suffix", FORMATS)
def test_non_finite_values_survive(tmp_path, suffix):
    path = tmp_path / f"run.{suffix}"
    with open_writer(path, NAMES, UNITS) as writer:
        writer.write(0.0, [np.nan, np.inf, -0.0])
    altitude, speed, thrust = read_results(path).values[0]
    assert np.isnan(altitude) and speed == np.inf and np.signbit(thrust)


def test_csv_reads_with_plain_numpy_and_documents_units_in_a_comment(tmp_path):
    path = tmp_path / "run.csv"
    with open_writer(path, NAMES, UNITS, metadata={"a": 1}) as writer:
        writer.write(0.5, _row(1))
    lines = path.read_text().splitlines()
    assert lines[:3] == ["time,airframe.altitude,airframe.speed,engine.thrust",
                         "# units: s,m,m/s,", '# metadata: {"a": 1}']
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    assert table.tolist() == [[0.5, *_row(1)]]


def test_hdf5_reads_with_plain_h5py(tmp_path):
    path = tmp_path / "run.h5"
    with open_writer(path, NAMES, UNITS, metadata={"a": 1}) as writer:
        writer.write(0.5, _row(1))
        writer.write(1.5, _row(2))
    with h5py.File(path, "r") as file:
        assert file["time"][:].tolist() == [0.5, 1.5]
        assert file["values"][:].tolist() == [_row(1), _row(2)]
        assert list(file.attrs["names"]) == NAMES
        assert list(file.attrs["units"]) == ["m", "m/s", ""]
        assert file.attrs["metadata"] == '{"a": 1}'


@pytest.mark.parametrize("suffix", ["csv", "h5"])
def test_rows_reach_disk_after_flush_seconds_without_close(tmp_path, suffix, monkeypatch):
    import orchestrator.results

    clock = [100.0]  # the writer's wall clock, moved by hand: no sleep, no slow-machine failure
    monkeypatch.setattr(orchestrator.results._time, "perf_counter", lambda: clock[0])
    path = tmp_path / f"run.{suffix}"
    writer = open_writer(path, NAMES, UNITS, flush_seconds=0.3)
    writer.write(0.0, _row(0))
    clock[0] += 0.29
    writer.write(1.0, _row(1))
    assert writer.rows_written == 0          # still buffered: fewer than 0.3 s went by
    clock[0] += 0.02
    writer.write(2.0, _row(2))               # the deadline passed: rows 0..2 go to disk
    assert writer.rows_written == 3
    if suffix == "csv":                      # HDF5 refuses a second open while writing
        assert read_results(path).time.tolist() == [0.0, 1.0, 2.0]
    writer.close()
    writer.close()                           # idempotent
    assert read_results(path).time.tolist() == [0.0, 1.0, 2.0]


_KILLED_RUN = textwrap.dedent("""
    import sys, time
    sys.path.insert(0, {repo!r})
    from orchestrator.results import open_writer
    writer = open_writer({path!r}, ["a.x", "a.y"], ["m", None], flush_seconds=0.05)
    for i in range(100):
        writer.write(i * 0.5, [i / 3, -i / 7])
    time.sleep(0.1)
    writer.write(100 * 0.5, [100 / 3, -100 / 7])    # past the deadline: rows 0..100 flushed
    print("flushed", writer.rows_written, flush=True)
    i = 101
    while True:                                      # go on until killed, flushing as we go
        writer.write(i * 0.5, [i / 3, -i / 7])
        i += 1
""")


@pytest.mark.parametrize("suffix", ["csv", "h5"])
def test_a_run_killed_with_sigkill_keeps_every_flushed_row(tmp_path, suffix):
    path = tmp_path / f"killed.{suffix}"
    child = subprocess.Popen([sys.executable, "-c", _KILLED_RUN.format(repo=str(REPO), path=str(path))],
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().split() == ["flushed", "101"]
        assert len(read_results(path).time) >= 101      # readable while the run goes on
        time.sleep(0.2)                      # let it flush a few more batches, maybe mid-write
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
        child.stdout.close()
    results = read_results(path)
    n = len(results.time)
    assert n >= 101
    i = np.arange(n)
    assert results.time.tolist() == (i * 0.5).tolist()
    assert results["a.x"].tolist() == (i / 3).tolist()
    assert results["a.y"].tolist() == (-i / 7).tolist()
    assert results.units == ["m", None]


@pytest.mark.parametrize("suffix", FORMATS)
def test_wrong_number_of_values_is_refused(tmp_path, suffix):
    with open_writer(tmp_path / f"run.{suffix}", NAMES, UNITS) as writer:
        with pytest.raises(ResultsError, match=r"2 values at t=0.5, expected 3"):
            writer.write(0.5, [1.0, 2.0])


def test_a_non_numeric_value_is_refused_at_the_next_flush_naming_the_times(tmp_path):
    writer = open_writer(tmp_path / "run.csv", NAMES, UNITS)
    writer.write(0.0, _row(0))
    writer.write(0.25, [1.0, "high", 3.0])
    with pytest.raises(ResultsError, match=r"between t=0.0 and t=0.25 .* not a number"):
        writer.close()


def test_unknown_suffix_is_refused_naming_the_path(tmp_path):
    path = tmp_path / "run.parquet"
    with pytest.raises(ResultsError, match=rf"{path}: unknown results format '.parquet'; use one of .csv"):
        open_writer(path, NAMES, UNITS)
    with pytest.raises(ResultsError, match=r"unknown results format"):
        read_results(tmp_path / "run.txt")


@pytest.mark.parametrize("suffix", ["csv", "h5"])
def test_non_writable_path_is_refused_naming_it(tmp_path, suffix):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    path = blocker / f"run.{suffix}"           # a folder that is a file
    with pytest.raises(ResultsError, match=rf"cannot write results to {path}"):
        open_writer(path, NAMES, UNITS)


@pytest.mark.parametrize("names, units, options, message", [
    (NAMES, UNITS[:2], {}, "3 names but 2 units"),
    (["a.x", "a.x"], ["m", "m"], {}, "names recorded twice: a.x"),
    (["time"], ["s"], {}, "'time' is always the first column"),
    ([], [], {}, "no names given"),
    (NAMES, UNITS, {"decimation": 0}, "decimation must be a whole number >= 1"),
    (NAMES, UNITS, {"metadata": {"f": object()}}, "metadata is not JSON-serialisable"),
])
def test_bad_arguments_are_refused(tmp_path, names, units, options, message):
    with pytest.raises(ResultsError, match=message):
        open_writer(tmp_path / "run.h5", names, units, **options)


def test_csv_refuses_a_name_with_a_comma(tmp_path):
    with pytest.raises(ResultsError, match=r"name 'a,b' holds a comma"):
        open_writer(tmp_path / "run.csv", ["a,b"], [None])


def test_write_after_close_is_refused(tmp_path):
    writer = open_writer(tmp_path / "run.csv", NAMES, UNITS)
    writer.close()
    with pytest.raises(ResultsError, match="after close"):
        writer.write(0.0, _row(0))


def test_unknown_variable_lists_close_matches(tmp_path):
    path = tmp_path / "run.csv"
    with open_writer(path, NAMES, UNITS) as writer:
        writer.write(0.0, _row(0))
    with pytest.raises(KeyError, match=r"no variable 'airframe.altitud'; close matches: airframe.altitude"):
        read_results(path)["airframe.altitud"]


def test_missing_file_is_refused(tmp_path):
    with pytest.raises(ResultsError, match="no such results file"):
        read_results(tmp_path / "absent.h5")


def test_files_that_are_not_results_are_refused_naming_them(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as file:
        file["time"] = [0.0, 1.0]
    with pytest.raises(ResultsError, match=rf"{other}: not a results file \(no values, names, units, metadata\)"):
        read_results(other)
    text = tmp_path / "text.h5"
    text.write_text("time,x\n")
    with pytest.raises(ResultsError, match=rf"{text}: not a readable HDF5 file"):
        read_results(text)
    csv = tmp_path / "other.csv"
    csv.write_text("t,x\n0,1\n")
    with pytest.raises(ResultsError, match=rf"{csv}: the first line must start with 'time,'"):
        read_results(csv)


@pytest.mark.parametrize("kept", [5000, 20000, 38000])
def test_a_truncated_hdf5_file_is_an_error_naming_it_not_zeros(tmp_path, kept, capsys):
    """The first bytes of a results file read (with swmr=True) as rows of zeros, and
    ``aerofmu plot`` drew them with exit status 0 (issue 17, item 9)."""
    from orchestrator.cli import main

    whole = tmp_path / "whole.h5"
    with open_writer(whole, NAMES, UNITS) as writer:
        for i in range(1001):
            writer.write(i * 0.01, _row(i))
    assert whole.stat().st_size > kept
    cut = tmp_path / "cut.h5"
    cut.write_bytes(whole.read_bytes()[:kept])
    with pytest.raises(ResultsError, match=rf"^{cut}: truncated or damaged HDF5 file \({kept} bytes of the "
                                           rf"{whole.stat().st_size} it records\)$"):
        read_results(cut)
    assert main(["plot", str(cut), "airframe.*"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"aerofmu plot: {cut}: truncated") and err.count("\n") == 1
    assert not cut.with_suffix(".png").exists()


def test_rows_of_zeros_after_the_first_are_damage(tmp_path):
    path = tmp_path / "zeros.h5"
    with open_writer(path, NAMES, UNITS) as writer:
        for i in range(3):
            writer.write(i * 0.01, _row(i))
    with h5py.File(path, "r+") as file:
        file["time"][2] = 0.0
    with pytest.raises(ResultsError, match=rf"{path}: damaged results file \(its times do not increase\)"):
        read_results(path)
