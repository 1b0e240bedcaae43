"""Fuel control: throttle to spool-speed demand, PI governor, acceleration and deceleration
schedules, fuel-supply limit, flameout and relight.

- The throttle (0 idle .. 1 maximum) sets a corrected speed demand of the governed spool
  (the turbojet's N, the turbofan's NL) between ``idle_corrected_speed`` and
  ``max_corrected_speed``; the physical demand N = n_c sqrt(T01/T01,d) is capped at
  ``max_shaft_speed``. At the design inlet conditions throttle 1 demands N = 1, the design
  point.
- A PI governor on the speed error gives the fuel flow, held between the deceleration and
  acceleration schedules: fuel ratio units Wf / (P_delivery sqrt(theta)) within
  (1 - deceleration_margin) and (1 + acceleration_margin) times those of the steady
  operating line at the same corrected HP spool speed (the steady line is solved at the
  design inlet conditions when the engine is designed; the HP spool, which sets the
  delivery pressure, is the schedule's abscissa, so a windmilling turbofan with a slow
  core is fuelled for its core). Below the steady line's lowest speed the schedule holds
  its largest value (a starting schedule for relights). The acceleration margin keeps transient
  fuelling away from surge and over-temperature, the deceleration margin away from lean
  blow-out. Back-calculation (time constant ``TRACKING_TIME``) stops the integrator
  winding up on a schedule.
- ``fuel_flow_mode`` 1 takes the fuel flow from the ``fuel_flow_demand`` input instead.
- The fuel burnt is ``fuel_supply`` times the commanded flow. Below ``flameout_ratio`` of
  the steady ratio units the flame goes out (nothing burns, the engine runs down); it
  relights when the fuel available exceeds ``relight_ratio`` of them again.
"""

from __future__ import annotations

import math

from .maps import _interp
from .steady import steady_state

TRACKING_TIME = 0.2   #: back-calculation time constant of the anti-windup, s
PARAMETERS = ("idle_corrected_speed", "max_corrected_speed", "max_shaft_speed", "governor_gain",
              "governor_integral_time", "acceleration_margin", "deceleration_margin",
              "flameout_ratio", "relight_ratio")


def control_problems(p: dict) -> list[str]:
    problems = []
    if not 0.2 <= p["idle_corrected_speed"] < p["max_corrected_speed"] <= 1.2:
        problems.append("idle_corrected_speed and max_corrected_speed must satisfy "
                        "0.2 <= idle < max <= 1.2")
    for name in ("max_shaft_speed", "governor_gain", "governor_integral_time"):
        if not p[name] > 0.0:
            problems.append(f"{name} must be positive")
    if not p["max_shaft_speed"] <= 1.2:
        problems.append("max_shaft_speed must be at most 1.2")
    if not 0.0 < p["acceleration_margin"] <= 2.0:
        problems.append("acceleration_margin must lie in (0, 2]")
    if not 0.0 < p["deceleration_margin"] < 1.0:
        problems.append("deceleration_margin must lie in (0, 1)")
    if not 0.0 <= p["flameout_ratio"] < p["relight_ratio"] <= 1.0 - p["deceleration_margin"] + 1e-12:
        problems.append("flameout_ratio < relight_ratio <= 1 - deceleration_margin is required "
                        "(normal deceleration must not blow the flame out)")
    return problems


class FuelControl:
    """The schedules and governor of one engine design."""

    def __init__(self, engine, params: dict):
        self.engine = engine
        p = {name: float(params[name]) for name in PARAMETERS}
        self.p = p
        self.idle, self.max = p["idle_corrected_speed"], p["max_corrected_speed"]
        self.max_speed = p["max_shaft_speed"]
        self.kp = p["governor_gain"] * engine.design_fuel_flow
        self.ki = self.kp / p["governor_integral_time"]
        self.accel, self.decel = 1.0 + p["acceleration_margin"], 1.0 - p["deceleration_margin"]
        self.flameout, self.relight = p["flameout_ratio"], p["relight_ratio"]
        self._t01d = engine.design_inlet.temperature
        self.schedule_speed, self.schedule_ratio_units = self._steady_line()

    def _steady_line(self):
        """Corrected fuel ratio units of the steady line at the design inlet, by speed."""
        e = self.engine
        k, hp = e.delivery_pressure_index, e.hp_speed_index
        top = max(self.max, 1.0) + 0.02
        speeds, ratio_units = [], []
        for j in range(10):
            y, wf = steady_state(e, e.design_inlet, top - (top - (self.idle - 0.1)) * j / 9)
            speeds.append(y[hp])
            ratio_units.append(wf / y[k])
        self._low_ratio_units = max(ratio_units)
        return speeds[::-1], ratio_units[::-1]

    def speed_demand(self, throttle: float, inlet_temperature: float) -> float:
        """Physical relative speed demand of the governed spool for ``throttle`` in [0, 1]."""
        corrected = self.idle + throttle * (self.max - self.idle)
        speed = corrected * math.sqrt(inlet_temperature / self._t01d)
        return speed if speed < self.max_speed else self.max_speed

    def steady_fuel(self, hp_speed: float, delivery_pressure: float, inlet_temperature: float) -> float:
        """Fuel flow of the steady line at this HP speed and delivery pressure (ratio units)."""
        root_theta = math.sqrt(inlet_temperature / self._t01d)
        n = hp_speed / root_theta
        speeds = self.schedule_speed
        if n <= speeds[0]:
            ru = self._low_ratio_units
        else:
            ru = _interp(speeds, self.schedule_ratio_units, n if n < speeds[-1] else speeds[-1])
        return ru * delivery_pressure * root_theta

    def command(self, integrator: float, demand: float, speed: float, hp_speed: float,
                delivery_pressure: float, inlet_temperature: float) -> tuple[float, float]:
        """(fuel flow commanded, d integrator/dt) of the PI governor within the schedules."""
        error = demand - speed
        unlimited = integrator + self.kp * error
        steady = self.steady_fuel(hp_speed, delivery_pressure, inlet_temperature)
        low, high = self.decel * steady, self.accel * steady
        flow = low if unlimited < low else high if unlimited > high else unlimited
        return flow, self.ki * error + (flow - unlimited) / TRACKING_TIME

    def lit_after(self, lit: bool, available: float, hp_speed: float, delivery_pressure: float,
                  inlet_temperature: float) -> bool:
        """Whether the flame burns, given the fuel flow ``available`` (hysteresis)."""
        steady = self.steady_fuel(hp_speed, delivery_pressure, inlet_temperature)
        if lit:
            return available > self.flameout * steady
        return available > self.relight * steady
