"""Extrapolated inputs stay within the input's declared range (orchestrator/master.py)."""

from __future__ import annotations

from orchestrator.master import MasterOptions
from orchestrator.run import simulate
from orchestrator.system import Component, Connection, System


def test_an_input_extrapolated_past_its_bound_is_held_at_the_bound(built):
    """throttle = (1 + x) / 2 with x = cos(2 pi t) reaches 1 at t = 1 s exactly; the linear
    extrapolation to the middle of the next step would hand the engine 1.0005, which it
    refuses (its throttle is declared within [0, 1])."""
    system = System("peak")
    system.components["spring"] = Component("spring", built("Oscillator"))
    system.components["engine"] = Component("engine", built("StubEngine"))
    system.connections = [Connection("spring", "x", "engine", "throttle", factor=0.5, offset=0.5)]
    for extrapolation in (0, 1):
        result = simulate(system, stop_time=1.5, progress=False,
                          options=MasterOptions(algorithm="jacobi", step_size=0.01,
                                                extrapolation=extrapolation))
        assert result.status == "completed", (extrapolation, result.reason)
