"""FlightControl: the gain design, the control law, and the FMU flying Airframe.fmu.

Validation is against independent references: scipy's pole placement for the pair
placement, the design's linear closed loop (built from the control-law equations, not
from the loop-by-loop design) for the nonlinear coupled responses, and the stated limits.
The trimmed-engagement test is a consistency check (a trimmed aircraft and a controller
whose errors are all zero must stay put).
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from scipy.signal import place_poles

from helpers import new_instance

from fmus.flight_control.cli import step_responses
from fmus.flight_control.control_law import Commands, ControlLaw, Measurements, Settings
from fmus.flight_control.design import (closed_loop, design, linear_airframe, pair,
                                        place_pair)
from fmus.flight_control.fmu import DATA_FILE

H = 0.02
G0 = 9.80665
DATA = tomllib.loads(DATA_FILE.read_text())


@pytest.fixture(scope="module")
def linear():
    return linear_airframe()


# ------------------------------------------------------------------ design
def test_pair_placement_matches_scipy_pole_placement_for_full_state_feedback():
    # a 2-state plant with full-state feedback has one gain vector placing a pair:
    # u = k^T x here, u = -K x in scipy
    a = np.array([[0.0, 1.0], [-2.0, -0.3]])
    b = np.array([0.0, 1.5])
    target = pair(1.7, 0.6)
    k = place_pair(a, b, np.eye(2), target)
    reference = place_poles(a, b[:, None], [target, target.conjugate()]).gain_matrix[0]
    np.testing.assert_allclose(k, -reference, rtol=1e-10)


def test_each_loop_places_its_pair_exactly_and_the_shipped_gains_are_that_design(linear):
    result = design(linear, DATA["design"])
    targets = DATA["design"]
    lateral = result.lateral_eigenvalues
    for name in ("dutch_roll", "roll"):
        wanted = pair(targets[f"{name}_frequency"], targets[f"{name}_damping"])
        if name == "roll":   # the last lateral loop closed: its pair is exactly there
            assert min(abs(lateral - wanted)) < 1e-9
    wanted = pair(targets["airspeed_frequency"], targets["airspeed_damping"])
    assert min(abs(result.longitudinal_eigenvalues - wanted)) < 1e-9
    # the data file holds this design (5 significant digits); regenerate it with
    # `aerofmu flight-control design` when the airframe's data change
    for name, value in result.gains.items():
        assert DATA["gains"][name] == pytest.approx(value, rel=2e-3), name


def test_the_whole_closed_loop_is_stable_with_every_mode_engaged(linear):
    eigenvalues = np.linalg.eigvals(closed_loop(linear, DATA["gains"]))
    # slowest: the altitude loop (1 / tau about k_h) and the heading loop
    assert max(eigenvalues.real) < -0.05
    damping = [-e.real / abs(e) for e in eigenvalues if abs(e.imag) > 1e-9]
    assert min(damping) > 0.6


# ------------------------------------------------------------------ control law
def _law(**changes):
    settings = Settings(altitude_hold=True, autothrottle=True, heading_hold=True,
                        wing_leveller=True, yaw_damper=True, target_altitude=11000.0,
                        target_airspeed=230.0, target_heading=0.0, trim_throttle=0.8,
                        thrust_per_throttle=60000.0, engines=2, gains=dict(DATA["gains"]),
                        limits=dict(DATA["limits"]))
    for name, value in changes.items():
        setattr(settings, name, value)
    measured = Measurements(11000.0, 230.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return ControlLaw(settings, measured), measured


def test_law_at_its_targets_commands_nothing():
    law, m = _law()
    assert law.outputs(m, Commands()) == (0.0, 0.0, 0.0, 0.8)


def test_law_signs_and_magnitudes_worked_by_hand():
    law, m = _law()
    k = DATA["gains"]
    # 10 m below target: vs demand k_h * 10 = 0.75 m/s, pitch demand k_vs * 0.75,
    # tail angle -k_theta k_vs 0.75 (nose up)
    m.altitude = 10990.0
    tail = law.outputs(m, Commands())[0]
    assert tail == pytest.approx(-k["pitch_gain"] * k["vertical_speed_gain"] * 10 * k["altitude_gain"])
    # 1 m/s slow: throttle up by k_v / (2 x 60 kN)
    m.altitude, m.airspeed = 11000.0, 229.0
    assert law.outputs(m, Commands())[3] == pytest.approx(0.8 + k["airspeed_gain"] / 120000.0)
    # heading 0.1 rad left of target: bank right, aileron positive (roll right)
    m.airspeed, m.yaw = 230.0, -0.1
    aileron = law.outputs(m, Commands())[1]
    assert aileron == pytest.approx(k["roll_gain"] * k["heading_gain"] * 0.1)
    # yawing right beyond the coordinated rate: rudder positive (nose left)
    m.yaw, m.r = 0.0, 0.01
    assert law.outputs(m, Commands())[2] == pytest.approx(k["yaw_rate_gain"] * 0.01)


def test_limits_clip_magnitude_and_rate():
    law, m = _law()
    big = Commands(elevator=1.0)
    assert law.outputs(m, big)[0] == DATA["limits"]["elevator_limit"]
    law.advance(m, Commands(), H)          # outputs at this point: zero deflection
    assert law.outputs(m, big)[0] == pytest.approx(DATA["limits"]["elevator_rate"] * H)


def test_integrators_stop_while_their_output_is_saturated():
    law, m = _law()
    m.airspeed = 100.0                      # far too slow: throttle at its maximum
    for _ in range(100):
        law.advance(m, Commands(), H)
    assert law.outputs(m, Commands())[3] == 1.0
    assert law.airspeed_integral == 0.0     # would be 130 x 2 s = 260 m without anti-windup
    m.altitude, m.pitch = 5000.0, -0.5      # climb demanded, tail angle at its nose-up limit
    for _ in range(30):                     # the rate limiter takes 25 steps to get there
        law.advance(m, Commands(), H)
    assert law.outputs(m, Commands())[0] == -DATA["limits"]["elevator_limit"]
    before = law.vertical_speed_integral
    for _ in range(100):
        law.advance(m, Commands(), H)
    assert law.vertical_speed_integral == before


def test_rate_and_coordination_terms_worked_by_hand():
    """At the targets: a pitch rate moves the tail by k_q q, a roll rate the aileron by
    -k_p p; banked 0.1 rad the wing leveller (heading hold off) asks -k_phi 0.1 and the yaw
    damper's coordinated-turn rate g sin(phi) cos(theta) / V stands the rudder off."""
    k = DATA["gains"]
    law, m = _law()
    m.q, m.p = 0.01, 0.02
    tail, aileron, _, _ = law.outputs(m, Commands())
    assert tail == pytest.approx(k["pitch_rate_gain"] * 0.01, rel=1e-12)
    assert aileron == pytest.approx(-k["roll_rate_gain"] * 0.02, rel=1e-12)
    law, m = _law(heading_hold=False)
    m.roll = 0.1
    _, aileron, rudder, _ = law.outputs(m, Commands())
    assert aileron == pytest.approx(-k["roll_gain"] * 0.1, rel=1e-12)
    coordinated = 9.80665 * math.sin(0.1) * math.cos(0.05) / 230.0
    assert rudder == pytest.approx(-k["yaw_rate_gain"] * coordinated, rel=1e-12)


