"""Linearised modes: 4-DOF and 6-DOF agree; the book's approximations (4.124, 4.129, 4.132)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airframe_setup import CRUISE_ALTITUDE, CRUISE_SPEED, default_model

from fmus.airframe.analysis.modes import (approximations, by_name, eigenvalue_from_period,
                                          identify_modes, linearise)
from fmus.airframe.trim import trim
from fmus.common.isa import G0


def modes_of(dof, altitude=CRUISE_ALTITUDE, speed=CRUISE_SPEED):
    model = default_model()
    solution = trim(model, dof, altitude, speed)
    return model, solution, by_name(identify_modes(linearise(model, solution, dof), dof))


@pytest.mark.parametrize("altitude, speed", [(CRUISE_ALTITUDE, CRUISE_SPEED), (3000.0, 140.0)])
def test_consistency_4dof_and_6dof_agree_on_the_longitudinal_modes_wings_level(altitude, speed):
    _, _, four = modes_of(4, altitude, speed)
    _, _, six = modes_of(6, altitude, speed)
    for name in ("short period", "phugoid", "height"):
        # the same planar rigid-body physics in wind and in body axes: equal up to the
        # central-difference error of the Jacobians (about 1e-8 relative)
        assert six[name].eigenvalue == pytest.approx(four[name].eigenvalue, rel=1e-6), name


def test_the_expected_modes_exist_and_are_plausible_for_a_transport():
    _, _, four = modes_of(4)
    _, _, six = modes_of(6)
    sp, ph = four["short period"], four["phugoid"]
    assert 0.3 < sp.damping_ratio < 0.8 and 1.0 < sp.natural_frequency < 3.0
    assert 0.0 < ph.damping_ratio < 0.1 and 60.0 < ph.period < 150.0
    assert 0.5 < four["roll subsidence"].time_constant < 3.0
    dutch = six["Dutch roll"]
    assert dutch.oscillatory and 0.0 < dutch.damping_ratio < 0.3
    assert abs(six["spiral"].eigenvalue.real) < 0.05          # slow, either sign
    assert six["roll subsidence"].time_constant == pytest.approx(
        four["roll subsidence"].time_constant, rel=0.05)     # J_xz coupling only


def test_book_approximations_are_close_to_the_eigenvalues():
    model, solution, four = modes_of(4)
    approx = approximations(model, solution)
    # the two-state short period (L_alpha kept) neglects the speed and flight-path
    # coupling: a few percent at cruise
    assert approx.short_period_frequency == pytest.approx(four["short period"].natural_frequency, rel=0.02)
    assert approx.short_period_damping == pytest.approx(four["short period"].damping_ratio, rel=0.05)
    # 4.132 Lanchester: omega = sqrt(2) g / V by hand. It takes L_V = 2 L / V; with the
    # lift slope rising with Mach, L_V is larger (about 3 L / V at Mach 0.78), and the
    # eigenvalue follows the book's 4.131 before that step, omega^2 = g L_V / (m V), within
    # what the two-state form leaves out: the density gradient (5 percent without
    # compressibility) and the speed-dependent pitching moment M_V that compressibility adds
    assert approx.phugoid_frequency == pytest.approx(math.sqrt(2) * G0 / CRUISE_SPEED, rel=1e-12)
    lift_v, _ = _speed_derivatives(model, solution, CRUISE_ALTITUDE, CRUISE_SPEED)
    assert four["phugoid"].natural_frequency == pytest.approx(
        math.sqrt(G0 * lift_v / (model.mass * CRUISE_SPEED)), rel=0.15)
    assert lift_v > 2.5 * model.mass * G0 / CRUISE_SPEED
    # 4.124 is exact for the 4-DOF roll equation p_dot = L_p p / I_x
    assert approx.roll_time_constant == pytest.approx(four["roll subsidence"].time_constant, rel=1e-6)


def _speed_derivatives(model, solution, altitude, speed, dv=0.1):
    """L_V, D_V at constant alpha by central differences of the aerodynamics (step 0.1 m/s,
    not the code's 1e-3 m/s: truncation about 5e-6 relative with the wave drag's
    (M - M_crit)^4 curvature at cruise, 1e-7 below the drag rise)."""
    from fmus.common.isa import atmosphere
    _, _, rho, sound = atmosphere(altitude)

    def lift_drag(v):
        f = model.aero.forces(solution.alpha, 0.0, v, 0.5 * rho * v * v, v / sound, 0, 0, 0, 0)
        return np.array(f[:2])

    return (lift_drag(speed + dv) - lift_drag(speed - dv)) / (2 * dv)


@pytest.mark.parametrize("altitude, speed", [(CRUISE_ALTITUDE, CRUISE_SPEED), (3000.0, 140.0)])
def test_phugoid_damping_is_4_132_and_the_book_short_period_drops_l_alpha(altitude, speed):
    model, solution, four = modes_of(4, altitude, speed)
    approx = approximations(model, solution)
    lift_v, drag_v = _speed_derivatives(model, solution, altitude, speed)
    # 4.132: zeta = D_V / (sqrt(2) L_V)
    assert approx.phugoid_damping == pytest.approx(drag_v / (math.sqrt(2) * lift_v), rel=1e-4)
    # 4.129 by hand from M_alpha, M_q of a central difference of the pitching moment
    from fmus.common.isa import atmosphere
    _, _, rho, sound = atmosphere(altitude)
    qbar = 0.5 * rho * speed * speed

    def moment(alpha=solution.alpha, q=0.0):
        return model.aero.forces(alpha, 0.0, speed, qbar, speed / sound, 0, q, 0, 0)[4]

    m_alpha = (moment(alpha=solution.alpha + 1e-4) - moment(alpha=solution.alpha - 1e-4)) / 2e-4
    m_q = (moment(q=1e-4) - moment(q=-1e-4)) / 2e-4   # linear in q: exact up to rounding
    assert approx.short_period_frequency_book == pytest.approx(math.sqrt(-m_alpha / model.iyy), rel=1e-6)
    assert approx.short_period_damping_book == pytest.approx(
        -m_q / (2 * math.sqrt(-m_alpha * model.iyy)), rel=1e-6)
    # leaving L_alpha (and M_alpha_dot) out underestimates the damping by half or more
    assert approx.short_period_damping_book < 0.6 * four["short period"].damping_ratio


def test_phugoid_damping_below_the_drag_rise_is_lanchester_one_over_sqrt2_l_over_d():
    # at Mach 0.42 there is no wave drag, so D_V / L_V = D / L (both ~ V^2 at fixed alpha)
    # up to the lift-slope change with Mach; 4.132 then reads 1 / (sqrt(2) L / D)
    model, solution, _ = modes_of(4, 3000.0, 140.0)
    approx = approximations(model, solution)
    weight = model.mass * G0
    lift_to_drag = (weight - solution.thrust * math.sin(solution.alpha)) / (
        solution.thrust * math.cos(solution.alpha))
    assert approx.phugoid_damping == pytest.approx(1 / (math.sqrt(2) * lift_to_drag), rel=0.05)


def test_variation_with_speed_follows_4_133():
    # short-period frequency grows about in proportion to the EAS at a given altitude;
    # the phugoid period grows in proportion to V (omega ~ sqrt(2) g / V)
    _, _, slow = modes_of(4, 6000.0, 160.0)
    _, _, fast = modes_of(4, 6000.0, 200.0)
    ratio = fast["short period"].natural_frequency / slow["short period"].natural_frequency
    assert ratio == pytest.approx(200.0 / 160.0, rel=0.1)
    assert fast["phugoid"].period / slow["phugoid"].period == pytest.approx(200.0 / 160.0, rel=0.15)


def test_eigenvalue_of_a_period_and_damping_round_trips():
    e = eigenvalue_from_period(5.0, 0.4)
    assert 2 * math.pi / e.imag == pytest.approx(5.0) and -e.real / abs(e) == pytest.approx(0.4)
    assert np.isfinite(e)


def test_approximations_of_a_6dof_trim_equal_those_of_the_4dof_trim():
    # wings level the two models are the same physics: the 6-DOF branch (speed from u, v, w)
    four_model, four_trim, _ = modes_of(4)
    six_model, six_trim, _ = modes_of(6)
    four, six = approximations(four_model, four_trim), approximations(six_model, six_trim)
    for name in ("short_period_frequency", "short_period_damping", "phugoid_damping",
                 "roll_time_constant", "short_period_frequency_book", "short_period_damping_book"):
        assert getattr(six, name) == pytest.approx(getattr(four, name), rel=1e-6), name


def test_dimensional_derivatives_by_central_differences_with_other_steps():
    from fmus.airframe.analysis.modes import dimensional_derivatives
    from fmus.common.isa import atmosphere
    model, solution, _ = modes_of(4)
    dd = dimensional_derivatives(model, solution)
    _, _, rho, sound = atmosphere(CRUISE_ALTITUDE)
    v = CRUISE_SPEED
    qbar = 0.5 * rho * v * v

    def f(alpha=solution.alpha, q=0.0, alpha_dot=0.0, p=0.0):
        return model.aero.forces(alpha, 0.0, v, qbar, v / sound, p, q, 0.0, alpha_dot)

    h = 1e-4
    lift_alpha = (f(alpha=solution.alpha + h)[0] - f(alpha=solution.alpha - h)[0]) / (2 * h)
    assert dd["Z_alpha"] == pytest.approx(lift_alpha + solution.thrust * math.cos(solution.alpha),
                                          rel=1e-7)
    assert dd["M_q"] == pytest.approx((f(q=h)[4] - f(q=-h)[4]) / (2 * h), rel=1e-7)
    assert dd["M_alpha_dot"] == pytest.approx((f(alpha_dot=h)[4] - f(alpha_dot=-h)[4]) / (2 * h),
                                              rel=1e-7)
    assert dd["L_p"] == pytest.approx((f(p=h)[3] - f(p=-h)[3]) / (2 * h), rel=1e-7)
    assert (dd["lift"], dd["drag"]) == pytest.approx(f()[:2], rel=1e-15)
    assert dd["speed"] == v


def test_modes_are_named_from_their_eigenvalues():
    """identify_modes on matrices with known eigenvalues, an overdamped short period too."""
    def with_eigenvalues(values):
        blocks = []
        for e in values:
            if isinstance(e, complex):
                blocks.append(np.array([[e.real, e.imag], [-e.imag, e.real]]))
            else:
                blocks.append(np.array([[e]]))
        size = sum(len(b) for b in blocks)
        a, k = np.zeros((size, size)), 0
        for b in blocks:
            a[k:k + len(b), k:k + len(b)] = b
            k += len(b)
        return a

    lateral_4 = with_eigenvalues([-0.6, 0.0])
    lateral_6 = with_eigenvalues([complex(-0.1, 1.1), -1.5, 0.004])
    underdamped = with_eigenvalues([complex(-0.5, 1.3), complex(-0.003, 0.08), -1e-4])
    overdamped = with_eigenvalues([-3.0, -2.0, complex(-0.003, 0.08), -1e-4])
    four = by_name(identify_modes({"longitudinal": underdamped, "lateral": lateral_4}, 4))
    assert four["short period"].eigenvalue == pytest.approx(complex(-0.5, 1.3))
    assert four["phugoid"].eigenvalue == pytest.approx(complex(-0.003, 0.08))
    assert four["height"].eigenvalue == pytest.approx(-1e-4)
    assert four["roll subsidence"].eigenvalue == pytest.approx(-0.6)
    assert four["bank (neutral)"].eigenvalue == pytest.approx(0.0, abs=1e-15)
    slow = identify_modes({"longitudinal": overdamped, "lateral": lateral_6}, 6)
    names = [m.name for m in slow]
    assert names == ["phugoid", "short period (real)", "short period (real)", "height",
                     "Dutch roll", "roll subsidence", "spiral"]
    values = {m.name: m.eigenvalue for m in slow}
    assert values["spiral"] == pytest.approx(0.004) and values["roll subsidence"] == pytest.approx(-1.5)
    assert sorted(m.eigenvalue.real for m in slow if m.name == "short period (real)") == \
        pytest.approx([-3.0, -2.0])


def test_thrust_slopes_enter_the_axial_force_and_the_pitching_moment_only():
    """With the thrust following speed and altitude, the longitudinal matrix changes by
    hand-derived terms: d(u')/du = (dT/dV)(u0/V0)/m, d(u')/dh = (dT/dh)/m (thrust along
    the body x axis), d(q')/dx = dz dT/dx / Iyy (the engines' offset below the CG; the
    pitching moment's alpha-dot term, alpha' = (u w' - w u') / V^2, adds 0.15 % through
    u'), and nothing in the kinematics; the trim's thrust is left on the model."""
    model = default_model()
    solution = trim(model, 6, CRUISE_ALTITUDE, CRUISE_SPEED)
    thrust = model.thrust
    fixed = linearise(model, solution, 6)["longitudinal"]
    slopes = (90.0, -9.0)
    varying = linearise(model, solution, 6, slopes)["longitudinal"]
    assert model.thrust == thrust
    u0, w0 = solution.state[0], solution.state[2]
    speed = math.hypot(u0, w0)
    change = varying - fixed
    mass = model.mass
    # central differences of a linear thrust term: exact but for rounding
    assert change[0, 0] == pytest.approx(slopes[0] * u0 / speed / mass, rel=1e-5)
    assert change[0, 1] == pytest.approx(slopes[0] * w0 / speed / mass, rel=1e-4)
    assert change[0, 4] == pytest.approx(slopes[1] / mass, rel=1e-5)
    arm = model.thrust_pitch / thrust                    # (z_engine - z_cg) per newton
    assert change[2, 0] == pytest.approx(arm * slopes[0] * u0 / speed / model.iyy, rel=3e-3)
    assert change[2, 4] == pytest.approx(arm * slopes[1] / model.iyy, rel=3e-3)
    assert np.abs(change[[3, 4]]).max() < 1e-9 * np.abs(fixed).max()
    # w' through the tail's alpha-dot lift only: a thousandth of u''s change
    assert np.abs(change[1]).max() < 1e-3 * np.abs(change[0]).max()
