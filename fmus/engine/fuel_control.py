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
  core is fuelled for its core). The line is solved from above the maximum down to the
  lowest corrected speed with a steady state at the design inlet (near windmilling) and
  extrapolated linearly beyond both ends (the ratio units vary slowly and smoothly with
  corrected speed: never a table end held), so the schedules hold at every altitude and
  Mach. The acceleration margin keeps transient fuelling away from surge, the
  deceleration margin away from lean blow-out. Below the line (a windmilling relight) the
  acceleration schedule is a starting schedule: the margin over the line's largest ratio
  units (a core that slow needs that fuel to light up and accelerate, else it hangs), the
  T4 limiter keeping the relight within its temperature.
- Limiters, each a loop on the governor's integrator, the lowest wins (min select):
  turbine inlet temperature T4 <= ``max_turbine_inlet_temperature`` (proportional gain
  ``temperature_limiter_gain`` design fuel flows per unit relative T4 error), HP spool
  speed N2 <= ``max_hp_shaft_speed`` (the governor's gain; the turbojet's one spool has the
  N1 limit only), then the schedules clamp (max select of the deceleration schedule and
  the minimum fuel flow ``minimum_fuel_flow``), neither above the T4 limiter's flow. The N1 limit caps the governor's demand
  (``max_shaft_speed``). Every loop integrates at ``governor_integral_time`` through the
  one integrator, and back-calculation (time constant ``TRACKING_TIME``) keeps the
  integrator at the flow in control, so the switch between loops is bumpless.
  ``LIMITERS`` names the limit in control (the ``limiter`` output).
- ``fuel_flow_mode`` 1 takes the fuel flow from the ``fuel_flow_demand`` input instead.
- The fuel burnt is ``fuel_supply`` times the commanded flow. Below ``flameout_ratio`` of
  the steady ratio units the flame goes out (nothing burns, the engine runs down); it
  relights when the fuel available exceeds ``relight_ratio`` of them again.
