"""Steady states: the engine's state derivatives solved to zero (scipy ``root``, Newton-like).

For a governed spool speed N the unknowns are the fuel flow and every other state; the
speed equation's zero gives the fuel flow. Far from a known solution the solve follows a
short path (continuation) in corrected speed and inlet conditions from the design point.
"""

from __future__ import annotations

import math

from scipy.optimize import root

from .inlet import InletConditions
from .specification import NO_LOAD


class SteadyStateError(RuntimeError):
    """No steady state found (the message says where)."""


def solve_speed(engine, inlet: InletConditions, speed: float, guess=None, guess_fuel=None,
                tol: float = 1e-12, load=NO_LOAD):
    """(state, fuel flow) of the steady state with the governed spool at ``speed`` under
    ``load`` (customer bleed fraction, power offtake W)."""
    k = engine.speed_index
    scale = engine.state_scale
    wf_scale = engine.design_fuel_flow

    def unpack(z):
        y = [float(zi) * si for zi, si in zip(z, scale)]
        y[k] = speed
        return y, float(z[k]) * wf_scale

    def residual(z):
        y, wf = unpack(z)
        rates = engine.rates(y, inlet, wf, load)
        return [ri / si * ts for ri, si, ts in zip(rates, scale, engine.time_scales)]

    if guess is None:
        guess = engine.similar_state(inlet)
        guess[k] = speed
        guess_fuel = engine.design_fuel_flow * (inlet.pressure / engine.design_inlet.pressure) * (speed ** 3)
    z0 = [g / s for g, s in zip(guess, scale)]
    z0[k] = guess_fuel / wf_scale
    sol = root(residual, z0, method="hybr", options={"xtol": tol})
    y, wf = unpack(sol.x)
    if not (sol.success or max(abs(v) for v in sol.fun) < 1e-9) or not all(map(math.isfinite, y)) \
            or wf <= 0.0:
        raise SteadyStateError(f"no steady state at spool speed {speed:.4f} "
                               f"(P01 {inlet.pressure:.0f} Pa, T01 {inlet.temperature:.1f} K): "
                               f"{sol.message}")
    return y, wf


def steady_state(engine, inlet: InletConditions, corrected_speed: float, steps: int = 4,
                 load=NO_LOAD):
    """Steady state at relative corrected speed ``corrected_speed`` of the governed spool.

    Continuation from the design point: first to the inlet conditions at the design
    corrected speed (nearly a similarity transformation, ``steps`` steps), then along the
    speed in steps of at most 0.1; the ``load`` applies at the last point.
    """
    design_inlet = engine.design_inlet
    y, wf = list(engine.design_state), engine.design_fuel_flow
    prev_inlet = design_inlet
    path = []
    for j in range(1, steps + 1):
        s = j / steps
        if j == steps:
            path.append((inlet, 1.0))
            break
        p = design_inlet.pressure * (inlet.pressure / design_inlet.pressure) ** s
        t = design_inlet.temperature * (inlet.temperature / design_inlet.temperature) ** s
        pa = design_inlet.ambient_pressure * (inlet.ambient_pressure / design_inlet.ambient_pressure) ** s
        path.append((InletConditions(pa, inlet.ambient_temperature, inlet.mach * s, p, t, _h(t),
                                     inlet.flight_speed * s), 1.0))
    if inlet == design_inlet:
        path = []
    n_speed = max(1, math.ceil(abs(corrected_speed - 1.0) / 0.1 - 1e-9))
    path += [(inlet, 1.0 + (corrected_speed - 1.0) * j / n_speed) for j in range(1, n_speed + 1)]
    prev_nc = 1.0
    for step_inlet, nc in path:
        root_theta = math.sqrt(step_inlet.temperature / design_inlet.temperature)
        guess = engine.similar_state(step_inlet, y, prev_inlet)
        d, th = step_inlet.pressure / prev_inlet.pressure, step_inlet.temperature / prev_inlet.temperature
        ratio = nc / prev_nc
        guess[engine.speed_index] = nc * root_theta
        y, wf = solve_speed(engine, step_inlet, nc * root_theta, guess,
                            wf * d * math.sqrt(th) * ratio ** 3)
        prev_inlet, prev_nc = step_inlet, nc
    if load != NO_LOAD:
        y, wf = solve_speed(engine, inlet, y[engine.speed_index], y, wf * (1.0 + load[0]),
                            load=load)
    return y, wf


def _h(t):
    from . import gas
    return gas.enthalpy(t, 0.0)
