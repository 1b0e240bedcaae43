"""Integer, Boolean, Enumeration and String connections and parameters.

They are exchanged at communication points and held over the next step, so the values a
component used in step j are its sources' values at t_j; the expected figures below are
that zero-order hold worked by hand on the body FMU's own closed-form step (c/body.h).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.master import Master, MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate
from orchestrator.swap import check_swap
from orchestrator.system import Component, Connection, System, SystemDefinitionError

H = 0.01


def gear_system(body, source="1.0", target="3.0", **connection) -> System:
    """a's Integer phase (1, 1, 1, 1, 1, 2, 2, ...: period 5) feeds b's Enumeration mode;
    b is pushed by 3 N (mass 2 kg, no springs) while mode = 2."""
    system = System("gears")
    system.components["a"] = Component("a", body(source), parameters={"period": 5, "x0": 1.0})
    system.components["b"] = Component("b", body(target), parameters={
        "stiffness": 0.0, "mass": 2.0, "drive": 3.0})
    system.connections = [Connection("a", "phase", "b", "mode", **connection)]
    return system


def hand_pushed(steps: int) -> tuple[float, float]:
    """b's x and v after ``steps`` steps with mode held at a's phase at each step's start."""
    x = v = 0.0
    for j in range(steps):
        a = 3.0 / 2.0 if 1 + (j // 5) % 2 == 2 else 0.0
        x, v = x + v * H + 0.5 * a * H * H, v + a * H
    return x, v


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_an_fmi1_integer_output_drives_an_fmi3_enumeration_input(body, algorithm):
    master = Master(gear_system(body), MasterOptions(algorithm=algorithm, step_size=H))
    try:
        master.initialize()
        for _ in range(23):
            master.step()
        x, v = hand_pushed(23)
        # the step is exact (constant force): rounding only
        assert master.value("b.x") == pytest.approx(x, abs=1e-14)
        assert master.value("b.v") == pytest.approx(v, abs=1e-14)
        assert v == pytest.approx(1.5 * H * 10)             # pushed in steps 5-9 and 15-19
        assert master.report()["notes"] == []                # every exchange settled at once
    finally:
        master.close()


def test_sampled_outputs_are_results_columns(body, tmp_path):
    result = simulate(gear_system(body, "2.0", "2.0"), stop_time=0.2, options=MasterOptions(step_size=H),
                      output=tmp_path / "gears.csv", progress=False)
    assert result.status == "completed", result.reason
    results = read_results(tmp_path / "gears.csv")
    phase, seen = results["a.phase"], results["b.mode_seen"]
    assert np.array_equal(phase, [1 + (k // 5) % 2 for k in range(21)])
    assert np.array_equal(seen, phase)      # mode_seen follows mode at once (feedthrough)
    assert np.array_equal(results["b.steps"], np.arange(21))
    assert np.array_equal(results["a.moving"], [0.0] + [1.0] * 20)   # v = 0 only at t = 0
    assert not any("label_out" in name for name in results.names)           # Strings are no columns
    assert "b.mode" not in results.names       # connected inputs are no columns (as for Real ones)
    assert results.metadata["string_outputs_at_start"]["a.label_out"] == "body"


@pytest.mark.parametrize("enabled", [True, False])
def test_a_boolean_output_holds_the_other_body(body, enabled):
    """a.moving -> b.hold: once a moves (from the first step on, if enabled), b stops."""
    system = System("brake")
    system.components["a"] = Component("a", body("2.0"), parameters={"x0": 1.0, "enabled": enabled})
    system.components["b"] = Component("b", body("3.0"), parameters={"x0": 1.0, "stiffness": 4.0})
    system.connections = [Connection("a", "moving", "b", "hold")]
    master = Master(system, MasterOptions(step_size=H))
    try:
        master.initialize()
        for _ in range(50):
            master.step()
        # held from t = H on: b keeps x = cos(2 H); never held: x = cos(2 t) (exact steps)
        expected = math.cos(2 * H) if enabled else math.cos(2 * 50 * H)
        assert master.value("b.x") == pytest.approx(expected, abs=1e-12)
    finally:
        master.close()


def test_a_string_output_feeds_a_string_input(body):
    system = System("labels")
    system.components["a"] = Component("a", body("1.0"), parameters={"label": "hook"})
    system.components["b"] = Component("b", body("3.0"))
    system.connections = [Connection("a", "label_out", "b", "tag_in")]
    master = Master(system)
    try:
        master.initialize()
        master.step()
        master.sampled.read_outputs(master.time)
        values = dict(zip(master.sampled.names, master.sampled.values))
        assert values["b.tag_in"] == "hook" and values["b.label_out"] == "hook"
    finally:
        master.close()


@pytest.mark.parametrize("start, end, message", [
    ("x", "mode", "type mismatch, Real output connected to Enumeration input"),
    ("label_out", "hold", "type mismatch, String output connected to Boolean input"),
    ("moving", "mode", "type mismatch, Boolean output connected to Enumeration input"),
])
def test_mismatched_types_are_refused(body, start, end, message):
    system = gear_system(body)
    system.connections = [Connection("a", start, "b", end)]
    with pytest.raises(SystemDefinitionError, match=message):
        Master(system)


def test_a_transformation_on_an_integer_signal_is_refused(body):
    with pytest.raises(SystemDefinitionError, match="applies to Real signals only, not Integer"):
        Master(gear_system(body, factor=2.0))


@pytest.mark.parametrize("target", ["3.0", "1.0"])    # FMI 1.0 items are numbered 1, 2 in order
@pytest.mark.parametrize("source, time, value", [("steps", 0.0, 0), ("next_step", 2 * H, 3)])
def test_a_value_outside_the_enumeration_fails_the_run_naming_connection_and_time(
        body, source, time, value, target):
    """steps is 0 at the start, next_step (steps + 1) reaches 3 after the second step: neither
    is an item of Mode (1, 2)."""
    system = gear_system(body, "2.0", target)
    system.connections = [Connection("a", source, "b", "mode")]
    result = simulate(system, stop_time=0.1, options=MasterOptions(step_size=H), progress=False)
    # the failing step is not accepted: the run reached the step before it
    assert result.status == "failed" and result.time == pytest.approx(max(0.0, time - H))
    assert result.reason == (f"component 'b' failed in fmi2SetInteger at t = {time:g} s (status error): "
                             f"connection a.{source} -> b.mode: {value} is not a value of the "
                             "enumeration (1, 2)")


def test_a_real_connection_keeps_its_transformation_beside_sampled_ones(body):
    system = gear_system(body)
    system.connections.append(Connection("a", "x", "b", "x_other", factor=-2.0, offset=0.25))
    master = Master(system, MasterOptions(algorithm="jacobi", step_size=H))
    try:
        master.initialize()
        master.step()
        assert master.value("b.x_other") == -2.0 * 1.0 + 0.25     # a.x at t = 0 (Jacobi)
    finally:
        master.close()


def test_feedthrough_carries_a_change_through_a_chain_at_the_same_instant(body):
    """a.phase -> b.mode, b.mode_seen (= mode, at once) -> c.mode: c sees a's phase of the
    same communication point, not the one before."""
    system = gear_system(body, "2.0", "3.0")
    system.components["c"] = Component("c", body("1.0"))
    system.connections.append(Connection("b", "mode_seen", "c", "mode"))
    master = Master(system, MasterOptions(step_size=H))
    try:
        master.initialize()
        for k in range(1, 13):
            master.step()
            master.sampled.read_outputs(master.time)
            values = dict(zip(master.sampled.names, master.sampled.values))
            assert values["c.mode_seen"] == values["a.phase"] == 1 + (k // 5) % 2, k
    finally:
        master.close()


@pytest.mark.parametrize("start, end, message", [
    ("x_other", "x_other", "x_other is not an output of a"),
    ("x", "v", "v is not an input of b"),
    ("nothing", "x_other", "nothing is not an output of a"),
    ("x", "nothing", "nothing is not an input of b"),
])
def test_a_connection_must_join_an_output_to_an_input(body, start, end, message):
    system = gear_system(body)
    system.connections = [Connection("a", start, "b", end)]
    with pytest.raises(SystemDefinitionError, match=f"connection a.{start} -> b.{end}: {message}"):
        Master(system)


def test_a_type_declared_on_one_end_only_is_left_to_the_fmus(body):
    from orchestrator.system import Connector

    system = gear_system(body)
    system.components["a"].connectors["phase"] = Connector("phase", "output", "Binary")
    Master(system).close()      # the FMUs' own types (Integer, Enumeration) are what counts


def test_a_type_the_master_does_not_couple_is_refused_naming_it(body):
    from orchestrator.system import Connector

    system = gear_system(body)
    system.components["a"].connectors["phase"] = Connector("phase", "output", "Binary")
    system.components["b"].connectors["mode"] = Connector("mode", "input", "Binary")
    with pytest.raises(SystemDefinitionError, match=r"connection a.phase -> b.mode: a.phase is of type "
                       r"Binary, which this master does not couple \(it couples Real, Integer, Boolean, "
                       r"Enumeration, String\)"):
        Master(system)


def test_string_values_are_read_as_text():
    from orchestrator.sampled import _text

    assert _text(b"caf\xc3\xa9") == "caf\u00e9" and _text(b"\xff") == "\ufffd"   # bad UTF-8 replaced
    assert _text(None) == ""                                               # a NULL fmi2String


def test_a_checkpoint_keeps_the_sampled_signals(body, tmp_path):
    options = MasterOptions(step_size=H)
    whole = simulate(gear_system(body, "2.0", "3.0"), stop_time=0.3, options=options, progress=False,
                     output=tmp_path / "whole.csv", checkpoint_at=[0.07], checkpoint_dir=tmp_path)
    resumed = simulate(gear_system(body, "2.0", "3.0"), stop_time=0.3, options=options, progress=False,
                       output=tmp_path / "rest.csv", resume=whole.checkpoints[0])
    assert resumed.status == "completed", resumed.reason
    a, b = read_results(tmp_path / "whole.csv"), read_results(tmp_path / "rest.csv")
    assert b.time[0] == pytest.approx(0.07)
    assert np.array_equal(a.values[-len(b.time):], b.values)


def test_a_component_may_be_swapped_for_another_fmi_version(body):
    report = check_swap(gear_system(body, "2.0", "2.0"), "b", body("3.0"))
    assert report.compatible, report.text()
    report = check_swap(gear_system(body, "2.0", "2.0"), "a", body("1.0"))
    assert report.compatible, report.text()
