"""Steady states: the engine's state derivatives solved to zero (scipy ``root``, Newton-like).

For a governed spool speed N the unknowns are the fuel flow and every other state; the
speed equation's zero gives the fuel flow. Far from a known solution the solve follows a
short path (continuation) in corrected speed and inlet conditions from the design point.
"""

from __future__ import annotations

import math

from scipy.optimize import root

from .inlet import InletConditions


class SteadyStateError(RuntimeError):
    """No steady state found (the message says where)."""


def solve_speed(engine, inlet: InletConditions, speed: float, guess=None, guess_fuel=None,
                tol: float = 1e-12):
    """(state, fuel flow) of the steady state with the governed spool at ``speed``."""
    k = engine.speed_index
    scale = engine.state_scale
    wf_scale = engine.design_fuel_flow

    def unpack(z):
        y = [float(zi) * si for zi, si in zip(z, scale)]
        y[k] = speed
        return y, float(z[k]) * wf_scale

    def residual(z):
        y, wf = unpack(z)
        rates = engine.rates(y, inlet, wf)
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


def steady_state(engine, inlet: InletConditions, corrected_speed: float, steps: int = 8):
    """Steady state at relative corrected speed ``corrected_speed`` of the governed spool,
    by continuation from the design point (similar states at each inlet condition)."""
    design_inlet = engine.design_inlet
    y, wf = list(engine.design_state), engine.design_fuel_flow
    prev_inlet = design_inlet
    for j in range(1, steps + 1):
        s = j / steps
        p = design_inlet.pressure * (inlet.pressure / design_inlet.pressure) ** s
        t = design_inlet.temperature * (inlet.temperature / design_inlet.temperature) ** s
        pa = design_inlet.ambient_pressure * (inlet.ambient_pressure / design_inlet.ambient_pressure) ** s
        v = inlet.flight_speed * s
        step_inlet = InletConditions(pa, inlet.ambient_temperature, inlet.mach * s, p, t,
                                     _h(t), v) if j < steps else inlet
        nc = 1.0 + (corrected_speed - 1.0) * s
        speed = nc * math.sqrt(t / engine.design_inlet.temperature)
        guess = engine.similar_state(step_inlet, y, prev_inlet)
        guess[engine.speed_index] = speed
        d, th = p / prev_inlet.pressure, t / prev_inlet.temperature
        y, wf = solve_speed(engine, step_inlet, speed, guess, wf * d * math.sqrt(th))
        prev_inlet = step_inlet
    return y, wf


def _h(t):
    from . import gas
    return gas.enthalpy(t, 0.0)
