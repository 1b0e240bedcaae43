"""The FMUs run in a native (C) FMI importer with no Python set up around it.

A small C host (tests/native/fmu_host.c) is compiled and run with a bare environment
(no PYTHONHOME, PYTHONPATH or virtualenv): the FMU's loader library must find libpython
and the packages from what the build recorded, or else from the python3 on PATH, start
the interpreter, and give the same values as fmpy does, and the host must exit cleanly.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import fmpy
import pytest

from conftest import ALL_UNITS, REPO, TESTS
from fmus.toolkit.build import build_fmu
from helpers import new_instance, step_size
from orchestrator.archive import extract

HEADERS = Path(fmpy.__file__).parent / "c-code"


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    compiler = shutil.which("cc") or shutil.which("gcc")
    assert compiler, "a C compiler is needed (the build uses one for the loader too)"
    target = tmp_path_factory.mktemp("host") / "fmu_host"
    subprocess.run([compiler, "-O1", f"-I{HEADERS}", "-o", str(target), str(TESTS / "native" / "fmu_host.c"), "-ldl"],
                   check=True, capture_output=True, text=True)
    return target


@pytest.mark.parametrize("name, variable", [("Oscillator", "x"), ("StubEngine", "net_thrust"), ("Airframe", "altitude")])
def test_fmu_runs_in_a_native_host_without_any_python_environment(built, host, tmp_path, name, variable):
    reference = new_instance(built(name))
    h, steps = step_size(reference), 25
    vr = reference.vr(variable)[0]
    reference.initialize()
    expected = []
    for k in range(steps):
        reference.slave.doStep(k * h, h)
        expected.append(reference.get(variable)[0])
    md = reference.model_description
    reference.free()

    folder = extract(built(name), tmp_path / "unzipped")
    # it exits cleanly each time, after unloading the FMU and with the FMU still loaded
    for keep in ([], [], [], ["keep"], ["keep"]):
        done = subprocess.run([str(host), str(folder), md.coSimulation.modelIdentifier, md.guid,
                               str(steps), repr(h), str(vr), *keep],
                              env={"PATH": "/usr/bin:/bin"}, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr[-2000:]
        lines = done.stdout.split("\n")
        assert lines[steps] == "done"
        values = [float(line.split()[1]) for line in lines[:steps]]
        assert values == expected


EXPECTED = {  # FMI 2.0 statuses: 0 OK, 2 discard, 3 error; -1 no instance; 1 true
    "instantiate-wrong-guid": -1, "instantiate-model-exchange": -1,
    "dostep-instantiated": 3, "dostep-instantiated-message": 1, "getreal-instantiated": 3,
    "exit-without-enter": 3, "terminate-instantiated": 3, "setup": 0, "setup-again": 3,
    "setreal-nan": 3, "setreal-nan-message": 1, "setreal-unknown": 3,
    "enter": 0, "enter-again": 3, "exit": 0, "setreal-inf": 3, "setreal-output": 3,
    "setreal-fixed-parameter": 3, "setreal-fixed-parameter-message": 1,
    "getreal-unknown": 3, "getinteger-of-real": 3,
    "dostep-zero": 3, "dostep-negative": 3, "dostep-nan-time": 3, "dostep-inf-step": 3,
    "dostep-wrong-time": 3, "dostep-wrong-time-message": 1,
    "dostep": 0, "getreal": 0, "output-finite": 1,
    "get-state": 0, "state-size": 0, "serialize": 0, "serialize-wrong-size": 3,
    "deserialize-truncated": 3, "deserialize-bit-flipped": 3, "deserialize-bit-flipped-message": 1,
    "deserialize": 0, "deserialize-random": 3, "dostep-next": 0, "set-restored-state": 0,
    "dostep-after-restore": 0, "free-state": 0, "free-state-2": 0,
    "terminate": 0, "dostep-terminated": 3, "terminate-again": 3, "getreal-terminated": 0,
    "reset": 0, "setup-after-reset": 0, "enter-after-reset": 0, "exit-after-reset": 0,
    "dostep-after-reset": 0,
}


@pytest.mark.parametrize("name", sorted(ALL_UNITS))
def test_the_fmu_answers_a_native_host_with_the_statuses_fmi2_requires(built, host, tmp_path, name):
    md = fmpy.read_model_description(str(built(name)))
    variables = md.modelVariables
    real_input = next(v for v in variables if v.causality == "input" and v.type == "Real")
    real_output = next(v for v in variables if v.causality == "output" and v.type == "Real")
    fixed = next((v for v in variables if v.causality == "parameter" and v.variability == "fixed"
                  and v.type == "Real"), None)
    folder = extract(built(name), tmp_path / "unzipped")
    done = subprocess.run([str(host), str(folder), md.coSimulation.modelIdentifier, md.guid, "conformance",
                           repr(float(md.defaultExperiment.stepSize)), str(real_input.valueReference),
                           str(real_output.valueReference), str(fixed.valueReference if fixed else -1)],
                          env={"PATH": "/usr/bin:/bin"}, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.split("\n")
    assert lines[-2] == "done"
    got = dict(line.split() for line in lines[:-2])
    expected = {k: v for k, v in EXPECTED.items() if fixed or "fixed" not in k}
    assert {k: int(v) for k, v in got.items()} == expected


# ---------------------------------------------------------------------- finding Python
VENV_BIN = str(Path(sys.executable).parent)   # its python3 has numpy and scipy
LIBPYTHON = str(Path(sysconfig.get_config_var("LIBDIR")) / sysconfig.get_config_var("INSTSONAME"))


def _unrecorded(tmp_path_factory):
    """Every FMU with no interpreter recorded (as embedded in ssp/ or copied elsewhere):
    the registered and test units built so, and the FMUs inside ssp/*.ssp."""
    folder = tmp_path_factory.mktemp("unrecorded")
    fmus = {name: build_fmu(source, folder / name, record_python=False) for name, source in ALL_UNITS.items()}
    for archive in sorted((REPO / "ssp").glob("*.ssp")):
        with zipfile.ZipFile(archive) as ssp:
            for entry in ssp.namelist():
                if entry.endswith(".fmu"):
                    target = folder / f"{archive.stem}_{Path(entry).name}"
                    target.write_bytes(ssp.read(entry))
                    fmus[f"{archive.stem}/{Path(entry).stem}"] = target
    return fmus


@pytest.fixture(scope="module")
def unrecorded(tmp_path_factory, ssp_archives):
    return _unrecorded(tmp_path_factory)


def _run(host, fmu: Path, folder: Path, env: dict, steps: int = 5):
    md = fmpy.read_model_description(str(fmu))
    unzipped = extract(fmu, folder)
    output = next(v for v in md.modelVariables if v.causality == "output" and v.type == "Real")
    h = float(md.defaultExperiment.stepSize)
    done = subprocess.run([str(host), str(unzipped), md.coSimulation.modelIdentifier, md.guid, str(steps),
                           repr(h), str(output.valueReference)], env=env, capture_output=True, text=True,
                          timeout=120)
    return done, output.name, h


def test_every_fmu_runs_in_a_native_host_with_only_a_python3_on_path(unrecorded, host, tmp_path):
    # no interpreter recorded and no Python or AEROFMU variable: the loader asks the python3
    # on PATH for its libpython, home and site-packages, checks numpy and scipy, and the
    # FMU gives fmpy's values exactly (the same code in the same interpreter build)
    assert any("/" in name for name in unrecorded), "ssp/ embeds FMUs"
    for name, fmu in unrecorded.items():
        done, output, h = _run(host, fmu, tmp_path / name.replace("/", "_"), {"PATH": f"{VENV_BIN}:/usr/bin:/bin"})
        assert done.returncode == 0, (name, done.stderr[-2000:])
        reference = new_instance(fmu)
        reference.initialize()
        expected = []
        for k in range(5):
            reference.slave.doStep(k * h, h)
            expected.append(reference.get(output)[0])
        reference.free()
        assert [float(line.split()[1]) for line in done.stdout.split("\n")[:5]] == expected, name


def test_a_partial_setting_is_completed_from_the_interpreter_of_its_library(unrecorded, host, tmp_path):
    # AEROFMU_LIBPYTHON alone once failed with "No module named '_struct'": the home and
    # the packages are now asked from the interpreter the library belongs to
    done, _, _ = _run(host, unrecorded["Oscillator"], tmp_path, {"PATH": "/nonexistent", "AEROFMU_LIBPYTHON": LIBPYTHON})
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split("\n")[5] == "done"


def test_aerofmu_python_chooses_the_interpreter(unrecorded, host, tmp_path):
    done, _, _ = _run(host, unrecorded["Oscillator"], tmp_path, {"PATH": "/nonexistent",
                                                                 "AEROFMU_PYTHON": f"{VENV_BIN}/python3"})
    assert done.returncode == 0, done.stderr[-2000:]


@pytest.mark.parametrize("logging", ["on", "off"])
def test_without_a_suitable_python_instantiation_says_what_is_needed(unrecorded, host, tmp_path, logging):
    env = {"PATH": "/nonexistent"} | ({"FMU_HOST_LOGGING_OFF": "1"} if logging == "off" else {})
    done, _, _ = _run(host, unrecorded["Oscillator"], tmp_path, env)
    assert done.returncode == 3  # fmi2Instantiate returned NULL
    # one message through the host's logger (this host prints it as "[native status 3] ...")
    # and, when the host has logging off, also written to stderr by the FMU itself
    message = "aerofmu: cannot instantiate native: no Python interpreter found: put a python3"
    lines = done.stderr.splitlines()
    assert sum(line.startswith(f"[native status 3] {message}") for line in lines) == 1
    assert sum(line.startswith(message) for line in lines) == (1 if logging == "off" else 0)


def test_an_interpreter_without_numpy_and_scipy_is_named(unrecorded, host, tmp_path):
    bare = shutil.which("python3", path="/usr/bin:/bin")
    if bare is None or subprocess.run([bare, "-c", "import numpy, scipy"], capture_output=True).returncode == 0:
        pytest.skip("needs a python3 without numpy or scipy on this machine")
    done, _, _ = _run(host, unrecorded["Oscillator"], tmp_path, {"PATH": "/usr/bin:/bin"})
    assert done.returncode == 3
    assert f"the FMU needs numpy and scipy, but {bare} cannot import" in done.stderr


def test_a_second_instantiation_with_a_bad_resource_location_answers_null(built, host, tmp_path):
    # issue 17: the variable table was read only at the first fmi2Instantiate, so a second
    # one with a NULL location aborted the host, an empty, missing, unrelated or http one
    # crashed it, and another FMU's resources gave that FMU's class behind this table. Each
    # case runs in its own host process: a crash is a failed test, not a dead pytest.
    name, other = "Oscillator", "StubEngine"
    md = fmpy.read_model_description(str(built(name)))
    folder = extract(built(name), tmp_path / "unzipped")
    elsewhere = extract(built(other), tmp_path / "other")
    unrelated = tmp_path / "unrelated"
    unrelated.mkdir()
    (unrelated / "aerofmu_variables.txt").write_text("guid {0000}\n")
    cases = {
        "NULL": "NULL", "empty": "", "missing folder": f"file://{tmp_path}/missing/resources",
        "an unrelated folder": f"file://{tmp_path}", "a folder with another guid": f"file://{unrelated}",
        "http": "http://example.com/resources", "a relative path": "resources",
        "another FMU's resources": f"file://{elsewhere}/resources",
    }
    why = {"NULL": "is not a file:// URI", "empty": "is not a file:// URI", "http": "is not a file:// URI",
           "a relative path": "is not a file:// URI", "missing folder": "cannot read",
           "an unrelated folder": "cannot read", "a folder with another guid": "holds the resources of FMU {0000}",
           "another FMU's resources": "holds the resources of FMU"}
    for label, location in [*cases.items(), ("this FMU's own", f"file://{folder}/resources")]:
        done = subprocess.run([str(host), str(folder), md.coSimulation.modelIdentifier, md.guid, "second",
                               repr(float(md.defaultExperiment.stepSize)), "0", location],
                              env={"PATH": "/usr/bin:/bin"}, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, (label, done.returncode, done.stderr[-2000:])
        lines = done.stdout.split("\n")
        own = label == "this FMU's own"
        assert lines[:3] == [f"second {0 if own else -1}", "first-steps 0", "done"], label
        if not own:   # one logged reason
            refusals = [line for line in done.stderr.splitlines() if line.startswith("[second status 3]")]
            assert len(refusals) == 1 and why[label] in refusals[0], (label, done.stderr[-1500:])
            assert refusals[0].startswith("[second status 3] aerofmu: cannot instantiate second: "), label


# -------------------------------------------- a stale record (issue 21): checked, passed over
def test_a_stale_record_falls_through_to_python3_on_path_or_names_itself(built, host, tmp_path):
    from helpers import with_stale_python_record

    missing = "/nonexistent/venv/lib/python3.11/site-packages"
    stale = with_stale_python_record(built("Oscillator"), tmp_path / "Oscillator.fmu", missing)
    done, _, _ = _run(host, stale, tmp_path / "found", {"PATH": f"{VENV_BIN}:/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-2000:]
    done, _, _ = _run(host, stale, tmp_path / "none", {"PATH": "/nonexistent"})
    assert done.returncode == 3   # fmi2Instantiate returned NULL: the loader's message, no crash
    assert "no Python interpreter found" in done.stderr
    assert f"was not used: its packages folder {missing} does not exist" in done.stderr
    assert "ModuleNotFoundError" not in done.stderr
    done, _, _ = _run(host, stale, tmp_path / "chosen", {"PATH": "/nonexistent",
                                                          "AEROFMU_PYTHON": f"{VENV_BIN}/python3"})
    assert done.returncode == 0, done.stderr[-2000:]
