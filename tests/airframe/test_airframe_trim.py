"""Trim: residuals below 1e-9 of the weight, and the steady-flight relations by hand."""

from __future__ import annotations

import math

import pytest

from airframe_setup import CRUISE_ALTITUDE, CRUISE_SPEED, default_model

from fmus.airframe.trim import trim
from fmus.common.isa import G0

CONDITIONS = [  # (altitude, speed, flight-path angle, bank)
    (CRUISE_ALTITUDE, CRUISE_SPEED, 0.0, 0.0),       # straight and level cruise
    (3000.0, 150.0, 0.05, 0.0),                     # steady climb
    (6000.0, 180.0, -0.04, 0.0),                    # steady descent
    (CRUISE_ALTITUDE, CRUISE_SPEED, 0.0, math.radians(25.0)),   # coordinated turn
    (3000.0, 150.0, 0.03, math.radians(-20.0)),    # climbing turn to the left
]


def _wind_bank(quaternion, alpha):
    """Bank angle of the wind axes: C_wn = R_y(alpha)^T C_bn (beta = 0)."""
    e0, e1, e2, e3 = quaternion
    c23 = 2.0 * (e2 * e3 + e0 * e1)
    c13 = 2.0 * (e1 * e3 - e0 * e2)
    c33 = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3
    return math.atan2(c23, math.cos(alpha) * c33 - math.sin(alpha) * c13)


@pytest.mark.parametrize("dof", [4, 6])
@pytest.mark.parametrize("altitude, speed, gamma, bank", CONDITIONS)
def test_consistency_trim_residuals_are_below_1e_9_of_the_weight(dof, altitude, speed, gamma, bank):
    model = default_model()
    solution = trim(model, dof, altitude, speed, gamma, bank)
    assert solution.residual < 1e-9
    derivative = (model.derivatives_4dof if dof == 4 else model.derivatives_6dof)(solution.state)
    if dof == 4:
        # V, gamma, p, q, alpha steady: each rate times its force scale below 1e-9 of W
        assert abs(derivative[0]) < 1e-9 * G0
        assert abs(derivative[1]) * speed < 1e-9 * G0
        assert abs(derivative[4]) == 0.0 and abs(derivative[6]) < 1e-9 * G0 / speed
        assert derivative[9] == pytest.approx(speed * math.sin(gamma), rel=1e-12)
        # steady turn: chi_dot = g tan(mu) / V
        assert derivative[2] == pytest.approx(G0 * math.tan(bank) / speed, rel=1e-9, abs=1e-15)
    else:
        assert max(abs(x) for x in derivative[:3]) < 1e-9 * G0
        # coordinated: turn rate = g tan(mu) / V with mu the bank of the wind axes, here
        # from the body attitude rotated back by alpha (beta is below 1e-4)
        assert abs(solution.beta) < 1e-4
        mu = _wind_bank(solution.state[6:10], solution.alpha)
        assert solution.turn_rate == pytest.approx(G0 * math.tan(mu) / speed, rel=1e-4, abs=1e-15)
    assert -0.0873 < solution.alpha < 0.2094


def test_level_trim_balances_lift_weight_and_thrust_drag_by_hand():
    model = default_model()
    solution = trim(model, 4, CRUISE_ALTITUDE, CRUISE_SPEED)
    _, extra = model.derivatives_4dof(solution.state, detail=True)
    weight = model.mass * G0
    alpha, thrust = solution.alpha, solution.thrust
    assert extra["lift"] + thrust * math.sin(alpha) == pytest.approx(weight, rel=1e-12)
    assert thrust * math.cos(alpha) == pytest.approx(extra["drag"], rel=1e-12)
    # specific force: -g cos(theta) along body z, g sin(theta) along x (theta = alpha here)
    fx, fy, fz = extra["accel"]
    assert (fx, fz) == pytest.approx((G0 * math.sin(alpha), -G0 * math.cos(alpha)), rel=1e-9)


def test_climb_needs_the_weight_component_as_extra_thrust():
    model = default_model()
    level = trim(model, 4, 3000.0, 150.0)
    climb = trim(model, 4, 3000.0, 150.0, gamma=0.05)
    weight = model.mass * G0
    # T cos(a) - D = W sin(gamma); the drag changes only through the lift, W cos(gamma)
    assert climb.thrust - level.thrust == pytest.approx(weight * math.sin(0.05), rel=0.01)


def test_consistency_4dof_and_6dof_trims_agree_wings_level():
    model = default_model()
    four = trim(model, 4, CRUISE_ALTITUDE, CRUISE_SPEED, gamma=0.02)
    six = trim(model, 6, CRUISE_ALTITUDE, CRUISE_SPEED, gamma=0.02)
    assert (six.alpha, six.delta_t, six.thrust) == pytest.approx(
        (four.alpha, four.delta_t, four.thrust), rel=1e-9)
    assert six.beta == six.aileron == six.rudder == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("dof", [4, 6])
def test_trim_with_flap_and_elastic_twist_keeps_both_and_balances_by_hand(dof):
    from fmus.common.isa import atmosphere
    model = default_model()
    model.twist_stbd = model.twist_port = 0.01     # the structure's twist, kept by trim
    solution = trim(model, dof, 3000.0, 150.0, flap=0.1)
    assert (model.flap, model.twist_stbd, model.twist_port) == (0.1, 0.01, 0.01)
    # level flight by hand with the flap and twist lift: L + T sin(alpha) = W
    _, _, rho, sound = atmosphere(3000.0)
    lift = model.aero.forces(solution.alpha, solution.beta, 150.0, 0.5 * rho * 150.0 ** 2,
                             150.0 / sound, 0, 0, 0, 0)[0]
    assert lift + solution.thrust * math.sin(solution.alpha) == pytest.approx(model.mass * G0,
                                                                             rel=1e-9)
    # the flap's C_L,F delta_F = 0.12 and the twist's a_WB k_twist theta = 0.02 (both times
    # k_M) replace wing-body angle of attack: alpha falls by about (0.12 + 0.02) / a_WB
    clean_model = default_model()
    clean = trim(clean_model, dof, 3000.0, 150.0)
    k = model.aero.compressibility(150.0 / sound)
    assert clean.alpha - solution.alpha == pytest.approx(0.14 * k / model.aero.lift_slope(150.0 / sound),
                                                         rel=0.15)


