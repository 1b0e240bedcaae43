"""A moving throttle gives a smooth thrust (issue 18): at the default cruise (typical bleed
and offtake) the throttle ramps by 0.15 over 8 s, one 20 ms step at a time as an
autothrottle moves it. The thrust must rise monotonically (no change of direction) in
steps no larger than a few times the mean rise per step. Before the fix the turbofan's
thrust changed direction 26 times with steps up to 740 N (the turbojet 28 times, 5.8 kN):
the Jacobian was differenced from the input correction's approximate f(u)."""

from __future__ import annotations

import pytest

from fmus.engine.analysis import system_for
from fmus.engine.fmu import cruise_start
from fmus.engine.turbofan import Turbofan
from fmus.engine.turbojet import Turbojet

STEPS, RAMP = 400, 0.15


@pytest.mark.parametrize("name, engine_class", [("turbojet", Turbojet), ("turbofan", Turbofan)])
def test_a_throttle_ramp_gives_a_thrust_without_changes_of_direction(name, engine_class):
    p, t, mach, throttle, _, bleed, offtake = cruise_start(engine_class, f"{name}.toml")
    system = system_for(name)
    system.set_inputs(p, t, mach, throttle, 1.0, 0.0, bleed, offtake)
    system.trim()
    thrust = [system.outputs()[0]]
    for k in range(STEPS):
        system.set_inputs(p, t, mach, throttle + RAMP * (k + 1) / STEPS, 1.0, 0.0, bleed, offtake)
        system.step(0.02)
        thrust.append(system.outputs()[0])
    rises = [b - a for a, b in zip(thrust, thrust[1:])]
    changes = sum(1 for a, b in zip(rises, rises[1:]) if a * b < 0.0)
    assert changes == 0, (changes, min(rises))
    mean = (thrust[-1] - thrust[0]) / STEPS
    assert mean > 10.0                       # the ramp does raise the thrust (~18 N per step)
    assert max(rises) < 2.0 * mean, (max(rises), mean)
