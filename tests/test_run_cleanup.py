"""A run cleans up after itself: each FMU is extracted once, every extraction folder is
removed at the end, and SIGTERM or SIGINT end a run as a failure does (results flushed,
FMUs freed, folders removed, one message, exit status 128 + the signal)."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import time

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


@pytest.mark.usefixtures("ssp_archives")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_ends_a_run_as_a_failure_does(tmp_path, signum):
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    output = tmp_path / "run.csv"
    process = subprocess.Popen(
        [sys.executable, "-m", "orchestrator.cli", "run", str(PAIR), "--stop-time", "1e5", "--step", "1e-3",
         "--output", str(output), "--no-progress"],
        cwd=REPO, env={**os.environ, "TMPDIR": str(scratch)}, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:  # rows on disk: it is stepping
            if output.exists() and output.read_text().count("\n") > 10:
                break
            time.sleep(0.05)
        assert process.poll() is None, process.communicate()
        assert len(list(scratch.iterdir())) == 3          # the .ssp and its two FMUs, unpacked
        process.send_signal(signum)
        stdout, stderr = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
    name = signal.Signals(signum).name
    assert process.returncode == 128 + signum, (stdout, stderr)
    assert "Traceback" not in stderr
    reached = re.match(r"interrupted at t = (\S+) s", stdout)
    assert reached and f"interrupted by {name}" in stdout, stdout
    results = read_results(output)                       # flushed: every row up to the signal
    assert len(results.time) > 10
    assert results.time[-1] == pytest.approx(float(reached.group(1)), rel=1e-5)   # printed to 6 digits
    assert list(scratch.iterdir()) == []                 # extraction folders removed
