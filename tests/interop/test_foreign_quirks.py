"""What FMUs of other tools do that this project's never do (issue 17, "Foreign FMUs
that other masters run"): units given by a declaredType, an FMI 3.0 component asking to
end the simulation, and FMI 1.0 model descriptions whose variable names repeat.

Each variant is the body FMU (c/body.h) built with another model description or a C
macro (``body_fmu.build_body``).
"""

from __future__ import annotations

import math

import pytest

from orchestrator.results import read_results
from orchestrator.run import simulate
from orchestrator.system import Component, System

from . import body_fmu


def _alone(fmu, **parameters) -> System:
    system = System("alone")
    system.components["a"] = Component("a", fmu, parameters={"stiffness": 4.0, "x0": 1.0, **parameters})
    system.stop_time = 1.0
    return system


@pytest.mark.parametrize("version, declared", [
    ("2.0", ('<Real unit="m"/></ScalarVariable>', '<Real declaredType="Length"/></ScalarVariable>',
             "<TypeDefinitions>", '<TypeDefinitions>\n    <SimpleType name="Length"><Real unit="m"/></SimpleType>')),
    ("3.0", ('variability="continuous" unit="m">', 'variability="continuous" declaredType="Length">',
             "<TypeDefinitions>", '<TypeDefinitions>\n    <Float64Type name="Length" unit="m"/>')),
])
def test_a_unit_from_a_declared_type_reaches_the_results_units_row(tmp_path, version, declared):
    """Reference-FMUs BouncingBall's ``h`` is in m through its declaredType; the units row
    was empty there (fmpy's ``variable.unit`` is None)."""
    old, new, types, with_length = declared
    description = {"2.0": body_fmu._fmi2_description, "3.0": body_fmu._fmi3_description}[version]("Body")
    first = description.index(old)           # the first Real with unit m: x (x_other and x0 keep theirs)
    description = description[:first] + new + description[first + len(old):]
    description = description.replace(types, with_length, 1)
    fmu = body_fmu.build_body(version, tmp_path, description=description)
    output = tmp_path / "run.csv"
    result = simulate(_alone(fmu), output=output, progress=False)
    assert result.ok, result.reason
    results = read_results(output)
    assert results.unit("a.x") == "m" and results.unit("a.v") == "m/s"
    assert results["a.x"][-1] == pytest.approx(math.cos(2.0), abs=1e-12)


def test_an_fmi3_component_asking_to_terminate_stops_the_run_naming_the_call(tmp_path):
    """terminateSimulation set by fmi3DoStep with status OK was reported as "failed in
    fmi2DoStep ... (status error)"."""
    fmu = body_fmu.build_body("3.0", tmp_path, defines={"BODY_TERMINATE_AFTER": "50"})
    output = tmp_path / "run.csv"
    result = simulate(_alone(fmu), output=output, progress=False, stop_time=1.0)
    assert result.status == "stopped" and result.ok
    # the 50th step (from t = 0.49 s) is the first to ask: the run ends at 0.49 s, its rows kept
    assert result.reason == ("component 'a' asked to end the simulation: fmi3DoStep from t = 0.49 s returned "
                             "terminateSimulation = true (status OK); the run ends there: "
                             "the body has taken its last step")
    assert result.time == pytest.approx(0.49, abs=1e-12)
    results = read_results(output)
    assert len(results.time) == 50 and results.time[-1] == pytest.approx(0.49, abs=1e-12)
