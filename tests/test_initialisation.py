"""Initialisation of coupled FMUs: outputs read in initialisation mode are computed from
the start values, and the master never hands an input a placeholder value."""

from __future__ import annotations

from helpers import new_instance

from orchestrator.master import MasterOptions
from orchestrator.run import simulate
from orchestrator.system import Component, Connection, System


def test_outputs_read_in_initialisation_mode_are_computed_from_the_start_values(built):
    instance = new_instance(built("Oscillator"))
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    # x0 = 1 and stiffness 4 pi^2 (start values): x = 1, energy = k x^2 / 2
    x, energy = instance.get("x", "energy")
    assert x == 1.0 and abs(energy - 2.0 * 3.141592653589793 ** 2) < 1e-12
    instance.free()


def test_a_bounded_input_fed_by_an_upstream_output_gets_that_output_at_initialisation(built):
    """The StubEngine refuses an ambient pressure below 1 Pa: gathering its input from an
    output not read yet (0) would make its first step fail."""
    system = System("airframe_and_engine")
    # the engine first, so its inputs are gathered before the airframe's outputs are read
    system.components["engine"] = Component("engine", built("StubEngine"))
    system.components["airframe"] = Component("airframe", built("Airframe"))
    system.connections = [
        Connection("airframe", "ambient_pressure", "engine", "ambient_pressure"),
        Connection("airframe", "ambient_temperature", "engine", "ambient_temperature"),
        Connection("airframe", "mach", "engine", "mach"),
    ]
    result = simulate(system, stop_time=0.1, options=MasterOptions(step_size=0.02), progress=False)
    assert result.status == "completed", result.reason
