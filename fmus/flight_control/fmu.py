"""FlightControl.fmu: the thin FMI adapter over the control law (ports: interfaces.md).

The outputs are the control law of the current inputs (direct feedthrough: a
Gauss-Seidel master closes the loop without delay); ``doStep`` advances the integrators
with the inputs held. Input start values are the Airframe's outputs in its default trim
(11 000 m, 230.15 m/s, straight and level), so the unit, left unconnected, commands zero
deflections and the trim throttle. Mode switches, targets, gains and limits are
parameters (defaults in ``fmus/data/flight_control.toml``); scenario inputs move the
targets and add pilot inputs on top of the law.
"""

from __future__ import annotations

import math
import tomllib
from operator import attrgetter
from pathlib import Path

from ..airframe.default import default_trim
from ..airframe.equations_of_motion import euler_from_quaternion
from ..toolkit import Input, Output, Parameter, PortTable, UnitSlave
from .control_law import Commands, ControlLaw, Measurements, Settings

DATA_FILE = Path(__file__).resolve().parent.parent / "data" / "flight_control.toml"
_DATA = tomllib.loads(DATA_FILE.read_text())
_MODEL, _TRIM = default_trim(6)
_TRIM_DETAIL = _MODEL.derivatives_6dof(_TRIM.state, detail=True)[1]
_TRIM_EULER = euler_from_quaternion(*_TRIM.state[6:10])

_MEASURED = ("altitude", "true_airspeed", "roll", "pitch", "yaw", "p", "q", "r",
             "flight_path_angle", "beta")
_COMMANDS = ("target_altitude_offset", "target_airspeed_offset", "target_heading_offset",
             "turn_rate_command", "pilot_elevator", "pilot_aileron", "pilot_rudder",
             "pilot_throttle")
_measured = attrgetter(*_MEASURED)
_commands = attrgetter(*_COMMANDS)
_MODES = tuple(_DATA["modes"])
_GAINS = tuple(_DATA["gains"])
_LIMITS = tuple(_DATA["limits"])

_GAIN_UNITS = {"sideslip_integral_gain": "1/s", "yaw_rate_gain": "s", "roll_rate_gain": "s", "pitch_rate_gain": "s",
               "vertical_speed_gain": "s/m", "vertical_speed_integral_gain": "1/m",
               "airspeed_gain": "N.s/m", "airspeed_integral_gain": "N/m",
               "altitude_gain": "1/s"}
_LIMIT_UNITS = {"throttle_min": "1", "throttle_max": "1", "throttle_rate": "1/s",
                "vertical_speed_limit": "m/s"}
_DESCRIPTIONS = {
    "yaw_rate_gain": "rudder per yaw rate beyond the coordinated-turn rate",
    "sideslip_gain": "rudder per sideslip angle",
    "sideslip_integral_gain": "rudder per integral of the sideslip angle",
    "roll_gain": "aileron per bank-angle error",
    "roll_rate_gain": "aileron per roll rate",
    "pitch_gain": "tail angle per pitch-attitude error",
    "pitch_rate_gain": "tail angle per pitch rate",
    "vertical_speed_gain": "pitch demand per vertical-speed error",
    "vertical_speed_integral_gain": "pitch demand per integral of the vertical-speed error",
    "airspeed_gain": "total thrust per airspeed error",
    "airspeed_integral_gain": "total thrust per integral of the airspeed error",
    "altitude_gain": "vertical-speed demand per altitude error",
    "heading_gain": "bank demand per heading error",
    "elevator_limit": "largest tail/elevator command about trim",
    "aileron_limit": "largest aileron command about trim",
    "rudder_limit": "largest rudder command about trim",
    "elevator_rate": "largest tail/elevator command rate",
    "aileron_rate": "largest aileron command rate",
    "rudder_rate": "largest rudder command rate",
    "throttle_min": "lowest throttle command",
    "throttle_max": "highest throttle command",
    "throttle_rate": "largest throttle command rate",
    "pitch_limit": "largest pitch demand about the attitude at engagement",
    "bank_limit": "largest bank demand",
    "vertical_speed_limit": "largest vertical-speed demand (climb or descent)",
    "altitude_hold": "altitude hold and climb/descent to the target altitude (tail angle)",
    "autothrottle": "airspeed hold by throttle",
    "heading_hold": "heading hold through coordinated turns (aileron)",
    "wing_leveller": "wings held level when heading hold is off (aileron)",
    "yaw_damper": "yaw damper and turn coordinator (rudder)",
}


def _angle_unit(name: str) -> str:
    rates = ("elevator_rate", "aileron_rate", "rudder_rate")
    return "rad/s" if name in rates else "rad"


