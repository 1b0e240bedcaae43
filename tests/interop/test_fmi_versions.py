"""FMI 1.0 and FMI 3.0 co-simulation components beside FMI 2.0 ones.

The body FMU (c/body.h) solves its own equation exactly over a step with its input held,
so every figure here is checked against a closed form: alone, x = x0 cos(w t) with
w = sqrt((k + c)/m); two bodies coupled by springs c (a starting at x0 = 1, b at rest)
move in the modes s = x_a + x_b = cos(w1 t), d = x_a - x_b = cos(w2 t), w1 = sqrt(k/m),
w2 = sqrt((k + 2c)/m).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.component import ComponentFailure
from orchestrator.master import Master, MasterOptions
from orchestrator.run import simulate
from orchestrator.results import read_results
from orchestrator.system import Component, Connection, System, SystemDefinitionError

K, C, M = 4.0, 9.0, 1.0


def pair(body, a: str, b: str) -> System:
    system = System("pair")
    system.components["a"] = Component("a", body(a), parameters={"stiffness": K, "coupling": C, "x0": 1.0})
    system.components["b"] = Component("b", body(b), parameters={"stiffness": K, "coupling": C})
    system.connections = [Connection("a", "x", "b", "x_other"), Connection("b", "x", "a", "x_other")]
    return system


def exact_a(t: float) -> float:
    w1, w2 = math.sqrt(K / M), math.sqrt((K + 2 * C) / M)
    return 0.5 * (math.cos(w1 * t) + math.cos(w2 * t))


def run(system: System, options: MasterOptions, stop: float) -> np.ndarray:
    """x_a at every communication point."""
    master = Master(system, options)
    try:
        master.initialize()
        trace = [master.value("a.x")]
        while master.time < stop - 1e-9:
            master.step()
            trace.append(master.value("a.x"))
        return np.array(trace)
    finally:
        master.close()


@pytest.mark.parametrize("version", ["1.0", "2.0", "3.0"])
def test_each_version_alone_follows_the_closed_form(body, version):
    system = System("alone")
    system.components["a"] = Component("a", body(version), parameters={"stiffness": 4.0, "x0": 1.0})
    master = Master(system, MasterOptions(step_size=0.01))
    try:
        master.initialize()
        for _ in range(100):
            master.step()
        # the step is solved exactly: only rounding separates x from cos(2 t) (1e-12 after 100 steps)
        assert master.value("a.x") == pytest.approx(math.cos(2.0), abs=1e-12)
        assert master.value("a.v") == pytest.approx(-2.0 * math.sin(2.0), abs=1e-12)
        master.sampled.read_outputs(master.time)
        values = dict(zip(master.sampled.names, master.sampled.values))
        assert values["a.steps"] == 100 and values["a.moving"] is True and values["a.label_out"] == "body"
    finally:
        master.close()


def test_mixed_versions_run_exactly_as_the_same_model_in_fmi2(body):
    """The coupling does not depend on the FMI version: FMI 1.0 + 3.0 equals 2.0 + 2.0 bit for bit."""
    options = MasterOptions(algorithm="jacobi", step_size=0.01)
    mixed = run(pair(body, "1.0", "3.0"), options, 1.0)
    same = run(pair(body, "2.0", "2.0"), options, 1.0)
    assert np.array_equal(mixed, same)
    assert len(mixed) == 101


def _error(system_versions, body, algorithm, H):
    trace = run(pair(body, *system_versions), MasterOptions(algorithm=algorithm, step_size=H), 1.0)
    return abs(trace[-1] - exact_a(1.0))


def test_jacobi_with_fmi1_and_fmi3_is_first_order_against_the_modes(body):
    # held inputs: the error halves with the step (ratio 2 within 15 %, the O(H^2) remainder)
    coarse, fine = (_error(("1.0", "3.0"), body, "jacobi", H) for H in (0.01, 0.005))
    assert 1.7 < coarse / fine < 2.3
    assert coarse < 0.05


def test_iterative_coupling_rolls_fmi3_states_back_and_is_second_order(body):
    # trapezoidal inputs iterated with rollback of the FMI 3.0 state: ratio 4 within 15 %
    coarse, fine = (_error(("3.0", "2.0"), body, "iterative", H) for H in (0.01, 0.005))
    assert 3.4 < coarse / fine < 4.6
    assert coarse < 0.1 * _error(("3.0", "2.0"), body, "jacobi", 0.01)


def test_adaptive_steps_with_fmi3_reject_and_retry(body):
    master = Master(pair(body, "3.0", "3.0"), MasterOptions(adaptive=True, step_size=0.05, rtol=1e-4))
    try:
        master.initialize()
        while master.time < 1.0 - 1e-9:
            master.step(min(master.step_size, 1.0 - master.time))
        assert master.statistics.rejected > 0          # the first 0.05 s step is far too large
        assert master.value("a.x") == pytest.approx(exact_a(1.0), abs=2e-3)
    finally:
        master.close()


@pytest.mark.parametrize("options", [MasterOptions(algorithm="iterative"), MasterOptions(adaptive=True)],
                         ids=["iterative", "adaptive"])
def test_rollback_schemes_are_refused_naming_the_fmi1_component(body, options):
    system = pair(body, "1.0", "2.0")
    with pytest.raises(SystemDefinitionError, match=r"which a \(FMI 1.0\) cannot do"):
        simulate(system, stop_time=0.1, options=options, progress=False)
    with pytest.raises(SystemDefinitionError, match="which a cannot do"):
        Master(system, options)


def test_checkpoints_are_refused_for_fmi1_before_anything_runs(body, tmp_path):
    with pytest.raises(SystemDefinitionError, match=r"checkpoints need fmi2SerializeFMUstate, which a \(FMI 1.0\)"):
        simulate(pair(body, "1.0", "3.0"), stop_time=1.0, checkpoint_at=[0.5], checkpoint_dir=tmp_path,
                 progress=False)


def test_fmi3_checkpoint_resumes_bit_identically(body, tmp_path):
    system = pair(body, "3.0", "2.0")
    options = MasterOptions(algorithm="gauss-seidel", step_size=0.01)
    whole = simulate(system, stop_time=1.0, options=options, output=tmp_path / "whole.csv", progress=False,
                     checkpoint_at=[0.5], checkpoint_dir=tmp_path)
    assert whole.status == "completed" and len(whole.checkpoints) == 1
    resumed = simulate(system, stop_time=1.0, options=options, output=tmp_path / "resumed.csv",
                       resume=whole.checkpoints[0], progress=False)
    assert resumed.status == "completed"
    first, second = read_results(tmp_path / "whole.csv"), read_results(tmp_path / "resumed.csv")
    assert np.array_equal(first.values[-len(second.time):], second.values)


@pytest.mark.parametrize("version", ["1.0", "3.0"])
def test_parameters_of_every_type_reach_fmi1_and_fmi3(body, version):
    system = System("typed")
    system.components["a"] = Component("a", body(version), parameters={
        "x0": 0.5, "enabled": False, "label": "hook", "period": 3})
    master = Master(system)
    try:
        master.initialize()
        for _ in range(7):
            master.step()
        master.sampled.read_outputs(master.time)
        values = dict(zip(master.sampled.names, master.sampled.values))
        assert master.value("a.x") == 0.5                     # enabled = false: it does not move
        assert values["a.label_out"] == "hook"                 # the String parameter
        assert values["a.phase"] == 1 + (7 // 3) % 2           # the Integer parameter
        assert values["a.moving"] is False
    finally:
        master.close()


@pytest.mark.parametrize("version", ["1.0", "3.0"])
def test_an_fmu_error_names_the_component_with_its_own_message(body, version):
    system = System("bad")
    system.components["a"] = Component("a", body(version), parameters={"mass": -1.0})
    master = Master(system)
    try:
        with pytest.raises(ComponentFailure, match="component 'a' failed in enterInitializationMode.*mass must be positive"):
            master.initialize()
    finally:
        master.close()
