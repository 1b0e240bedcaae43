"""``aerofmu doctor FMU``: what an FMU needs and whether a native host here can run it."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from fmus.toolkit.build import build_fmu
from orchestrator.cli import main

VENV_BIN = str(Path(sys.executable).parent)


@pytest.fixture(scope="module")
def unrecorded(tmp_path_factory):
    from conftest import TEST_UNITS

    return build_fmu(TEST_UNITS["Oscillator"], tmp_path_factory.mktemp("doctor"), record_python=False)


def doctor(path, capsys):
    status = main(["doctor", str(path)])
    out, err = capsys.readouterr()
    return status, out, err


def test_a_locally_built_fmu_uses_the_recorded_interpreter(built, capsys):
    status, out, _ = doctor(built("Oscillator"), capsys)
    assert status == 0
    assert "binary     aerofmu's native layer" in out
    assert "python     from=resources/aerofmu_python.cfg (recorded by the build)" in out
    assert "verdict    a native host here can run Oscillator.fmu" in out


def test_an_fmu_without_recorded_paths_finds_python3_on_path(unrecorded, capsys, monkeypatch):
    monkeypatch.setenv("PATH", f"{VENV_BIN}:/usr/bin:/bin")
    for name in ("AEROFMU_PYTHON", "AEROFMU_LIBPYTHON", "AEROFMU_PYTHONHOME", "AEROFMU_PYTHONPATH"):
        monkeypatch.delenv(name, raising=False)
    status, out, _ = doctor(unrecorded, capsys)
    assert status == 0, out
    assert "recorded   no interpreter paths" in out
    assert f"python     from={VENV_BIN}/python3 found on PATH" in out
    assert "python     libpython=" in out and "site-packages" in out


def test_without_python_it_says_what_is_needed(unrecorded, capsys, monkeypatch):
    monkeypatch.setenv("PATH", "/nonexistent")
    monkeypatch.delenv("AEROFMU_PYTHON", raising=False)
    monkeypatch.delenv("AEROFMU_LIBPYTHON", raising=False)
    status, out, _ = doctor(unrecorded, capsys)
    assert status == 1
    assert "python     cannot run: no Python interpreter found: put a python3" in out
    assert "verdict    a native host here cannot run Oscillator.fmu (see above)" in out


def test_a_bare_pythonfmu_fmu_is_recognised(foreign, capsys):
    status, out, _ = doctor(foreign("CrashingGain"), capsys)
    assert "binary     pythonfmu's bare wrapper: a native host needs LD_PRELOAD=<libpython>" in out
    assert status == 0  # the wrapper loads here; the variables are the user's part


@pytest.mark.parametrize("content", [None, b"not a zip"])
def test_a_file_that_is_not_an_fmu_is_refused_with_status_2(tmp_path, capsys, content):
    path = tmp_path / "thing.fmu"
    if content is not None:
        path.write_bytes(content)
    status, out, err = doctor(path, capsys)
    assert status == 2 and not out
    assert err.startswith(f"aerofmu doctor: {path}: ") and err.count("\n") == 1


# ------------------------------------------------------------ a stale record (issue 21)
STALE = "/nonexistent/venv/lib/python3.11/site-packages"
PYTHON_VARIABLES = ("AEROFMU_PYTHON", "AEROFMU_LIBPYTHON", "AEROFMU_PYTHONHOME", "AEROFMU_PYTHONPATH")


@pytest.fixture
def stale(built, tmp_path):
    from helpers import with_stale_python_record

    return with_stale_python_record(built("Oscillator"), tmp_path / "Oscillator.fmu", STALE)


def test_a_stale_record_is_passed_over_for_python3_on_path(stale, capsys, monkeypatch):
    # the venv the build recorded is gone: the record is checked like any candidate and
    # the python3 on PATH is used, with the reason the record was not
    monkeypatch.setenv("PATH", f"{VENV_BIN}:/usr/bin:/bin")
    for name in PYTHON_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    status, out, _ = doctor(stale, capsys)
    assert status == 0, out
    assert f"python     from={VENV_BIN}/python3 found on PATH; the interpreter recorded by the build " \
           f"(resources/aerofmu_python.cfg) was not used: its packages folder {STALE} does not exist" in out


def test_a_stale_record_without_other_python_cannot_run_and_says_why(stale, capsys, monkeypatch):
    # doctor runs the loader's own checks: the verdict is the importers' (issue 21)
    monkeypatch.setenv("PATH", "/nonexistent")
    for name in PYTHON_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    status, out, _ = doctor(stale, capsys)
    assert status == 1, out
    assert "python     cannot run: no Python interpreter found: put a python3" in out
    assert f"was not used: its packages folder {STALE} does not exist" in out
    assert "verdict    a native host here cannot run Oscillator.fmu (see above)" in out


def test_aerofmu_python_beats_the_record(built, capsys, monkeypatch):
    for name in PYTHON_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("AEROFMU_PYTHON", f"{VENV_BIN}/python3")
    status, out, _ = doctor(built("Oscillator"), capsys)
    assert status == 0, out
    assert f"python     from=AEROFMU_PYTHON={VENV_BIN}/python3" in out
