"""An engine and its fuel control as one system of ODEs, stepped at the communication step.

States: the engine's (turbojet 5, turbofan 10) plus the governor's integrator (kg/s),
integrated in states scaled by their design values with the ROS2 W-method
(``integration.py``). The inputs are held over a step; flameout and relight are decided
at the start of each step. The engine starts in the steady state of its inputs (the
derivatives solved to zero), never by a settling run.
"""

from __future__ import annotations

import math

from . import gas
from .fuel_control import TRACKING_TIME, FuelControl
from .inlet import InletConditions, inlet_conditions
from .integration import Ros2
from .steady import SteadyStateError, solve_speed, steady_state


class EngineSystem:
    def __init__(self, engine, control_params: dict, fuel_flow_mode: int = 0,
                 control: FuelControl | None = None):
        self.engine = engine
        self.control = control or FuelControl(engine, control_params)
        self.mode = int(fuel_flow_mode)
        self.scale = list(engine.state_scale) + [engine.design_fuel_flow]
        self._inv = [1.0 / s for s in self.scale]
        self._n = len(self.scale)
        self._k = engine.speed_index
        self._kp = engine.delivery_pressure_index
        self._hp = engine.hp_speed_index
        self._lower = engine.lower_bounds   # the integrator (last) is not bounded
        self._upper = engine.upper_bounds
        self._solver = Ros2(self._rhs, acceptable=self._acceptable)
        self.lit = True
        self.inputs = None
        self.inlet = None
        self.u = None

    # --------------------------------------------------------------- inputs
    def set_inputs(self, ambient_pressure, ambient_temperature, mach, throttle, fuel_supply,
                   fuel_flow_demand=0.0):
        inputs = (ambient_pressure, ambient_temperature, mach, throttle, fuel_supply, fuel_flow_demand)
        if inputs == self.inputs:
            return
        if self.inputs is None or inputs[:3] != self.inputs[:3]:
            self.inlet = inlet_conditions(ambient_pressure, ambient_temperature, mach)
        self.inputs = inputs
        self.demand = self.control.speed_demand(throttle, self.inlet.temperature)
        self.supply = fuel_supply
        self.fuel_flow_demand = fuel_flow_demand

    # --------------------------------------------------------------- fuel
    def _fuel(self, y, integrator):
        """(fuel burnt, fuel commanded, d integrator / dt)."""
        if self.mode == 1:
            return self.supply * self.fuel_flow_demand if self.lit else 0.0, self.fuel_flow_demand, 0.0
        command, d_integrator = self.control.command(
            integrator, self.demand, y[self._k], y[self._hp], y[self._kp], self.inlet.temperature)
        if not self.lit:   # flamed out: the integrator waits on the schedule for the relight
            return 0.0, command, (command - integrator) / TRACKING_TIME
        return self.supply * command, command, d_integrator

    def _state(self, u):
        """Unscaled states, each engine state held at its lower bound (the integrator free)."""
        y = [a * s if a > low else low * s for a, s, low in zip(u, self.scale, self._lower)]
        y.append(u[-1] * self.scale[-1])
        return y

    def _acceptable(self, u):
        """Finite, above the lower bounds, temperatures within the gas data."""
        for a, low, high in zip(u, self._lower, self._upper):
            if not low <= a <= high:
                return False
        return u[-1] == u[-1]

    def _rhs(self, u):
        y = self._state(u)
        burnt, _, d_integrator = self._fuel(y, y[-1])
        rates = self.engine.rates(y[:-1], self.inlet, burnt)
        rates.append(d_integrator)
        return [r * i for r, i in zip(rates, self._inv)]

    # --------------------------------------------------------------- life cycle
    def trim(self):
        """Start in the steady state of the current inputs (derivatives solved to zero)."""
        e = self.engine
        if self.mode == 1:
            y, wf = self._steady_for_fuel(self.supply * self.fuel_flow_demand)
        else:
            corrected = self.demand / math.sqrt(self.inlet.temperature / e.design_inlet.temperature)
            y, wf = steady_state(e, self.inlet, corrected)
            integrator = wf / self.supply if self.supply > 0.0 else math.inf
            high = self._schedule_high(y)
            if self.supply * high < wf:   # the governor could not hold the speed: no steady start
                raise SteadyStateError(
                    f"fuel_supply {self.supply:.3g} at the start cannot feed the demanded speed "
                    f"(at least {wf / high:.3g} is needed within the acceleration schedule): "
                    "start with more fuel and reduce fuel_supply while running")
            wf = integrator
        self.lit = True
        self.u = [a * i for a, i in zip(y + [wf], self._inv)]
        self._solver.reset()
        self._jacobian_inputs = None
        self._f_u = None

    def _schedule_high(self, y):
        """The acceleration schedule's fuel flow at state ``y``."""
        return self.control.accel * self.control.steady_fuel(y[self._hp], y[self._kp],
                                                            self.inlet.temperature)

    def _steady_for_fuel(self, fuel, y=None, wf=None):
        """The steady state burning ``fuel`` (by a secant on the governed speed)."""
        e = self.engine
        if y is None:
            y, wf = steady_state(e, self.inlet, 0.8)
        s0 = y[self._k]
        y1, wf1 = y, wf
        s1 = s0 * (fuel / wf) ** 0.25
        for _ in range(30):
            y2, wf2 = solve_speed(e, self.inlet, s1, y1, wf1)
            if abs(wf2 - fuel) <= 1e-12 * fuel:
                break
            s0, s1, wf1, y1 = s1, s1 - (wf2 - fuel) * (s1 - s0) / (wf2 - wf1), wf2, y2
        return y2, fuel

    def step(self, h: float):
        y = self._state(self.u)
        burnt, command, _ = self._fuel(y, y[-1])
        available = self.supply * command
        lit = self.control.lit_after(self.lit, available, y[self._hp], y[self._kp],
                                     self.inlet.temperature) if self.mode == 0 else available > 0.0
        f0 = self._f_u if (self._f_key == (self.inputs, self.lit) and lit == self.lit) else None
        self.lit = lit
        jacobian_inputs = self._jacobian_inputs
        if jacobian_inputs is None or any(abs(a - b) > tol for a, b, tol in zip(
                self.inputs, jacobian_inputs, self._input_tolerance)):
            self._solver.invalidate()
            self._jacobian_inputs = self.inputs
        u = self._solver.advance(self.u, h, [lit], f0)
        if not all(map(math.isfinite, u)):
            raise FloatingPointError("the engine equations produced a non-finite state")
        self.u = u
        self._f_u = None

    def outputs(self):
        """(net thrust, gross thrust, ram drag, fuel burnt, HP speed, LP speed, EGT, W1)."""
        y = self._state(self.u)
        burnt, _, d_integrator = self._fuel(y, y[-1])
        rates, gross, w1, egt, n_hp, n_lp = self.engine.outputs(y[:-1], self.inlet, burnt)
        rates.append(d_integrator)
        self._f_u = [r * i for r, i in zip(rates, self._inv)]
        self._f_key = (self.inputs, self.lit)
        ram = w1 * self.inlet.flight_speed
        return gross - ram, gross, ram, burnt, n_hp, n_lp, egt, w1

    _jacobian_inputs = None

    @property
    def _input_tolerance(self):
        """Input changes below which the kept Jacobian still serves (a W-method needs only
        an approximate one): 1 percent of the ambient state, 0.01 in Mach and throttle."""
        p, t = self.inlet.ambient_pressure, self.inlet.ambient_temperature
        return (0.01 * p, 0.01 * t, 0.01, 0.01, 0.01, 0.01 * self.engine.design_fuel_flow)

    @property
    def state(self):
        return self._state(self.u)

    _f_key = None
    _f_u = None