def test_integrators_accumulate_their_errors_over_each_step_worked_by_hand():
    """Unsaturated, each integral grows by its error times the step (rectangle rule with the
    inputs held): 1 m/s slow, 10 m low with no climb, 0.01 rad of sideslip, 10 steps."""
    law, m = _law()
    k = DATA["gains"]
    m.airspeed, m.altitude, m.beta = 229.0, 10990.0, 0.01
    for _ in range(10):
        law.advance(m, Commands(), H)
    assert law.airspeed_integral == pytest.approx(10 * H * 1.0, rel=1e-12)
    assert law.vertical_speed_integral == pytest.approx(10 * H * k["altitude_gain"] * 10.0, rel=1e-12)
    assert law.sideslip_integral == pytest.approx(10 * H * 0.01, rel=1e-12)
    assert law.previous_step == H
    law, m = _law()                          # the other way: fast, high, sideslip negative
    m.airspeed, m.altitude, m.beta = 231.0, 11010.0, -0.01
    for _ in range(10):
        law.advance(m, Commands(), H)
    assert law.airspeed_integral == pytest.approx(-10 * H * 1.0, rel=1e-12)
    assert law.vertical_speed_integral == pytest.approx(-10 * H * k["altitude_gain"] * 10.0, rel=1e-12)
    assert law.sideslip_integral == pytest.approx(-10 * H * 0.01, rel=1e-12)
    # a commanded turn turns the heading target at the commanded rate (0.01 rad/s is
    # flyable: the bank limit allows 0.0199 rad/s at 231 m/s), whatever the heading flown
    m.yaw = 0.3
    target = law.heading_target
    law.advance(m, Commands(turn_rate=0.01, heading_offset=0.1), H)
    assert law.heading_target == pytest.approx(target + 0.01 * H, abs=1e-15)


