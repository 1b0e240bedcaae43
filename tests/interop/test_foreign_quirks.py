"""What FMUs of other tools do that this project's never do (issue 17, "Foreign FMUs
that other masters run"): units given by a declaredType, an FMI 3.0 component asking to
end the simulation, and FMI 1.0 model descriptions whose variable names repeat.

Each variant is the body FMU (c/body.h) built with another model description or a C
macro (``body_fmu.build_body``).
"""

from __future__ import annotations

import math
import re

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


_REPEATED = ('    <ScalarVariable name="{name}" valueReference="{vr}" causality="internal" '
             'variability="continuous"><Real/></ScalarVariable>\n')


@pytest.fixture
def repeating(tmp_path):
    """An FMI 1.0 body whose model description declares ``iex`` and ``iey`` twice each (as
    libcosimpy's dp-ship OSOM.fmu does with iepsi, iex, iey; fmpy's validation rejects it)."""
    description = body_fmu._fmi1_description("Body")
    extra = "".join(_REPEATED.format(name=name, vr=vr) for name, vr in
                    (("iex", 50), ("iey", 51), ("iex", 52), ("iey", 53)))
    description = description.replace("  </ModelVariables>", extra + "  </ModelVariables>", 1)
    return body_fmu.build_body("1.0", tmp_path, description=description)


def test_an_fmi1_fmu_repeating_unused_variable_names_runs_with_one_warning(repeating, tmp_path, caplog):
    from fmpy.validation import validate_fmu
    assert any("is not unique" in problem for problem in validate_fmu(str(repeating)))

    system = _alone(repeating)
    system.components["b"] = Component("b", repeating, parameters={"stiffness": 9.0, "x0": 1.0})
    output = tmp_path / "run.csv"
    with caplog.at_level("WARNING"):
        result = simulate(system, output=output, progress=False)
    assert result.ok, result.reason
    warnings = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert len(warnings) == 1, warnings                 # one per FMU, not per component
    assert re.fullmatch(r"Body1\.fmu/modelDescription\.xml declares variable names more than once, which FMI "
                        r"forbids: iex \(lines \d+, \d+\), iey \(lines \d+, \d+\); system 'alone' does not use "
                        r"them, so they are left out", warnings[0]), warnings[0]
    results = read_results(output)
    assert results["a.x"][-1] == pytest.approx(math.cos(2.0), abs=1e-12)    # the closed form
    assert results["b.x"][-1] == pytest.approx(math.cos(3.0), abs=1e-12)
    assert not [n for n in results.names if n.endswith((".iex", ".iey"))]


@pytest.mark.parametrize("use", ["parameter", "record"])
def test_a_system_using_a_repeated_variable_name_is_refused_naming_it(repeating, use):
    from orchestrator.system import SystemDefinitionError

    system = _alone(repeating)
    arguments = {"parameters": {"a.iex": 1.0}} if use == "parameter" else {"record": ["a.iex"]}
    with pytest.raises(SystemDefinitionError) as refused:
        simulate(system, progress=False, **arguments)
    message = str(refused.value)
    if use == "parameter":
        assert re.fullmatch(r"parameter a\.iex=1\.0: Body1\.fmu/modelDescription\.xml has no variable 'iex' "
                            r"\(it declares 'iex' 2 times, lines \d+, \d+: a repeated name is ambiguous, so the "
                            r"system may not use it\)", message), message
    else:
        assert message == "--record: nothing matches a.iex"