def _ports() -> PortTable:
    t, extra = _TRIM, _TRIM_DETAIL
    roll, pitch, yaw = _TRIM_EULER
    targets = _DATA["targets"]
    fixed = dict(depends_on=_MEASURED + _COMMANDS)
    return PortTable(
        Input("altitude", "m", t.state[-1], "geometric altitude above mean sea level", min=0.0),
        Input("true_airspeed", "m/s", extra["speed"], "true airspeed", min=0.0),
        Input("roll", "rad", roll, "Euler roll angle"),
        Input("pitch", "rad", pitch, "Euler pitch angle"),
        Input("yaw", "rad", yaw, "Euler yaw angle"),
        Input("p", "rad/s", 0.0, "body roll rate"),
        Input("q", "rad/s", 0.0, "body pitch rate"),
        Input("r", "rad/s", 0.0, "body yaw rate"),
        Input("flight_path_angle", "rad", 0.0, "flight path angle"),
        Input("beta", "rad", extra["beta"], "angle of sideslip"),
        Input("target_altitude_offset", "m", 0.0, "added to target_altitude (scenarios)"),
        Input("target_airspeed_offset", "m/s", 0.0, "added to target_airspeed (scenarios)"),
        Input("target_heading_offset", "rad", 0.0, "added to target_heading (scenarios)"),
        Input("turn_rate_command", "rad/s", 0.0,
              "commanded turn rate; 0 = hold heading (the heading reached when it returns to 0)"),
        Input("pilot_elevator", "rad", 0.0, "pilot tail/elevator input added to the command"),
        Input("pilot_aileron", "rad", 0.0, "pilot aileron input added to the command"),
        Input("pilot_rudder", "rad", 0.0, "pilot rudder input added to the command"),
        Input("pilot_throttle", "1", 0.0, "pilot throttle input added to the command"),
        *(Parameter(name, None, bool(_DATA["modes"][name]), _DESCRIPTIONS[name],
                    type="Boolean") for name in _MODES),
        Parameter("target_altitude", "m", targets["target_altitude"], "altitude to hold", min=0.0),
        Parameter("target_airspeed", "m/s", targets["target_airspeed"],
                  "true airspeed to hold", min=1.0),
        Parameter("target_heading", "rad", targets["target_heading"], "heading to hold"),
        Parameter("trim_throttle", "1", targets["trim_throttle"],
                  "throttle of each engine at the trim thrust (the autothrottle's datum)",
                  min=0.0, max=1.0),
        Parameter("thrust_per_throttle", "N", targets["thrust_per_throttle"],
                  "net thrust per unit throttle of one engine about the trim", min=1.0),
        Parameter("engines", None, int(targets["engines"]), "number of engines sharing the thrust",
                  type="Integer", min=1),
        *(Parameter(name, _GAIN_UNITS.get(name, "1"), float(value), _DESCRIPTIONS[name])
          for name, value in _DATA["gains"].items()),
        *(Parameter(name, _LIMIT_UNITS.get(name, _angle_unit(name)), float(value),
                    _DESCRIPTIONS[name], min=0.0)
          for name, value in _DATA["limits"].items()),
        Output("elevator", "rad", "tail/elevator angle relative to trim", **fixed),
        Output("aileron", "rad", "aileron deflection relative to trim", **fixed),
        Output("rudder", "rad", "rudder deflection relative to trim", **fixed),
        Output("throttle_1", "1", "power lever of engine 1", **fixed),
        Output("throttle_2", "1", "power lever of engine 2", **fixed),
    )


class FlightControlSlave(UnitSlave):
    model_name = "FlightControl"
    description = ("Autopilot and autothrottle of the generic transport: altitude and "
                   "vertical-speed hold, airspeed hold, heading hold, wing leveller, yaw damper")
    role = "FlightControl"
    ports = _ports()
    bundle_data = ("data",)
    state_attributes = ("_law_state", "_turn_warned")
    default_experiment_times = (0.0, 60.0, 0.02)
    #: the setup engages the law at the measured start (no transient)
    setup_inputs = _MEASURED

    def check(self):
        problems = []
        if self.throttle_min > self.throttle_max:
            problems.append("throttle_min is above throttle_max")
        if not self.throttle_min <= self.trim_throttle <= self.throttle_max:
            problems.append("trim_throttle lies outside throttle_min .. throttle_max")
        return problems

    def _settings(self) -> Settings:
        return Settings(
            **{name: bool(getattr(self, name)) for name in _MODES},
            target_altitude=self.target_altitude, target_airspeed=self.target_airspeed,
            target_heading=self.target_heading, trim_throttle=self.trim_throttle,
            thrust_per_throttle=self.thrust_per_throttle, engines=int(self.engines),
            gains={name: getattr(self, name) for name in _GAINS},
            limits={name: getattr(self, name) for name in _LIMITS},
            roll_mode=(_DATA["design"]["roll_frequency"], _DATA["design"]["roll_damping"]))

    def setup(self):
        self._law = ControlLaw(self._settings(), Measurements(*_measured(self)))
        self._turn_warned = False
        self._law_state = self._law.state
        self._publish()

    def restored(self):
        self._law = ControlLaw(self._settings(), Measurements(*_measured(self)))
        self._law.restore(self._law_state)

    def step(self, current_time, step_size):
        measured, commands = Measurements(*_measured(self)), Commands(*_commands(self))
        self._warn_of_an_unflyable_turn(measured, commands)
        self._law.advance(measured, commands, step_size)
        self._law_state = self._law.state
        self._publish(measured, commands)   # the same inputs: the same objects

    def update(self):
        self._publish()

    def _warn_of_an_unflyable_turn(self, measured, commands):
        """Once per excursion: a turn rate beyond what the bank limit allows is flown at
        the rate it allows."""
        flown = self._law.turn_rate(measured, commands)
        self.warn_once_per_excursion(
            "_turn_warned", flown == commands.turn_rate,
            lambda: f"turn_rate_command {math.degrees(commands.turn_rate):.3g} deg/s needs more "
                    f"bank than bank_limit {math.degrees(self.bank_limit):.3g} deg allows at "
                    f"{measured.airspeed:.1f} m/s: flying {math.degrees(flown):.3g} deg/s")

    def _publish(self, measured=None, commands=None):
        if measured is None:
            measured, commands = Measurements(*_measured(self)), Commands(*_commands(self))
        elevator, aileron, rudder, throttle = self._law.outputs(measured, commands)
        self.elevator, self.aileron, self.rudder = elevator, aileron, rudder
        self.throttle_1 = self.throttle_2 = throttle
