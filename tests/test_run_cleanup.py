"""A run cleans up after itself: each FMU is extracted once, every extraction folder is
removed at the end, and SIGTERM or SIGINT end a run as a failure does (results flushed,
FMUs freed, folders removed, one message, exit status 128 + the signal)."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

from conftest import REPO
from orchestrator import archive
from orchestrator.results import read_results
from orchestrator.run import load, simulate
from orchestrator.ssp import reader

PAIR = REPO / "ssp" / "oscillator_pair.ssp"


@pytest.mark.usefixtures("ssp_archives")
def test_each_fmu_is_extracted_once_per_run_and_every_folder_removed(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    extracted = []
    real = archive.extract

    def counting(source, *args, **kwargs):
        extracted.append(os.path.basename(source))
        return real(source, *args, **kwargs)

    monkeypatch.setattr(archive, "extract", counting)
    monkeypatch.setattr(reader, "extract", counting)
    system = load(PAIR)                 # a and b: one Oscillator.fmu; two dampers: one Damper.fmu
    result = simulate(system, stop_time=0.1)
    assert result.status == "completed", result.reason
    assert extracted == ["oscillator_pair.ssp", "Oscillator.fmu", "Damper.fmu"]
    assert [p for p in tmp_path.iterdir()] == [system.resources.path]   # the FMU's folder is gone
    system.resources.cleanup()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.usefixtures("ssp_archives")
def test_the_folders_are_removed_after_a_failed_run_too(tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    system = load(PAIR)
    result = simulate(system, stop_time=1.0, parameters={"a.fail_above": 0.5})
    assert result.status == "failed" and "component 'a' failed in fmi2DoStep" in result.reason
    assert [p for p in tmp_path.iterdir()] == [system.resources.path]
    system.resources.cleanup()


@contextlib.contextmanager
def _aerofmu(*argv, scratch=None, program=("-m", "orchestrator.cli")):
    """``aerofmu ARGV`` in a process of its own (temporary folders in ``scratch``), killed
    if it still runs at the end of the block."""
    process = subprocess.Popen(
        [sys.executable, *program, *map(str, argv)], cwd=REPO,
        env={**os.environ, **({"TMPDIR": str(scratch)} if scratch else {})},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        yield process
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()


def _until_stepping(process: subprocess.Popen, written) -> None:
    """Wait (at most 2 minutes) until ``written()``: rows on disk, the run is stepping."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None and not written():
        time.sleep(0.05)
    assert process.poll() is None, process.communicate()


@pytest.mark.usefixtures("ssp_archives")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_ends_a_run_as_a_failure_does(tmp_path, signum):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    output = tmp_path / "run.csv"
    with _aerofmu("run", PAIR, "--stop-time", "1e5", "--step", "1e-3", "--output", output, "--no-progress",
                  scratch=scratch) as process:
        _until_stepping(process, lambda: output.exists() and output.read_text().count("\n") > 10)
        assert len(list(scratch.iterdir())) == 3          # the .ssp and its two FMUs, unpacked
        process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=60)
    name = signal.Signals(signum).name
    assert process.returncode == 128 + signum, (stdout, stderr)
    assert "Traceback" not in stderr
    reached = re.match(r"interrupted at t = (\S+) s", stdout)
    assert reached and f"interrupted by {name}" in stdout, stdout
    results = read_results(output)                       # flushed: every row up to the signal
    assert len(results.time) > 10
    assert results.time[-1] == pytest.approx(float(reached.group(1)), rel=1e-5)   # printed to 6 digits
    assert list(scratch.iterdir()) == []                 # extraction folders removed


@pytest.mark.parametrize("suffix", [".h5", ".csv"])
def test_a_second_run_writing_the_same_output_is_refused_and_the_first_file_stays_whole(tmp_path, suffix):
    """Two runs writing one --output both exited 0 and left 17 rows of 10 001 (HDF5) or an
    unreadable CSV (issue 17, item 8): the second is refused before it runs."""
    output = tmp_path / f"same{suffix}"

    def start(stop_time):
        return _aerofmu("run", PAIR, "--stop-time", stop_time, "--step", "1e-3", "--output", output,
                        "--no-progress")

    with start("1e5") as first:
        _until_stepping(first, lambda: output.exists() and output.stat().st_size > 20000)
        with start("1") as second:
            out, err = second.communicate(timeout=120)
        assert second.returncode == 2, (out, err)
        assert err == f"aerofmu run: {output}: another run is writing these results; choose another output\n"
        assert first.poll() is None                       # the first goes on, undisturbed
        first.send_signal(signal.SIGTERM)
        stdout, stderr = first.communicate(timeout=60)
    assert first.returncode == 128 + signal.SIGTERM, (stdout, stderr)
    reached = float(re.match(r"interrupted at t = (\S+) s", stdout).group(1))
    results = read_results(output)                        # every row of the first run, in order
    assert results.time[0] == 0.0 and (np.diff(results.time) > 0).all()
    assert results.time[-1] == pytest.approx(reached, rel=1e-5)
    assert len(results.time) == round(results.time[-1] / 1e-3) + 1
    assert sorted(p.name for p in tmp_path.iterdir()) == [output.name]   # the lock file is gone


_STUCK = """
import sys, time
from orchestrator import master
step = master.Master.step
def stuck(self, h):            # a unit inside a call that does not return
    if self.time > 0.05:
        print("stuck", flush=True)
        time.sleep(1000)
    return step(self, h)
master.Master.step = stuck
from orchestrator.cli import main
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_second_signal_ends_a_run_stuck_inside_a_call_and_removes_its_folders(tmp_path, signum):
    """A FIFO named as a map hung fmi2ExitInitializationMode and SIGTERM, a second SIGTERM
    and SIGINT were ignored for over 10 minutes; SIGKILL then left 6 extraction folders
    (issue 17, item 7)."""
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    output = tmp_path / "run.h5"
    with _aerofmu("run", PAIR, "--stop-time", "10", "--output", output, "--no-progress",
                  scratch=scratch, program=("-c", _STUCK)) as process:
        assert process.stdout.readline() == "stuck\n"
        assert len(list(scratch.iterdir())) == 3          # the .ssp and its two FMUs, unpacked
        process.send_signal(signum)
        time.sleep(1.0)
        assert process.poll() is None                     # the first waits for the call to return
        process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=30)
    name = signal.Signals(signum).name
    assert process.returncode == 128 + signum, stderr
    assert stderr == (f"aerofmu run: interrupted by {name}, twice: a unit did not return from a call, so "
                      "the run ended at once (results up to the last flush kept)\n")
    assert list(scratch.iterdir()) == []                 # extraction folders removed
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.h5", "tmp"]   # no lock file left
    read_results(output)                                 # a results file, whatever was flushed
