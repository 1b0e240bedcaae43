"""Toolkit test unit: an engine with first-order spool dynamics playing the Engine role.

Not a gas-turbine model: relative spool speed N follows the throttle-scheduled target
with time constant tau; net thrust = F_max * delta * N^2 (delta = p / 101325); fuel
flow = sfc * gross thrust * fuel_supply. It exists so the contract test and the
master's swap tests have an Engine FMU that no aircraft unit provides.
"""

import math

from .toolkit import Input, Output, Parameter, PortTable, UnitSlave

GAMMA, R_AIR = 1.4, 287.05287


class StubEngineSlave(UnitSlave):
    model_name = "StubEngine"
    description = "First-order engine with the Engine role's ports (aerofmu toolkit test unit)"
    role = "Engine"
    ports = PortTable(
        Input("ambient_pressure", "Pa", 22632.0, "static pressure at the inlet", min=1.0),
        Input("ambient_temperature", "K", 216.65, "static temperature at the inlet", min=1.0),
        Input("mach", "1", 0.78, "flight Mach number", min=0.0, max=5.0),
        Input("throttle", "1", 0.8, "power lever, 0 = idle, 1 = maximum", min=0.0, max=1.0),
        Input("fuel_supply", "1", 1.0, "fraction of the demanded fuel flow delivered",
              min=0.0, max=1.0),
        Input("customer_bleed", "1", 0.0, "fraction of compressor exit flow bled (unused by this stub)",
              min=0.0, max=1.0),
        Input("power_offtake", "W", 0.0, "shaft power offtake (unused by this stub)", min=0.0),
        Parameter("max_static_thrust", "N", 120000.0, "sea-level static thrust at N = 1", min=0.0),
        Parameter("idle_speed", "1", 0.6, "relative spool speed at idle", min=0.0, max=1.0),
        Parameter("spool_time_constant", "s", 1.5, "spool time constant", min=1.0e-3),
        Parameter("specific_fuel_consumption", "kg/(N.s)", 1.6e-5, "fuel flow per newton", min=0.0),
        Parameter("design_mass_flow", "kg/s", 450.0, "inlet mass flow at N = 1 sea level", min=0.0),
        # the Engine role's design parameters (fmus/contract.toml); unused by this stub
        Parameter("design_inlet_pressure", "Pa", 101325.0, "design inlet stagnation pressure P01"),
        Parameter("design_inlet_temperature", "K", 320.0, "design inlet stagnation temperature T01"),
        Parameter("compressor_pressure_ratio", "1", 30.0, "design (overall) compressor pressure ratio"),
        Parameter("compressor_polytropic_efficiency", "1", 0.9, "design compressor polytropic efficiency"),
        Parameter("turbine_polytropic_efficiency", "1", 0.9, "design turbine polytropic efficiency"),
        Parameter("turbine_inlet_temperature", "K", 1550.0, "design turbine inlet stagnation temperature"),
        Parameter("combustor_pressure_ratio", "1", 0.95, "design combustor pressure ratio"),
        Parameter("jetpipe_pressure_ratio", "1", 0.98, "design jetpipe pressure ratio"),
        Parameter("combustion_efficiency", "1", 0.997, "combustion efficiency"),
        Parameter("mechanical_efficiency", "1", 0.99, "shaft mechanical efficiency"),
        Parameter("fuel_heating_value", "J/kg", 43.0e6, "fuel calorific value"),
        Output("net_thrust", "N", "net thrust"),
        Output("gross_thrust", "N", "gross thrust"),
        Output("ram_drag", "N", "ram drag"),
        Output("fuel_flow", "kg/s", "fuel actually burnt"),
        Output("shaft_speed", "1", "relative spool speed, 1 = design"),
        Output("shaft_speed_lp", "1", "relative LP spool speed (equals shaft_speed)"),
        Output("exhaust_gas_temperature", "K", "turbine exit total temperature"),
        Output("inlet_mass_flow", "kg/s", "inlet mass flow"),
        Output("tsfc", "kg/(N.s)", "fuel flow / net thrust"),
        Output("turbine_inlet_temperature_out", "K", "turbine inlet temperature (EGT + 300 K here)"),
        Output("surge_margin", "1", "compressor surge margin (a constant 0.2 here)"),
        Output("surge_margin_fan", "1", "fan surge margin (equals surge_margin)"),
        Output("limiter", None, "fuel-control limit in control (always 0, the governor)", type="Integer"),
    )
    state_attributes = ("_speed",)
    #: the spool starts at the speed the inputs schedule; the outputs at t = 0 use them all
    setup_inputs = ("ambient_pressure", "ambient_temperature", "mach", "throttle", "fuel_supply")

    def _target(self):
        return self.idle_speed + (1.0 - self.idle_speed) * self.throttle * self.fuel_supply

    def setup(self):
        self._speed = self._target()
        self._publish()

    def step(self, current_time, step_size):
        decay = math.exp(-step_size / self.spool_time_constant)
        self._speed = self._target() + (self._speed - self._target()) * decay
        self._publish()

    def _publish(self):
        delta = self.ambient_pressure / 101325.0
        speed = self._speed
        velocity = self.mach * math.sqrt(GAMMA * R_AIR * self.ambient_temperature)
        self.inlet_mass_flow = self.design_mass_flow * delta * speed
        self.gross_thrust = self.max_static_thrust * delta * speed ** 2 + self.inlet_mass_flow * velocity
        self.ram_drag = self.inlet_mass_flow * velocity
        self.net_thrust = self.gross_thrust - self.ram_drag
        self.fuel_flow = self.specific_fuel_consumption * self.gross_thrust * self.fuel_supply
        self.shaft_speed = self.shaft_speed_lp = speed
        self.exhaust_gas_temperature = self.ambient_temperature + 600.0 * speed ** 2
        self.turbine_inlet_temperature_out = self.exhaust_gas_temperature + 300.0
        self.surge_margin = self.surge_margin_fan = 0.2
        self.limiter = 0
        self.tsfc = self.fuel_flow / self.net_thrust if self.net_thrust > 1.0 else 0.0
