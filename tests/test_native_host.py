"""The FMUs run in a native (C) FMI importer with no Python set up around it.

A small C host (tests/native/fmu_host.c) is compiled and run with a bare environment
(no PYTHONHOME, PYTHONPATH or virtualenv): the FMU's loader library must find libpython
and the packages from what the build recorded, start the interpreter, and give the same
values as fmpy does, and the host must exit cleanly.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import fmpy
import pytest

from conftest import ALL_UNITS, TESTS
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
