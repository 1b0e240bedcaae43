"""FlightControl: the tests mutation testing asked for (tools/mutation.toml, [flight_control]).

Two kinds of independent reference:

* the plain-float control law (`control_law.py`) differentiated numerically about the
  trim and coupled with the airframe's linear model gives the closed loop as the law
  flies it. `design.closed_loop` builds the same matrix from the law's equations written
  out by hand, and `design.design` places its pairs one loop at a time on its own copy of
  the model: both are checked against this numerical Jacobian of the law (each placed
  pair must be an eigenvalue of the law closed with just the loops closed before it);
* the law's outputs worked by hand for inputs the other tests leave at zero (flight path
  angle, bank, rates, every limit and rate limit, the turn-rate command, the integrators).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib

import numpy as np
import pytest

from fmus.flight_control.control_law import (G0, Commands, ControlLaw, Measurements,
                                             Settings, clip, wrap)
from fmus.flight_control.design import (H, P, PHI, PSI, Q, R, THETA, U, V, W, closed_loop,
                                        design, linear_airframe, pair)
from fmus.flight_control.fmu import DATA_FILE

DATA = tomllib.loads(DATA_FILE.read_text())
GAINS, LIMITS = DATA["gains"], DATA["limits"]
STEP = 0.02
N_STATE = 10                    # reduced 6-DOF state u v w p q r phi theta psi h
THRUST_PER_THROTTLE = 60000.0


@pytest.fixture(scope="module")
def linear():
    return linear_airframe()


@pytest.fixture(scope="module")
def designed(linear):
    return design(linear, DATA["design"])


# ------------------------------------------------------------------ the law, numerically
def _law_at_trim(linear, gains, modes):
    speed = linear.speed
    settings = Settings(**modes, target_altitude=11000.0, target_airspeed=speed,
                        target_heading=0.0, trim_throttle=0.8,
                        thrust_per_throttle=THRUST_PER_THROTTLE, engines=2, gains=dict(gains),
                        limits=dict(LIMITS))
    return ControlLaw(settings, _measured(linear, np.zeros(N_STATE)))


def _measured(linear, x):
    """What the airframe outputs for the perturbation x of the reduced state about trim."""
    u0, w0 = linear.speed * math.cos(linear.alpha), linear.speed * math.sin(linear.alpha)
    u, v, w = u0 + x[U], x[V], w0 + x[W]
    speed = math.sqrt(u * u + v * v + w * w)
    climb = float(linear.a[H] @ x)                       # h' of the linear model
    return Measurements(altitude=11000.0 + x[H], airspeed=speed, roll=x[PHI],
                        pitch=linear.pitch + x[THETA], yaw=x[PSI], p=x[P], q=x[Q], r=x[R],
                        flight_path_angle=math.asin(climb / speed), beta=math.asin(v / speed))


def _law_rates(linear, law, y):
    """(x', z') of the linear airframe flown by ``law``; y = (x, z_vs, z_v, z_beta)."""
    x = y[:N_STATE]
    law.vertical_speed_integral, law.airspeed_integral, law.sideslip_integral = y[N_STATE:]
    law.previous = None                                  # no rate limit about a point
    m, c = _measured(linear, x), Commands()
    tail, aileron, rudder, throttle = law.outputs(m, c)
    thrust = 2 * THRUST_PER_THROTTLE * (throttle - 0.8)  # total, about the trim thrust
    x_dot = linear.a @ x + linear.b @ np.array([tail, aileron, rudder, thrust])
    before = np.array(y[N_STATE:])
    law.advance(m, c, 1.0)                               # integrals advance by rate x 1 s
    after = np.array([law.vertical_speed_integral, law.airspeed_integral,
                      law.sideslip_integral])
    return np.r_[x_dot, after - before]


def _law_matrix(linear, gains, **modes):
    """The closed loop of the law (these modes on) by central differences about the trim."""
    modes = {name: modes.get(name, False) for name in
             ("altitude_hold", "autothrottle", "heading_hold", "wing_leveller", "yaw_damper")}
    law = _law_at_trim(linear, gains, modes)
    size = N_STATE + 3
    matrix = np.empty((size, size))
    # 1e-6 on states of order 1 (rad, m/s, m): truncation ~1e-12, rounding ~1e-10
    for j in range(size):
        step = np.zeros(size)
        step[j] = 1e-6
        matrix[:, j] = (_law_rates(linear, law, step) - _law_rates(linear, law, -step)) / 2e-6
    return matrix


def _has_eigenvalue(matrix, wanted, tolerance=1e-6):
    return min(abs(np.linalg.eigvals(matrix) - wanted)) < tolerance


def test_closed_loop_is_the_control_law_differentiated(linear):
    """design.closed_loop (the law's equations written out) against the law itself."""
    everything = dict(altitude_hold=True, autothrottle=True, heading_hold=True,
                      wing_leveller=True, yaw_damper=True)
    flown = _law_matrix(linear, GAINS, **everything)
    written = closed_loop(linear, GAINS)
    # the differences' error is about 1e-9 of entries up to 1e2 (A's and the gains' scale)
    np.testing.assert_allclose(written, flown, rtol=1e-6, atol=1e-7)


def test_each_designed_pair_is_an_eigenvalue_of_the_law_with_the_loops_closed_before_it(
        linear, designed):
    """design() places each pair on its model with the inner loops closed: fly the law
    with exactly those loops (later gains zero) and find the pair."""
    k, t = dict(designed.gains), DATA["design"]
    # 1. yaw damper alone, no sideslip integral (the design adds it afterwards)
    gains = {**k, "sideslip_integral_gain": 0.0}
    assert _has_eigenvalue(_law_matrix(linear, gains, yaw_damper=True),
                           pair(t["dutch_roll_frequency"], t["dutch_roll_damping"]))
    # 2. and the wing leveller (bank demand 0)
    assert _has_eigenvalue(_law_matrix(linear, gains, yaw_damper=True, wing_leveller=True),
                           pair(t["roll_frequency"], t["roll_damping"]))
    # 3. pitch attitude alone: no vertical-speed loop, so theta_c = theta_0
    gains = {**k, "vertical_speed_gain": 0.0, "vertical_speed_integral_gain": 0.0}
    assert _has_eigenvalue(_law_matrix(linear, gains, altitude_hold=True),
                           pair(t["pitch_frequency"], t["pitch_damping"]))
    # 4. vertical speed around it, no altitude loop (vs_c = 0) and no autothrottle
    gains = {**k, "altitude_gain": 0.0}
    assert _has_eigenvalue(_law_matrix(linear, gains, altitude_hold=True),
                           pair(t["vertical_speed_frequency"], t["vertical_speed_damping"]))
    # 5. and the autothrottle
    assert _has_eigenvalue(_law_matrix(linear, gains, altitude_hold=True, autothrottle=True),
                           pair(t["airspeed_frequency"], t["airspeed_damping"]))


def test_outer_gains_and_sideslip_integral_by_hand(linear):
    # targets other than the shipped ones (whose sideslip time is 1 s: k / 1 = k * 1)
    targets = {**DATA["design"], "loop_separation": 5.0, "heading_time_constant": 20.0,
               "sideslip_integral_time": 2.0}
    k = design(linear, targets).gains
    assert k["altitude_gain"] == pytest.approx(0.3 / 5.0, rel=1e-12)
    # coordinated turn psi' = g tan(phi) / V: heading error decays with tau = V / (g k_psi)
    assert k["heading_gain"] == pytest.approx(linear.speed / (G0 * 20.0), rel=1e-12)
    assert k["sideslip_integral_gain"] == pytest.approx(k["sideslip_gain"] / 2.0, rel=1e-12)
    # the design condition: 230.15 m/s at 11 000 m (the generic transport's cruise)
    assert linear.speed == pytest.approx(230.15, rel=1e-9)


def test_pair_is_the_root_of_s2_plus_2_zeta_omega_s_plus_omega2():
    s = pair(2.0, 0.6)
    assert s == pytest.approx(complex(-1.2, 1.6), abs=1e-15)
    assert abs(s * s + 2 * 0.6 * 2.0 * s + 4.0) < 1e-14


def test_thrust_column_is_thrust_over_mass_along_body_x(linear):
    """The engines' thrust acts along body x (the Airframe's 6-DOF model): d(u')/dT = 1 / m;
    symmetric thrust has no lateral effect. (Through the downwash lag, u' changes alpha',
    so the lift and u' change by 1e-5 of that; w' by 1e-4 of 1/m.)"""
    mass = 100000.0      # the default loading (zero fuel 75 t + 25 t of fuel)
    column = linear.b[:, 3]
    assert column[U] == pytest.approx(1.0 / mass, rel=1e-4)
    assert abs(column[W]) < 1e-3 / mass
    np.testing.assert_allclose(column[[V, P, R, PHI, THETA, PSI, H]], 0.0, atol=1e-12)


def test_law_trim_rates_are_zero(linear):
    """At the trim the law commands nothing and the integrators do not move."""
    law = _law_at_trim(linear, GAINS, dict(altitude_hold=True, autothrottle=True,
                                           heading_hold=True, wing_leveller=True,
                                           yaw_damper=True))
    rates = _law_rates(linear, law, np.zeros(N_STATE + 3))
    # the linear model's own rates at its trim are zero; nothing else may add
    np.testing.assert_allclose(rates, 0.0, atol=1e-12)


# ------------------------------------------------------------------ the law by hand
def _law(**changes):
    settings = Settings(altitude_hold=True, autothrottle=True, heading_hold=True,
                        wing_leveller=True, yaw_damper=True, target_altitude=11000.0,
                        target_airspeed=230.0, target_heading=0.0, trim_throttle=0.8,
                        thrust_per_throttle=60000.0, engines=2, gains=dict(GAINS),
                        limits=dict(LIMITS))
    for name, value in changes.items():
        setattr(settings, name, value)
    measured = Measurements(11000.0, 230.0, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return ControlLaw(settings, measured), measured


def test_clip_and_wrap():
    assert clip(2.0, -1.0, 1.0) == 1.0 and clip(-2.0, -1.0, 1.0) == -1.0
    assert clip(0.5, -1.0, 1.0) == 0.5
    assert wrap(3 * math.pi / 2) == pytest.approx(-math.pi / 2, abs=1e-15)
    assert wrap(-3 * math.pi / 2) == pytest.approx(math.pi / 2, abs=1e-15)
    assert wrap(0.3) == 0.3


def test_climbing_flight_path_enters_as_v_sin_gamma():
    law, m = _law(autothrottle=False, heading_hold=False, wing_leveller=False,
                  yaw_damper=False)
    m.flight_path_angle = 0.01                  # climbing at 230 sin(0.01) = 2.29996 m/s
    k = GAINS
    tail = law.outputs(m, Commands())[0]
    # theta_c = theta_0 - k_vs vs: the attitude demand drops, the tail angle goes positive
    assert tail == pytest.approx(k["pitch_gain"] * k["vertical_speed_gain"]
                                 * 230.0 * math.sin(0.01), rel=1e-12)


def test_vertical_speed_demand_and_pitch_demand_are_limited():
    law, m = _law()
    k = GAINS
    m.altitude = 10900.0                        # 100 m low: k_h 100 = 7.5 m/s > 5.08
    tail = law.outputs(m, Commands())[0]
    assert tail == pytest.approx(-k["pitch_gain"] * k["vertical_speed_gain"] * 5.08, rel=1e-12)
    m.altitude = 11100.0
    assert law.outputs(m, Commands())[0] == pytest.approx(-tail, rel=1e-12)
    # pitch demand limited to theta_0 +- 0.2: a vertical-speed integral of 300 m asks
    # k_vs_i 300 = 0.34 rad
    m.altitude = 11000.0
    law.vertical_speed_integral = 300.0
    assert law.outputs(m, Commands())[0] == pytest.approx(-k["pitch_gain"] * 0.2, rel=1e-12)
    law.vertical_speed_integral = -300.0
    assert law.outputs(m, Commands())[0] == pytest.approx(k["pitch_gain"] * 0.2, rel=1e-12)


def test_rate_feedbacks_and_the_coordinated_yaw_rate():
    law, m = _law()
    k = GAINS
    m.q, m.p = 0.01, 0.02
    tail, aileron, rudder, _ = law.outputs(m, Commands())
    assert tail == pytest.approx(k["pitch_rate_gain"] * 0.01, rel=1e-12)
    assert aileron == pytest.approx(-k["roll_rate_gain"] * 0.02, rel=1e-12)
    assert rudder == 0.0
    # banked 0.1 rad at pitch 0.05: the coordinated yaw rate g sin(phi) cos(theta) / V,
    # flown exactly, leaves the yaw damper nothing to do
    m.q = m.p = 0.0
    m.roll = 0.1
    m.r = G0 * math.sin(0.1) * math.cos(0.05) / 230.0
    law.settings.heading_hold = law.settings.wing_leveller = False
    assert law.outputs(m, Commands())[2] == pytest.approx(0.0, abs=1e-15)
    m.r = 0.0
    assert law.outputs(m, Commands())[2] == pytest.approx(
        -k["yaw_rate_gain"] * G0 * math.sin(0.1) * math.cos(0.05) / 230.0, rel=1e-12)


def test_wing_leveller_alone_levels_and_heading_hold_turns_toward_the_target():
    law, m = _law(heading_hold=False)
    k = GAINS
    m.roll, m.yaw = 0.05, 0.3                    # the heading error is ignored
    assert law.outputs(m, Commands())[1] == pytest.approx(-k["roll_gain"] * 0.05, rel=1e-12)
    law, m = _law()
    m.yaw = 0.01
    # heading 0.01 rad right of target, offset 0.02 rad more to the right: turn right 0.01
    aileron = law.outputs(m, Commands(heading_offset=0.02))[1]
    assert aileron == pytest.approx(k["roll_gain"] * k["heading_gain"] * 0.01, rel=1e-12)
    # a large error: the bank demand stops at the bank limit (25 deg)
    m.yaw = -1.0
    assert law.outputs(m, Commands())[1] == pytest.approx(k["roll_gain"] * 0.4363, rel=1e-12)
    m.yaw = 1.0
    assert law.outputs(m, Commands())[1] == pytest.approx(-k["roll_gain"] * 0.4363, rel=1e-12)


def test_turn_rate_command_banks_to_the_coordinated_angle_even_with_heading_hold_off():
    law, m = _law(heading_hold=False, wing_leveller=False)
    k = GAINS
    rate = math.radians(1.0)
    aileron = law.outputs(m, Commands(turn_rate=rate))[1]
    assert aileron == pytest.approx(k["roll_gain"] * math.atan(230.0 * rate / G0), rel=1e-12)
    # rate one (3 deg/s) at 230 m/s asks 51 deg of bank: flown at the 25 deg limit's rate
    flyable = G0 * math.tan(0.4363) / 230.0
    assert law.turn_rate(m, Commands(turn_rate=math.radians(-3.0))) == pytest.approx(-flyable, rel=1e-12)
    assert law.turn_rate(m, Commands(turn_rate=rate)) == rate
    aileron = law.outputs(m, Commands(turn_rate=math.radians(-3.0)))[1]
    assert aileron == pytest.approx(-k["roll_gain"] * 0.4363, rel=1e-12)
    # the heading target turns at the flyable rate, and stays where the turn left it
    law.heading_target = 0.5
    law.advance(m, Commands(turn_rate=math.radians(3.0), heading_offset=0.2), STEP)
    assert law.heading_target == pytest.approx(0.5 + flyable * STEP, abs=1e-15)
    law.advance(m, Commands(), STEP)
    assert law.heading_target == pytest.approx(0.5 + flyable * STEP, abs=1e-15)
    # across +-pi it wraps
    law.heading_target = math.pi - 0.5 * rate * STEP
    law.advance(m, Commands(turn_rate=rate), STEP)
    assert law.heading_target == pytest.approx(-math.pi + 0.5 * rate * STEP, abs=1e-15)


def test_in_a_commanded_turn_heading_hold_adds_the_error_to_the_target_that_turns():
    law, m = _law()
    k = GAINS
    rate = math.radians(0.5)
    law.heading_target, m.yaw = 0.3, 0.28           # 0.02 rad behind the turning target
    bank = math.atan(230.0 * rate / G0) + k["heading_gain"] * (0.3 + 0.01 - 0.28)
    aileron = law.outputs(m, Commands(turn_rate=rate, heading_offset=0.01))[1]
    assert aileron == pytest.approx(k["roll_gain"] * bank, rel=1e-12)
    m.yaw = 0.3 - 1.0                                 # far behind: the bank limit
    assert law.outputs(m, Commands(turn_rate=rate))[1] == pytest.approx(k["roll_gain"] * 0.4363,
                                                                         rel=1e-12)


def test_every_output_is_limited_in_magnitude_both_ways():
    law, m = _law()
    for index, (command, limit) in enumerate((("elevator", "elevator_limit"),
                                              ("aileron", "aileron_limit"),
                                              ("rudder", "rudder_limit"))):
        assert law.outputs(m, Commands(**{command: 5.0}))[index] == LIMITS[limit]
        assert law.outputs(m, Commands(**{command: -5.0}))[index] == -LIMITS[limit]
    assert law.outputs(m, Commands(throttle=5.0))[3] == 1.0
    assert law.outputs(m, Commands(throttle=-5.0))[3] == 0.0


def test_every_output_is_rate_limited_about_the_last_point():
    law, m = _law()
    law.advance(m, Commands(), 0.1)             # last point: 0, 0, 0, 0.8; step 0.1 s
    up = law.outputs(m, Commands(elevator=1.0, aileron=1.0, rudder=1.0, throttle=1.0))
    down = law.outputs(m, Commands(elevator=-1.0, aileron=-1.0, rudder=-1.0, throttle=-1.0))
    spans = np.array([0.5, 0.7, 0.7, 0.25]) * 0.1   # rate x the step that followed the point
    np.testing.assert_allclose(up, np.array([0.0, 0.0, 0.0, 0.8]) + spans, rtol=1e-12)
    np.testing.assert_allclose(down, np.array([0.0, 0.0, 0.0, 0.8]) - spans, rtol=1e-12)
    assert law.previous == [0.0, 0.0, 0.0, 0.8] and law.previous_step == 0.1


def test_integrators_accumulate_error_times_step():
    law, m = _law()
    m.airspeed = 229.0                          # 1 m/s slow
    m.flight_path_angle = -0.001                # sinking at 0.23 m/s
    m.beta = 0.002
    law.advance(m, Commands(), 0.5)
    assert law.airspeed_integral == pytest.approx(1.0 * 0.5, rel=1e-12)
    assert law.vertical_speed_integral == pytest.approx(229.0 * math.sin(0.001) * 0.5, rel=1e-12)
    assert law.sideslip_integral == pytest.approx(0.002 * 0.5, rel=1e-12)
    # the integrals enter the outputs with their gains
    law.previous = None
    m.airspeed, m.flight_path_angle, m.beta = 230.0, 0.0, 0.0
    k = GAINS
    tail, _, rudder, throttle = law.outputs(m, Commands())
    assert throttle == pytest.approx(0.8 + k["airspeed_integral_gain"] * 0.5 / 120000.0, rel=1e-12)
    assert rudder == pytest.approx(k["sideslip_integral_gain"] * 0.001, rel=1e-12)
    assert tail == pytest.approx(-k["pitch_gain"] * k["vertical_speed_integral_gain"]
                                 * law.vertical_speed_integral, rel=1e-12)


def test_anti_windup_stops_each_integrator_only_in_the_direction_it_pushes():
    # throttle at its minimum, too fast: the airspeed integral stops; too slow: it runs
    law, m = _law()
    m.airspeed = 400.0
    for _ in range(10):
        law.advance(m, Commands(), 1.0)          # the throttle rate limit: 0.25 per s
    assert law.outputs(m, Commands())[3] == 0.0
    before = law.airspeed_integral
    law.advance(m, Commands(), 1.0)
    assert law.airspeed_integral == before
    m.airspeed = 229.0
    law.advance(m, Commands(), 1.0)
    assert law.airspeed_integral == before + 1.0
    # rudder at its limit by the pilot, sideslip pushing the same way: the integral stops
    law, m = _law()
    m.beta = -0.01                               # k_beta_i < 0: pushes the rudder positive
    law.advance(m, Commands(rudder=1.0), 100.0)  # a long step: no rate limit on the way
    assert law.sideslip_integral == 0.0
    assert law.outputs(m, Commands(rudder=1.0))[2] == LIMITS["rudder_limit"]
    before = law.sideslip_integral
    law.advance(m, Commands(rudder=1.0), STEP)
    assert law.sideslip_integral == before
    m.beta = 0.01                                # pushing back: it runs
    law.advance(m, Commands(rudder=1.0), STEP)
    assert law.sideslip_integral == pytest.approx(before + 0.01 * STEP, rel=1e-12)
    # tail at its nose-down limit while the error asks nose down (descend): stops
    law, m = _law()
    m.altitude = 12000.0
    law.advance(m, Commands(elevator=1.0), 100.0)
    assert law.vertical_speed_integral == 0.0    # at the limit from the start: never ran
    assert law.outputs(m, Commands(elevator=1.0))[0] == LIMITS["elevator_limit"]
    before = law.vertical_speed_integral
    law.advance(m, Commands(elevator=1.0), STEP)
    assert law.vertical_speed_integral == before
    # the nose-up limit with the same error: the integral runs (it unwinds the limit)
    law.advance(m, Commands(elevator=-1.0), 100.0)
    assert law.outputs(m, Commands(elevator=-1.0))[0] < LIMITS["elevator_limit"]
    assert law.vertical_speed_integral == pytest.approx(-5.08 * 100.0, rel=1e-12)


def test_pitch_demand_saturation_stops_the_vertical_speed_integral():
    law, m = _law()
    law.vertical_speed_integral = 300.0         # asks 0.34 rad: limited to 0.2
    m.altitude = 10990.0                        # and climb asked: pushing further
    law.advance(m, Commands(), STEP)
    assert law.vertical_speed_integral == 300.0
    m.altitude = 11010.0                        # descent asked: unwinds
    law.advance(m, Commands(), STEP)
    assert law.vertical_speed_integral == pytest.approx(300.0 - 0.75 * STEP, rel=1e-12)


def test_state_round_trip_restores_the_same_outputs():
    law, m = _law()
    m.airspeed, m.beta, m.yaw = 228.0, 0.003, 0.02
    law.advance(m, Commands(turn_rate=0.01), STEP)
    saved = law.state
    first = law.outputs(m, Commands())
    law.advance(m, Commands(), 1.0)
    law.restore(saved)
    assert law.outputs(m, Commands()) == first
    assert saved["heading_target"] == pytest.approx(0.01 * STEP, abs=1e-15)


def test_trim_throttle_and_engines_convert_thrust():
    law, m = _law()
    law.settings = dataclasses.replace(law.settings, engines=4, trim_throttle=0.6)
    m.airspeed = 229.0
    k = GAINS
    assert law.outputs(m, Commands())[3] == pytest.approx(
        0.6 + k["airspeed_gain"] / (4 * 60000.0), rel=1e-12)


def test_scenario_offsets_move_the_targets():
    law, m = _law()
    k = GAINS
    # +10 m on the target altitude: 10 m low, as in the climb by hand
    tail = law.outputs(m, Commands(altitude_offset=10.0))[0]
    assert tail == pytest.approx(-k["pitch_gain"] * k["vertical_speed_gain"] * 10.0
                                 * k["altitude_gain"], rel=1e-12)
    # +1 m/s on the target airspeed: 1 m/s slow
    throttle = law.outputs(m, Commands(airspeed_offset=1.0))[3]
    assert throttle == pytest.approx(0.8 + k["airspeed_gain"] / 120000.0, rel=1e-12)
    law.advance(m, Commands(airspeed_offset=1.0, altitude_offset=10.0), 0.5)
    assert law.airspeed_integral == pytest.approx(0.5, rel=1e-12)
    assert law.vertical_speed_integral == pytest.approx(0.75 * 0.5, rel=1e-12)


def test_anti_windup_with_errors_below_one():
    """Small errors (0 < |e| < 1) against a limit: stop when pushing into it, run otherwise."""
    # 0.5 m/s slow with the throttle at its maximum: stops; at its minimum: runs
    law, m = _law()
    m.airspeed = 229.5
    law.advance(m, Commands(throttle=5.0), 100.0)
    assert law.outputs(m, Commands(throttle=5.0))[3] == 1.0
    assert law.airspeed_integral == 0.0
    law, m = _law()
    m.airspeed = 229.5
    law.advance(m, Commands(throttle=-5.0), 100.0)
    assert law.airspeed_integral == pytest.approx(0.5 * 100.0, rel=1e-12)
    # 0.5 m/s fast at the minimum: stops; at the maximum: runs
    law, m = _law()
    m.airspeed = 230.5
    law.advance(m, Commands(throttle=-5.0), 100.0)
    assert law.airspeed_integral == 0.0
    law.advance(m, Commands(throttle=5.0), 0.001)     # at the maximum, too fast: runs
    assert law.airspeed_integral == pytest.approx(-0.5 * 0.001, rel=1e-12)
    # a climb demand of 0.3 m/s (4 m low) with the tail at its nose-up limit: stops;
    # at its nose-down limit: runs (the error pulls away from that limit)
    law, m = _law()
    m.altitude = 10996.0
    law.advance(m, Commands(elevator=-5.0), 10.0)
    assert law.vertical_speed_integral == 0.0
    law, m = _law()
    m.altitude = 10996.0
    law.advance(m, Commands(elevator=5.0), 10.0)
    assert law.vertical_speed_integral == pytest.approx(0.3 * 10.0, rel=1e-12)
    # a descent demand of 0.3 m/s at the nose-down limit: stops; at nose-up: runs
    law, m = _law()
    m.altitude = 11004.0
    law.advance(m, Commands(elevator=5.0), 10.0)
    assert law.vertical_speed_integral == 0.0
    law, m = _law()
    m.altitude = 11004.0
    law.advance(m, Commands(elevator=-5.0), 10.0)
    assert law.vertical_speed_integral == pytest.approx(-0.3 * 10.0, rel=1e-12)


def test_sideslip_anti_windup_at_the_negative_limit_and_without_an_integral_gain():
    law, m = _law()
    m.beta = 0.01                                # k_beta_i < 0: pushes the rudder negative
    law.advance(m, Commands(rudder=-1.0), 100.0)
    assert law.outputs(m, Commands(rudder=-1.0))[2] == -LIMITS["rudder_limit"]
    assert law.sideslip_integral == 0.0
    m.beta = -0.01                               # pushing back: it runs
    law.advance(m, Commands(rudder=-1.0), STEP)
    assert law.sideslip_integral == pytest.approx(-0.01 * STEP, rel=1e-12)
    # no sideslip at the limit, and a law without the sideslip integral: nothing to stop,
    # nothing divided by zero
    m.beta = 0.0
    law.advance(m, Commands(rudder=-1.0), STEP)
    assert law.sideslip_integral == pytest.approx(-0.01 * STEP, rel=1e-12)
    law, m = _law()
    law.settings.gains["sideslip_integral_gain"] = 0.0
    m.beta = 0.01
    law.advance(m, Commands(rudder=1.0), 100.0)
    assert law.outputs(m, Commands(rudder=1.0))[2] == LIMITS["rudder_limit"]


def test_with_the_roll_mode_the_turn_follows_the_bank_loops_step_response():
    """The feed-forward bank steps with the command; the heading target turns at the
    command through the second-order model (0.8 rad/s, damping 0.8), against its closed
    form; after the command ends the heading target has turned the commanded rate times
    the duration (a step and its model have the same integral)."""
    law, m = _law(heading_hold=False, wing_leveller=False, roll_mode=(0.8, 0.8))
    rate, k = math.radians(1.0), GAINS
    w, z = 0.8, 0.8
    wd = w * math.sqrt(1.0 - z * z)
    feed_forward = k["roll_gain"] * math.atan(230.0 * rate / G0)
    assert law.outputs(m, Commands(turn_rate=rate))[1] == pytest.approx(feed_forward, rel=1e-12)
    for n in range(1, 251):                                          # 5 s
        law.advance(m, Commands(turn_rate=rate), STEP)
    t = 250 * STEP
    closed = 1.0 - math.exp(-z * w * t) * (math.cos(wd * t) + z / math.sqrt(1 - z * z) * math.sin(wd * t))
    # semi-implicit Euler's error is of order w h = 0.016 of the response
    assert law.turn_reference == pytest.approx(rate * closed, rel=0.02)
    assert law.outputs(m, Commands(turn_rate=rate))[1] == pytest.approx(feed_forward, rel=1e-12)
    # the target integrates the modelled rate: behind the command by its lag, 2 zeta / w
    assert law.heading_target == pytest.approx(rate * (t - 2.0 * z / w), rel=0.1)
    for n in range(250):                                             # 10 s in all, then off
        law.advance(m, Commands(turn_rate=rate), STEP)
    for n in range(2500):                                            # 50 s to settle
        law.advance(m, Commands(), STEP)
    assert law.turn_reference == 0.0 and law.turn_reference_rate == 0.0
    assert law.heading_target == pytest.approx(rate * 10.0, rel=2e-3)