def test_trim_refuses_stall_travel_and_negative_thrust_naming_the_limit():
    from fmus.airframe.trim import StallError, TrimError, trim_4dof, trim_6dof
    model = default_model()
    for solver in (trim_4dof, trim_6dof):
        with pytest.raises(StallError, match=r"beyond stall at 110\.0 m/s, 11000 m: wing-body "
                                             r"C_L 2\.\d+ exceeds C_Lmax 1\.400 at flap 0\.0 deg"):
            solver(model, 11000.0, 110.0)
        with pytest.raises(TrimError, match=r"flap 45\.84 deg is beyond its travel 0\.0 \.\. 40\.0 deg"):
            solver(model, 3000.0, 150.0, flap=0.8)
        with pytest.raises(TrimError, match=r"thrust -\d+\.\d\d kN is negative: the descent is "
                                            r"steeper than the glide"):
            solver(model, 3000.0, 150.0, gamma=-0.15)
        # beyond stall the linear model still trims when asked to (the analyses flag it)
        assert solver(model, 11000.0, 110.0, check_stall=False).alpha > math.radians(15.0)
    with pytest.raises(StallError):
        trim(model, 6, 11000.0, 110.0)
    with pytest.raises(ValueError, match="must be 4 or 6"):
        trim(model, 5, 11000.0, 230.0)


def test_trim_6dof_with_its_defaults_reports_its_residuals():
    from fmus.airframe.trim import trim_6dof
    model = default_model()
    solution = trim_6dof(model, CRUISE_ALTITUDE, CRUISE_SPEED, bank=0.3)  # a turn: Newton works
    assert model.flap == 0.0 and solution.residual < 1e-9 and solution.iterations > 0
    assert len(solution.residuals) == 7
    assert max(abs(r) for r in solution.residuals) == solution.residual


def test_a_sideslipping_6dof_state_flies_the_asked_flight_path_angle():
    # state_6dof with beta 0.1, bank 0.4, gamma 0.05: the NED velocity (scipy rotation of
    # the body velocity) climbs at gamma; the body velocity is V (cos a cos b, sin b, sin a cos b)
    import numpy as np
    from scipy.spatial.transform import Rotation

    from fmus.airframe.trim import state_6dof
    speed, alpha, beta, gamma, phi, heading = 200.0, 0.06, 0.1, 0.05, 0.4, 0.3
    s = state_6dof(speed, 5000.0, gamma, phi, heading, alpha, beta, 0.0)
    assert s[:3] == pytest.approx([speed * math.cos(alpha) * math.cos(beta), speed * math.sin(beta),
                                   speed * math.sin(alpha) * math.cos(beta)], rel=1e-15)
    e0, e1, e2, e3 = s[6:10]
    ned = Rotation.from_quat([e1, e2, e3, e0]).apply(s[:3])
    assert math.asin(-ned[2] / speed) == pytest.approx(gamma, abs=1e-12)
    assert s[10:13] == [0.0, 0.0, 5000.0] and s[3:6] == [0.0, 0.0, 0.0]


def test_stall_limits_by_hand():
    from fmus.airframe.trim import cl_max, stall_problems, state_4dof
    from fmus.common.isa import atmosphere
    assert cl_max(default_model().aero.data_values, 0.5) == pytest.approx(1.40 + 1.60 * 0.5)
    model = default_model()
    model.set_controls(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    _, _, rho, sound = atmosphere(11000.0)
    k = model.aero.compressibility(110.0 / sound)
    expected = k * 5.0 * (0.45 + 0.034907)         # C_L,WB = k_M a_WB (alpha - alpha_0)
    problems = stall_problems(model, 0.45, 110.0, 11000.0)
    assert problems[0].startswith(f"wing-body C_L {expected:.3f} exceeds C_Lmax 1.400")
    assert problems[1].startswith("angle of attack 25.78 deg exceeds the stall angle alpha_stall 15.00")
    assert len(stall_problems(model, 0.3, 110.0, 11000.0)) == 1     # C_L 1.26: alpha only
    assert stall_problems(model, 0.1, 230.0, 11000.0) == []
    assert state_4dof(200.0, 5000.0, 0.1, 0.0, 0.2, 0.05) == [200.0, 0.1, 0.2, 0.0, 0.0, 0.0, 0.05,
                                                              0.0, 0.0, 5000.0]


def test_newton_says_when_it_does_not_converge():
    from fmus.airframe.trim import TrimError, _newton
    # x^2 + 1 has no zero: one Newton step from 1 lands at 0, residual 1
    with pytest.raises(TrimError, match=r"did not converge: residual 1 of the weight"):
        _newton(lambda x: [x[0] * x[0] + 1.0], [1.0], (1e-6,), 1e-12, max_iterations=1)


def test_trim_4dof_reports_its_iterations_and_residuals():
    from fmus.airframe.trim import trim_4dof
    solution = trim_4dof(default_model(), 3000.0, 150.0, gamma=0.05)
    assert solution.iterations > 0 and len(solution.residuals) == 3
    assert max(abs(r) for r in solution.residuals) == solution.residual < 1e-9