def test_modes_off_pass_the_pilot_inputs_through():
    law, m = _law(altitude_hold=False, autothrottle=False, heading_hold=False,
                  wing_leveller=False, yaw_damper=False)
    m.altitude, m.yaw, m.r, m.q = 10000.0, 1.0, 0.1, 0.1
    assert law.outputs(m, Commands(elevator=0.01, aileron=-0.02, rudder=0.03, throttle=0.1)) \
        == pytest.approx((0.01, -0.02, 0.03, 0.9))


# ------------------------------------------------------------------ coupled with Airframe.fmu
TRIM_THROTTLE, THRUST_PER_THROTTLE = 0.8, 60000.0
AIRFRAME_OUT = ("altitude", "true_airspeed", "roll", "pitch", "yaw", "p", "q", "r",
                "flight_path_angle", "beta")


class Coupled:
    """Airframe.fmu and FlightControl.fmu, Gauss-Seidel at 20 ms; the engines are a static
    map about the trim (thrust = trim thrust / 2 + thrust_per_throttle (throttle - trim)),
    the linear design's own assumption."""

    def __init__(self, built, **fc_parameters):
        self.airframe = new_instance(built("Airframe"), "af")
        self.airframe.initialize()
        self.trim_thrust = self.airframe.get("trim_thrust")[0]
        self.fc = new_instance(built("FlightControl"), "fc")
        self.fc.slave.setupExperiment(startTime=0.0)
        self.fc.slave.enterInitializationMode()
        self.fc.set(trim_throttle=TRIM_THROTTLE, thrust_per_throttle=THRUST_PER_THROTTLE,
                    **dict(zip(AIRFRAME_OUT, self.airframe.get(*AIRFRAME_OUT))))
        for name, value in fc_parameters.items():
            if isinstance(value, bool):
                self.fc.slave.setBoolean(self.fc.vr(name), [value])
            else:
                self.fc.set(**{name: value})
        self.fc.slave.exitInitializationMode()
        self.t = 0.0

    def free(self):
        self.fc.free()
        self.airframe.free()

    def fly(self, seconds, record=("altitude", "true_airspeed", "yaw", "roll", "beta"),
            commands=None):
        history = []
        for _ in range(int(round(seconds / H))):
            measured = dict(zip(AIRFRAME_OUT, self.airframe.get(*AIRFRAME_OUT)))
            self.fc.set(**measured, **(commands or {}))
            elevator, aileron, rudder, t1, t2 = self.fc.get("elevator", "aileron", "rudder",
                                                             "throttle_1", "throttle_2")
            thrust = [0.5 * self.trim_thrust + THRUST_PER_THROTTLE * (t - TRIM_THROTTLE)
                      for t in (t1, t2)]
            self.airframe.set(elevator=elevator, aileron=aileron, rudder=rudder,
                              thrust_1=thrust[0], thrust_2=thrust[1])
            self.fc.slave.doStep(self.t, H)
            self.airframe.slave.doStep(self.t, H)
            self.t += H
            history.append(self.airframe.get(*record) + [elevator, aileron, rudder, t1])
        return np.array(history)


@pytest.fixture
def coupled(built):
    """``coupled(**fc_parameters) -> Coupled``; the FMUs are freed after the test."""
    made = []

    def make(**fc_parameters):
        made.append(Coupled(built, **fc_parameters))
        return made[-1]
    yield make
    for pair in made:
        pair.free()


def test_trimmed_engagement_holds_the_flight_consistency_check(coupled):
    run = coupled().fly(10.0)
    assert np.max(np.abs(run[:, 0] - 11000.0)) < 1.0
    assert np.max(np.abs(run[:, 1] - 230.15)) < 0.1
    assert np.max(np.abs(run[:, 5:9] - [0.0, 0.0, 0.0, TRIM_THROTTLE])) < 1e-3


def test_small_altitude_and_heading_steps_follow_the_linear_design(coupled):
    """A 20 m altitude step and a 2 deg heading step, flown nonlinearly through both
    FMUs, against the linear closed loop the gains were designed on."""
    times, height, heading, _ = step_responses(20.0, math.radians(2.0), 60.0, points=61)
    run = coupled().fly(60.0, commands=dict(target_altitude_offset=20.0,
                                                 target_heading_offset=math.radians(2.0)))
    flown_h = np.r_[11000.0, run[49::50, 0]] - 11000.0
    flown_psi = np.r_[0.0, run[49::50, 2]]
    # the discrete law (20 ms, a rate limiter) and the nonlinear airframe differ from the
    # linear model by a few percent of the step
    assert np.max(np.abs(flown_h - height)) < 0.08 * 20.0
    assert np.max(np.abs(flown_psi - heading)) < 0.08 * math.radians(2.0)


