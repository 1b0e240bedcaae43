"""Bad arguments of every ``aerofmu`` command are refused before any work: one message
naming the argument or file, exit status 2, no traceback (``fmus/arguments.py``); failed
runs and refused swaps say so in one line with the ``aerofmu <command>:`` prefix.

The analysis commands' cases are those of issue 17, item 11, and a bound for every
count, duration and size argument (item 10).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO
from test_cli_errors import aerofmu  # noqa: F401  (the fixture: status, stdout, stderr in a scratch folder)

PAIR = REPO / "ssp" / "oscillator_pair.ssp"
#: the archives in ssp/ are build products (tests/conftest.py builds them when missing)
pytestmark = pytest.mark.usefixtures("ssp_archives")


def _not_toml(tmp_path: Path) -> Path:
    path = tmp_path / "structure.txt"
    path.write_text("[component]\n")
    return path


def _bad_toml(tmp_path: Path) -> Path:
    path = tmp_path / "structure.toml"
    path.write_text("this is = = not toml\n")
    return path


@pytest.mark.parametrize("argv, pattern", [
    # issue 17, item 11: "internal error" (exit 1) before
    ("airframe trim --altitude -50000", r"argument --altitude: '-50000' must be >= -1999"),
    ("airframe trim --altitude 1e6", r"argument --altitude: '1e6' must be <= 47350"),
    ("airframe trim --airspeed 0", r"argument --airspeed: '0' must be positive"),
    ("airframe trim --airspeed nan", r"argument --airspeed: 'nan' is not a finite number"),
    ("airframe trim --airspeed 400", r"^aerofmu airframe trim: --airspeed 400 m/s is Mach 1\.355 at 11000 m;"
                                     r" the airframe model is subsonic$"),
    ("airframe trim --fuel-mass -1", r"argument --fuel-mass: '-1' must be >= 0"),
    ("airframe trim --fuel-mass 1e9", r"^aerofmu airframe trim: --fuel-mass 1e\+09: .* exceed the tank capacity"),
    ("airframe trim --data /etc/passwd", r"^aerofmu airframe trim: --data /etc/passwd: not an aircraft data "
                                         r"file \(TOMLDecodeError"),
    ("airframe trim --data /dev/zero", r"^aerofmu airframe trim: --data /dev/zero: not a regular file$"),
    ("airframe trim --data /nonexistent.toml", r"--data /nonexistent\.toml: No such file or directory"),
    ("airframe trim --bank 95", r"argument --bank: '95' must be <= 89"),
    ("airframe stability --flight-path-angle inf", r"argument --flight-path-angle: 'inf' is not a finite"),
    ("airframe drag-curve --points 1000000000", r"argument --points: '1000000000' must be <= 1000"),
    ("airframe drag-curve --points 1", r"argument --points: '1' must be >= 2"),
    ("airframe drag-curve --from-speed 250 --to-speed 200", r"--from-speed 250 must be below --to-speed 200"),
    ("airframe performance --burn 1e6", r"--burn 1e\+06 kg is more than the \d+ kg of fuel on board"),
    ("airframe performance --tsfc -1", r"argument --tsfc: '-1' must be positive"),
    ("fuel schedule --points -3", r"argument --points: '-3' must be >= 2"),
    ("fuel schedule --points 0", r"argument --points: '0' must be >= 2"),
    ("fuel schedule --points 1000000000", r"argument --points: '1000000000' must be <= 1000"),
    ("fuel height-volume --tank nope", r"^aerofmu fuel height-volume: --tank 'nope': no such tank; the tanks are "),
    ("fuel height-volume --pitches 0,x", r"--pitches '0,x': 'x' is not a number"),
    ("fuel height-volume --pitches " + ",".join(["0"] * 51), r"--pitches: 51 pitches, more than 50"),
    ("fuel view --fill 2", r"argument --fill: '2' must be <= 1"),
    ("fuel view --pitch nan", r"argument --pitch: 'nan' is not a finite number"),
    ("structure modes --model /nonexistent.toml", r"^aerofmu structure modes: --model /nonexistent\.toml: "
                                                  r"No such file or directory$"),
    ("structure modes --model /tmp", r"^aerofmu structure modes: --model /tmp: not a regular file$"),
    ("structure modes --model {not_toml}", r"--model .*structure\.txt: neither a shipped structure \(aircraft_18"),
    ("structure components --model {bad_toml}", r"--model .*structure\.toml: structure file .*structure\.toml: "),
    ("structure modes --model /dev/zero", r"--model /dev/zero: not a regular file"),
    ("structure modes --count -1", r"argument --count: '-1' must be >= 1"),
    ("structure modes --count 0", r"argument --count: '0' must be >= 1"),
    ("engine transient --duration -1", r"argument --duration: '-1' must be positive"),
    ("engine transient --duration 1e9", r"argument --duration: '1e9' must be <= 600"),
    ("engine transient --to-throttle nan", r"argument --to-throttle: 'nan' is not a finite number"),
    ("engine transient --from-throttle 1.5", r"argument --from-throttle: '1\.5' must be <= 1"),
    ("engine operating-line --points 1000000000", r"argument --points: '1000000000' must be <= 1000"),
    ("engine operating-line --mach -1", r"argument --mach: '-1' must be >= 0"),
    ("engine map --altitude nan", r"argument --altitude: 'nan' is not a finite number"),
    ("flight-control response --time 1e9", r"argument --time: '1e9' must be <= 3600"),
    ("flight-control response --time 0", r"argument --time: '0' must be positive"),
    ("flight-control response --heading-step nan", r"argument --heading-step: 'nan' is not a finite number"),
    # issue 19: --stop-time 0 flew the whole flight and exited 0
    ("fly --stop-time 0", r"argument --stop-time: '0' must be positive"),
    ("fly --stop-time -5", r"argument --stop-time: '-5' must be positive"),
    # the run's counts
    (f"run {PAIR} --max-iterations 1000000000", r"argument --max-iterations: '1000000000' must be <= 10000"),
    (f"run {PAIR} --decimation 1000000000", r"argument --decimation: '1000000000' must be <= 100000000"),
    (f"run {PAIR} --checkpoint-at " + " ".join(f"0.{k:04d}" for k in range(1, 1002)),
     r"^aerofmu run: --checkpoint-at: 1001 checkpoint times, more than the limit of 1000$"),
    # issue 17, item 13
    (f"check-swap {PAIR} a=/nonexistent.fmu", r"^aerofmu check-swap: /nonexistent\.fmu: no such FMU file$"),
    (f"run {PAIR} --replace a=/nonexistent.fmu", r"^aerofmu run: replacing component 'a' by /nonexistent\.fmu: "
                                                 r"NOT compatible; problem: /nonexistent\.fmu: no such FMU file$"),
])
def test_bad_arguments_are_one_message_and_exit_2_before_any_work(aerofmu, tmp_path, monkeypatch, argv, pattern):
    import fmus.airframe.trim as trim_module
    import fmus.engine.analysis as engine_analysis
    import fmus.fuel.analysis as fuel_analysis
    import orchestrator.run as run_module

    def no_work(*_, **__):
        raise AssertionError("work started")

    for module, name in ((trim_module, "trim"), (engine_analysis, "throttle_step"),
                         (engine_analysis, "operating_line"), (fuel_analysis, "schedule"),
                         (run_module, "Master")):
        monkeypatch.setattr(module, name, no_work)
    argv = argv.format(not_toml=_not_toml(tmp_path), bad_toml=_bad_toml(tmp_path)).split()
    code, out, err = aerofmu(*argv)
    assert code == 2, (code, out, err)
    assert re.search(pattern, err, re.M), f"{pattern!r} not in {err!r}"
    assert err.count("\n") == 1, err                  # one message, one line (argparse's too)
    assert err.startswith(f"aerofmu {argv[0]}"), err


def test_a_failed_run_prints_its_reason_as_one_prefixed_line(aerofmu):
    code, out, err = aerofmu("run", PAIR, "--no-progress", "--param", "a.fail_above=0.5")
    assert code == 1
    assert "failed at t = " in out                   # the summary
    assert re.fullmatch(r"aerofmu run: component 'a' failed in fmi2DoStep at t = \S+ s \(status error\): "
                        r"a: doStep .*\n", err), err


def test_a_run_without_output_writes_results_named_in_the_summary(aerofmu, tmp_path):
    from orchestrator.results import read_results

    code, out, err = aerofmu("run", PAIR, "--no-progress", "--stop-time", "0.1")
    assert code == 0, err
    assert "  results: results/oscillator_pair.h5" in out.splitlines()
    assert len(read_results(tmp_path / "results" / "oscillator_pair.h5").time) == 11


def test_a_unit_refusing_its_parameters_is_one_line_without_a_source_location(tmp_path):
    """``aerofmu fly --fuel 1e9`` printed the FMU's logged error and the failure, both
    ending "(at slave.py:309)"."""
    process = subprocess.run(
        [sys.executable, "-m", "orchestrator.cli", "fly", "cruise", "--fuel", "1e9", "--out", str(tmp_path),
         "--no-progress"], cwd=tmp_path, capture_output=True, text=True, timeout=600,
        env={**os.environ, "PYTHONPATH": str(REPO)})
    assert process.returncode == 2, process.stderr
    assert process.stderr.count("\n") == 1, process.stderr
    assert process.stderr.startswith("aerofmu fly: ") and "initial_fuel_mass 1000000000.0 kg exceeds" \
        in process.stderr and "slave.py" not in process.stderr, process.stderr


def test_a_string_parameter_naming_a_device_fifo_or_folder_is_refused_before_anything_runs(
        aerofmu, tmp_path, monkeypatch):
    """``--param engine_1.compressor_map=/dev/zero`` read until MemoryError, a FIFO hung
    fmi2ExitInitializationMode (issue 17, item 7); the FMU refuses them too (tests/engine/
    test_maps.py), the master before any FMU is instantiated."""
    import orchestrator.run as run_module

    def no_master(*_, **__):
        raise AssertionError("instantiated")

    monkeypatch.setattr(run_module, "Master", no_master)
    fifo = tmp_path / "map.toml"
    os.mkfifo(fifo)
    system = REPO / "ssp" / "generic_transport_turbojet.ssp"
    for path in ("/dev/zero", fifo, tmp_path):
        code, out, err = aerofmu("run", system, "--no-progress", "--param", f"engine_1.compressor_map={path}")
        assert code == 2 and err == (f"aerofmu run: parameter engine_1.compressor_map='{path}': names {path}: "
                                     "not a regular file\n"), err


def test_an_output_or_report_that_is_a_fifo_is_refused_without_opening_it(aerofmu, tmp_path):
    for option, name in (("--output", "run.csv"), ("--report", "report.json")):
        fifo = tmp_path / name
        os.mkfifo(fifo)
        code, out, err = aerofmu("run", PAIR, "--no-progress", option, fifo)
        assert (code, err) == (2, f"aerofmu run: {option[2:]} {fifo}: not a regular file\n")