"""

from __future__ import annotations

import math

from .maps import _interp
from .steady import SteadyStateError, steady_state

TRACKING_TIME = 0.2   #: back-calculation time constant of the anti-windup, s
PARAMETERS = ("idle_corrected_speed", "max_corrected_speed", "max_shaft_speed", "governor_gain",
              "governor_integral_time", "acceleration_margin", "deceleration_margin",
              "flameout_ratio", "relight_ratio", "max_turbine_inlet_temperature",
              "temperature_limiter_gain", "minimum_fuel_flow")
#: the limit in control, as the ``limiter`` output numbers it (interfaces.md)
GOVERNOR, ACCELERATION, DECELERATION, T4_LIMIT, N1_LIMIT, N2_LIMIT, MINIMUM_FUEL = range(7)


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
    for name in ("max_turbine_inlet_temperature", "temperature_limiter_gain"):
        if not p[name] > 0.0:
            problems.append(f"{name} must be positive")
    if not p["minimum_fuel_flow"] >= 0.0:
        problems.append("minimum_fuel_flow must not be negative")
    if not p.get("max_hp_shaft_speed", 1.0) > 0.0:
        problems.append("max_hp_shaft_speed must be positive")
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
        self.t4_max = p["max_turbine_inlet_temperature"]
        self.kp_t4 = p["temperature_limiter_gain"] * engine.design_fuel_flow / self.t4_max
        #: the HP spool's own limit (a turbofan's N2; none on a one-spool engine)
        self.n2_max = float(params.get("max_hp_shaft_speed", math.inf))
        self.minimum_fuel = p["minimum_fuel_flow"]
        self.idle, self.max = p["idle_corrected_speed"], p["max_corrected_speed"]
        self.max_speed = p["max_shaft_speed"]
        self.kp = p["governor_gain"] * engine.design_fuel_flow
        self.ki = self.kp / p["governor_integral_time"]
        self.accel, self.decel = 1.0 + p["acceleration_margin"], 1.0 - p["deceleration_margin"]
        self.flameout, self.relight = p["flameout_ratio"], p["relight_ratio"]
        self._t01d = engine.design_inlet.temperature
        self.schedule_speed, self.schedule_ratio_units = self._steady_line()
        self._start_speed, self._start_ratio_units = self.schedule_speed[0], max(self.schedule_ratio_units)

    #: corrected governed-spool speed step of the steady line, and its lowest point tried
    LINE_STEP, LINE_LOWEST = 0.05, 0.2

    def _steady_line(self):
        """Corrected fuel ratio units of the steady line at the design inlet, by corrected
        HP speed: from above the maximum down to the lowest speed with a steady state."""
        e = self.engine
        k, hp = e.delivery_pressure_index, e.hp_speed_index
        top = max(self.max, 1.0) + 0.02
        speeds, ratio_units = [], []
        n = top
        while n >= self.LINE_LOWEST - 1e-9:
            try:
                y, wf = steady_state(e, e.design_inlet, n)
            except SteadyStateError:
                if n < self.idle:   # below idle the line ends where steady states do
                    break
                if n > 1.0:         # above the design speed an engine may have none
                    n -= self.LINE_STEP
                    continue
                raise
            speeds.append(y[hp])
            ratio_units.append(wf / y[k])
            n -= self.LINE_STEP
        return speeds[::-1], ratio_units[::-1]

    def speed_demand(self, throttle: float, inlet_temperature: float) -> float:
        """Physical relative speed demand of the governed spool for ``throttle`` in [0, 1]
        (capped by the N1 limit ``max_shaft_speed``)."""
        corrected = self.idle + throttle * (self.max - self.idle)
        speed = corrected * math.sqrt(inlet_temperature / self._t01d)
        return speed if speed < self.max_speed else self.max_speed

    def steady_fuel(self, hp_speed: float, delivery_pressure: float, inlet_temperature: float) -> float:
        """Fuel flow of the steady line at this HP speed and delivery pressure (ratio units)."""
        root_theta = math.sqrt(inlet_temperature / self._t01d)
        n = hp_speed / root_theta
        speeds = self.schedule_speed
        ru = (_interp(speeds, self.schedule_ratio_units, n) if n > speeds[0]
              else self.schedule_ratio_units[0])
        return ru * delivery_pressure * root_theta

    def command(self, integrator: float, demand: float, speed: float, hp_speed: float,
                delivery_pressure: float, inlet_temperature: float,
                t4: float = 0.0) -> tuple[float, float, int]:
        """(fuel flow commanded, d integrator/dt, limiter in control): the PI governor, the
        T4 and N2 limiters (min select), within the schedules and the minimum fuel."""
        kp = self.kp
        error = demand - speed
        limiter = N1_LIMIT if demand == self.max_speed else GOVERNOR
        n2_error = self.n2_max - hp_speed
        if n2_error < error:       # the same gain: the larger error wins less fuel
            error, limiter = n2_error, N2_LIMIT
        unlimited = integrator + kp * error
        t4_error = self.t4_max - t4
        candidate = integrator + self.kp_t4 * t4_error
        if candidate < unlimited:
            unlimited, limiter = candidate, T4_LIMIT
            error = self.kp_t4 * t4_error / kp    # its error in the governor's units
        steady = self.steady_fuel(hp_speed, delivery_pressure, inlet_temperature)
        high = self.accel * steady
        root_theta = math.sqrt(inlet_temperature / self._t01d)
        if hp_speed < self._start_speed * root_theta:
            # below the steady line (windmilling, a relight): the starting schedule, the
            # line's largest ratio units, with the T4 limiter above keeping T4 in bounds
            high = self.accel * self._start_ratio_units * delivery_pressure * root_theta
        flow = unlimited
        if flow > high:
            flow, limiter = high, ACCELERATION
        low = self.decel * steady
        if low < self.minimum_fuel:
            if flow < self.minimum_fuel:
                flow, limiter = self.minimum_fuel, MINIMUM_FUEL
        elif flow < low:
            flow, limiter = low, DECELERATION
        if limiter in (DECELERATION, MINIMUM_FUEL) and candidate < flow:
            # a floor never overrides the T4 limit (a relight of a slow core)
            flow, limiter = (candidate if candidate > 0.0 else 0.0), T4_LIMIT
        return flow, self.ki * error + (flow - unlimited) / TRACKING_TIME, limiter

    def lit_after(self, lit: bool, available: float, hp_speed: float, delivery_pressure: float,
                  inlet_temperature: float) -> bool:
        """Whether the flame burns, given the fuel flow ``available`` (hysteresis)."""
        steady = self.steady_fuel(hp_speed, delivery_pressure, inlet_temperature)
        if lit:
            return available > self.flameout * steady
        return available > self.relight * steady