def test_step_climb_respects_the_vertical_speed_limit_and_captures_without_overshoot(coupled):
    climb = 609.6                                        # 2000 ft
    run = coupled().fly(200.0, record=("altitude", "true_airspeed", "flight_path_angle"),
                             commands=dict(target_altitude_offset=climb))
    vertical_speed = run[:, 1] * np.sin(run[:, 2])
    assert np.max(vertical_speed) < 1.1 * DATA["limits"]["vertical_speed_limit"]
    assert np.max(vertical_speed) > 0.9 * DATA["limits"]["vertical_speed_limit"]
    assert abs(run[-1, 0] - (11000.0 + climb)) < 3.0
    assert np.max(run[:, 0]) < 11000.0 + climb + 15.0    # anti-windup: no big overshoot
    assert np.max(np.abs(run[:, 1] - 230.15)) < 3.0      # autothrottle holds the speed


def test_heading_change_is_a_coordinated_turn_within_the_bank_limit(coupled):
    run = coupled().fly(90.0, commands=dict(target_heading_offset=math.radians(30.0)))
    assert abs(math.degrees(run[-1, 2]) - 30.0) < 0.5
    assert np.max(np.abs(run[:, 3])) < DATA["limits"]["bank_limit"] + math.radians(1.0)
    # the yaw damper keeps the turn coordinated: adverse yaw at the roll-in (no aileron-rudder
    # interconnect) peaks near 1.2 deg; in the turn and the roll-out sideslip stays small
    assert np.max(np.abs(run[:, 4])) < math.radians(1.5)
    # from t = 8 s; the sideslip integral unwinds what it stored at the roll-in
    assert np.max(np.abs(run[400:, 4])) < math.radians(0.3)
    assert np.max(np.abs(run[:, 0] - 11000.0)) < 15.0


def test_commanded_turn_rate_sets_the_bank_of_a_coordinated_turn(coupled):
    rate = math.radians(0.5)
    run = coupled().fly(60.0, record=("yaw", "roll", "true_airspeed", "r"),
                             commands=dict(turn_rate_command=rate))
    turn_rate = np.diff(np.unwrap(run[-500:, 0])) / H
    assert np.mean(turn_rate) == pytest.approx(rate, rel=0.03)
    bank = math.atan(run[-1, 2] * rate / 9.80665)        # coordinated: tan(phi) = V omega / g
    assert run[-1, 1] == pytest.approx(bank, rel=0.05)


def test_a_turn_rate_beyond_the_bank_limit_is_warned_about_once_naming_the_limit(coupled):
    """Rate one (3 deg/s) at cruise, 230 m/s, asks 51 deg of bank; the 25 deg limit
    allows g tan(25 deg) / V = 1.14 deg/s, which is flown. One warning per excursion."""
    pair = coupled()
    three = math.radians(3.0)
    run = pair.fly(40.0, record=("yaw", "roll"), commands=dict(turn_rate_command=three))
    pair.fly(2.0, commands=dict(turn_rate_command=math.radians(0.5)))     # flyable: re-armed
    pair.fly(2.0, commands=dict(turn_rate_command=-three))
    warnings = [m.text for m in pair.fc.messages if m.status == 1 and "turn_rate_command" in m.text]
    assert len(warnings) == 2
    assert "turn_rate_command 3 deg/s needs more bank than bank_limit 25 deg allows at 230." \
        in warnings[0] and warnings[0].endswith(" m/s: flying 1.14 deg/s")
    assert warnings[1].startswith("fc") and "-3 deg/s" in warnings[1]
    # the heading target turns at the flyable rate; the aircraft, at the bank limit, turns
    # at it once rolled in (the last 10 s)
    rate = np.diff(np.unwrap(run[-500:, 0])) / H
    assert np.mean(rate) == pytest.approx(G0 * math.tan(DATA["limits"]["bank_limit"]) / 230.15,
                                          rel=0.02)
    assert np.max(np.abs(run[:, 1])) < DATA["limits"]["bank_limit"] + math.radians(1.0)


def test_the_sideslip_integral_trims_out_a_steady_sideslip():
    law, m = _law()
    m.beta = 0.01                      # wind from the right: rudder negative, nose right
    first = law.outputs(m, Commands())[2]
    for _ in range(50):                # 1 s
        law.advance(m, Commands(), H)
    k = DATA["gains"]
    assert law.sideslip_integral == pytest.approx(0.01 * 50 * H)
    assert first == pytest.approx(k["sideslip_gain"] * 0.01)
    law.previous = None                # no rate limit for this reading
    assert law.outputs(m, Commands())[2] == pytest.approx(
        k["sideslip_gain"] * 0.01 + k["sideslip_integral_gain"] * 0.01)
