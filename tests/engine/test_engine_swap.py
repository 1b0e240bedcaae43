"""A Turbofan replaces a Turbojet in an SSP system (check-swap and --replace)."""

from __future__ import annotations

import pytest

from orchestrator.master import MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate
from orchestrator.swap import check_swap
from orchestrator.system import Component, Connection, System


def engine_on_a_mount(built) -> System:
    """A turbojet pushing a damped mount (the Oscillator test unit) with its net thrust."""
    system = System("engine_on_a_mount")
    system.components["engine"] = Component("engine", built("Turbojet"), parameters={"fuel_heating_value": 43.0e6})
    system.components["mount"] = Component("mount", built("Oscillator"),
                                           parameters={"x0": 0.0, "mass": 1.0e4, "stiffness": 1.0e6,
                                                       "damping": 2.0e5})
    system.connections = [Connection("engine", "net_thrust", "mount", "force")]
    return system


def test_a_turbofan_replaces_a_turbojet_and_the_system_runs(built, tmp_path):
    system = engine_on_a_mount(built)
    report = check_swap(system, "engine", built("Turbofan"))
    assert report.compatible, report.text()
    options = MasterOptions(step_size=0.02)
    results = {}
    for label, replace in (("turbojet", None), ("turbofan", {"engine": built("Turbofan")})):
        result = simulate(system, stop_time=1.0, options=options, replace=replace,
                          output=tmp_path / f"{label}.csv", record=["mount.*"])
        assert result.status == "completed", result.reason
        results[label] = read_results(tmp_path / f"{label}.csv")
    # both start at their cruise steady state, tuned to the same thrust (half the trim
    # thrust, 28 454 N) and holding it (to 1e-8), so the mount moves identically
    for label in results:
        assert results[label]["mount.x"][-1] > 0.005
    assert results["turbofan"]["mount.x"] == pytest.approx(results["turbojet"]["mount.x"], rel=1e-6, abs=1e-12)
