"""The component build-up (4.46-4.47, 4.78-4.80, 4.114-4.115, 1.5.4) worked by hand."""

from __future__ import annotations

import math

import pytest

from airframe_setup import AIRCRAFT, default_model

from fmus.airframe.aerodynamics import Aerodynamics
from fmus.airframe.analysis import stability
from fmus.common.isa import atmosphere

AERO = Aerodynamics(AIRCRAFT)   # for the tests that reconfigure it; see also aero()


def aero() -> Aerodynamics:
    """A fresh model: its constructor's work then runs inside the test (mutation testing
    cannot change code that ran at import)."""
    return Aerodynamics(AIRCRAFT)
RHO, SOUND = atmosphere(11000.0)[2], atmosphere(11000.0)[3]
V = 230.15
QBAR = 0.5 * RHO * V * V
X_CG = -1.44


MACH_REF = 0.78  # the data's lift_slope_mach: there the lift slopes are the data's own


def forces(alpha=0.05, beta=0.0, p=0.0, q=0.0, r=0.0, alpha_dot=0.0, delta_t=-0.03, xi=0.0,
           zeta=0.0, flap=0.0, twist=(0.0, 0.0), mach=MACH_REF, y_cg=0.0):
    model = aero()
    model.configure(delta_t, xi, zeta, flap, twist[0], twist[1], X_CG, y_cg, 0.07)
    return model.forces(alpha, beta, V, QBAR, mach, p, q, r, alpha_dot)


def test_lift_is_the_sum_of_wing_body_and_tail_lift_by_hand():
    alpha, delta_t = 0.05, -0.03
    lift = forces(alpha=alpha, delta_t=delta_t)[0]
    # L_WB = q S a_WB (alpha - alpha_0);  alpha_T = alpha + delta_T - eps_0 - eps_alpha alpha
    wing_body = QBAR * 180.0 * 5.0 * (alpha + 0.034907)
    tail = QBAR * 40.0 * 3.5 * (alpha + delta_t - 0.017453 - 0.35 * alpha)
    assert lift == pytest.approx(wing_body + tail, rel=1e-12)


def test_pitch_rate_and_alpha_dot_tail_terms():
    # alpha_T gains q l_T / V and eps_alpha alpha_dot l_T / V, l_T = x_cg - x_T = 17.89 m
    arm = X_CG + 19.33
    base = forces()[0]
    assert forces(q=0.01)[0] - base == pytest.approx(QBAR * 40 * 3.5 * 0.01 * arm / V, rel=1e-9)
    assert forces(alpha_dot=0.01)[0] - base == pytest.approx(
        QBAR * 40 * 3.5 * 0.35 * 0.01 * arm / V, rel=1e-9)


def test_pitching_moment_about_the_cg_is_4_115():
    alpha, delta_t = 0.05, -0.03
    lift, _, _, _, moment, _, loads = forces(alpha=alpha, delta_t=delta_t)
    lift_t = loads[4]
    lift_wb = lift - lift_t
    # M = M0 + L_WB (h - h0) c - L_T l_T, h0 c = 0.12 x 5.31, h c = 1.44
    expected = (QBAR * 180 * 5.31 * -0.08 + lift_wb * (1.44 - 0.12 * 5.31)
                - lift_t * (X_CG + 19.33))
    assert moment == pytest.approx(expected, rel=1e-12)


def test_drag_components_and_korn_critical_mach_by_hand():
    # Korn: M_DD = 0.95 / cos 25 - 0.10 / cos^2 25 - C_L / (10 cos^3 25); M_crit = M_DD - 0.1077
    c = math.cos(math.radians(25.0))
    m_crit = 0.95 / c - 0.10 / c ** 2 - 0.5 / (10 * c ** 3) - (0.1 / 80) ** (1 / 3)
    assert aero().critical_mach(0.5) == pytest.approx(m_crit, rel=1e-5)
    assert m_crit == pytest.approx(1.04821 - 0.12174 - 0.06717 - 0.10772, abs=1e-5)  # 0.7516
    assert aero().wave_drag(m_crit - 0.01, 0.5) == 0.0
    assert aero().wave_drag(m_crit + 0.05, 0.5) == pytest.approx(20 * 0.05 ** 4, rel=1e-3)
    lift, drag, *_, loads = forces(alpha=0.05, delta_t=-0.03, mach=0.5)
    cl_wb = (lift - loads[4]) / (QBAR * 180)
    cl_t = loads[4] / (QBAR * 40)
    # 4.78-4.80: D = q S (C_D0 + K_D C_LWB^2) + q S_T K_T C_LT^2 (no wave drag at M 0.5)
    expected = QBAR * 180 * (0.018 + 0.047 * cl_wb ** 2) + QBAR * 40 * 0.0942 * cl_t ** 2
    assert drag == pytest.approx(expected, rel=1e-12)


def test_surface_loads_add_up_to_the_totals():
    lift, drag, side, rolling, moment, yawing, loads = forces(xi=0.05, p=0.02, beta=0.03,
                                                              r=0.01, zeta=0.02)
    l_s, l_p, d_s, d_p, l_t, d_t, y_f, m_s, m_p = loads
    assert l_s + l_p + l_t == pytest.approx(lift, rel=1e-12)
    cl_wb = (l_s + l_p) / (QBAR * 180)
    assert d_s + d_p == pytest.approx(QBAR * 180 * 0.047 * cl_wb ** 2, rel=1e-12)
    # the wing's share of the rolling moment is -y_MAC (L_stbd - L_port); the fin's is
    # -(z_F - z_cg) Y_F; the rest comes from the lateral CG offset (zero here)
    assert -7.60 * (l_s - l_p) - (-4.5 - 0.07) * y_f == pytest.approx(rolling, rel=1e-9)
    assert y_f != 0.0 and side != y_f     # the fuselage adds its own side force


def test_lateral_derivative_signs():
    base = forces()
    # ailerons: positive xi rolls right; roll damping, weathercock, dihedral, rudder, yaw damping
    assert forces(xi=0.01)[3] > base[3]
    assert forces(p=0.01)[3] < base[3]
    assert forces(beta=0.01)[5] > base[5]          # C_n,beta > 0: weathercock stability
    assert forces(beta=0.01)[3] < base[3]          # C_l,beta < 0: dihedral effect
    assert forces(zeta=0.01)[5] < base[5]          # C_n,zeta < 0
    assert forces(r=0.01)[5] < base[5]             # yaw damping


def test_elastic_twist_adds_lift_and_rolls_away_from_the_twisted_wing():
    base = forces()
    twisted = forces(twist=(0.01, 0.0))
    # half-wing lift per tip twist: (q S / 2) a_WB k_twist
    assert twisted[0] - base[0] == pytest.approx(0.5 * QBAR * 180 * 5.0 * 0.4 * 0.01, rel=1e-9)
    assert twisted[3] < base[3]                    # more starboard lift rolls left


def test_neutral_point_is_where_dm_dalpha_vanishes():
    model = default_model()
    h_n = stability.neutral_point(model.aero)
    x_n = -h_n * AIRCRAFT.wing_mac

    def moment(alpha):
        AERO.configure(-0.03, 0.0, 0.0, 0.0, 0.0, 0.0, x_n, 0.0, 0.0)
        return AERO.forces(alpha, 0.0, V, QBAR, 0.5, 0, 0, 0, 0)[4]

    slope = (moment(0.06) - moment(0.04)) / 0.02
    assert abs(slope) < 1e-9 * QBAR * 180 * 5.31
    # and by the book's formula h_N = h_0 + V_T (a_T / a)(1 - d eps / d alpha) with
    # V_T = S_T (h_T - h_0) / S_W (tail arm from the wing-body aerodynamic centre)
    a = 5.0 + 40 / 180 * 3.5 * 0.65
    v_t = 40.0 * (19.33 / 5.31 - 0.12) / 180.0
    assert h_n == pytest.approx(0.12 + v_t * 3.5 / a * 0.65, rel=1e-12)


def test_margins_are_plausible_for_a_transport():
    margins = stability.margins(default_model(), 11000.0)
    assert 0.10 < margins.static_margin < 0.25
    assert margins.manoeuvre_margin > margins.static_margin
    # h_M - h_N = rho S_T a_T l_T^2 / (2 m c) within the dropped denominator term
    assert margins.manoeuvre_point == pytest.approx(margins.manoeuvre_point_book, abs=1e-3)


def test_manoeuvre_point_by_hand_to_well_below_its_pitch_rate_term():
    """h_M - h_N = rho S_T a_T l_T^2 / (2 c (m - rho S_T a_T l_T / 2)) with the data's numbers.

    The pitch-rate term is about 0.016 of the MAC; the tolerance 1e-9 is far below it, so
    a wrong or missing term (or the book's form without the denominator) fails.
    """
    from ambiance import Atmosphere
    model = default_model()
    rho = float(Atmosphere(11000.0).density[0])  # geometric 11 000 m (independent ISA)
    margins = stability.margins(model, 11000.0)
    arm = model.x_cg - (-19.33)                  # l_T from the CG to the tail's centre
    term = rho * 40.0 * 3.5 * arm ** 2 / (2 * 5.31 * (model.mass - rho * 40.0 * 3.5 * arm / 2))
    book = rho * 40.0 * 3.5 * arm ** 2 / (2 * 5.31 * model.mass)
    assert term > 0.01
    # the two ISAs agree to 2e-6 relative: the term to about 1e-6 of itself, 2e-8 absolute
    assert margins.manoeuvre_point - margins.neutral_point == pytest.approx(term, abs=5e-8)
    assert margins.manoeuvre_point_book - margins.neutral_point == pytest.approx(book, abs=5e-8)
    assert margins.cg == pytest.approx(-model.x_cg / 5.31, rel=1e-15)
    assert margins.static_margin == pytest.approx(margins.neutral_point - margins.cg, rel=1e-15)
    assert margins.manoeuvre_margin == pytest.approx(margins.manoeuvre_point - margins.cg, rel=1e-15)
    # at Mach 0.5 the tail's slope is k_M a_T (k_M = 0.79343): the term with it, h_N unchanged
    slow = stability.margins(model, 11000.0, mach=0.5)
    k_term = rho * 40.0 * 3.5 * 0.79343 * arm ** 2 / (
        2 * 5.31 * (model.mass - rho * 40.0 * 3.5 * 0.79343 * arm / 2))
    assert slow.neutral_point == margins.neutral_point
    assert slow.manoeuvre_point - slow.neutral_point == pytest.approx(k_term, abs=5e-7)


def test_lift_slopes_scale_with_the_swept_wing_prandtl_glauert_factor():
    # k_M = sqrt(1 - (0.78 cos 25)^2) / sqrt(1 - (M cos 25)^2), by hand: 0.79343 at M 0.5,
    # 0.70729 / 0.99071 = 0.71392 at M 0.15, 1 at the reference 0.78 (sweep as in the data)
    c = math.cos(0.43633)
    for mach, by_hand in ((0.5, 0.79343), (0.15, 0.71392), (0.78, 1.0)):
        k = math.sqrt(1 - (0.78 * c) ** 2) / math.sqrt(1 - (mach * c) ** 2)
        assert k == pytest.approx(by_hand, abs=2e-5)
        assert aero().compressibility(mach) == pytest.approx(k, rel=1e-12)
        assert aero().lift_slope(mach) == pytest.approx(5.0 * k, rel=1e-12)
        alpha, delta_t = 0.05, -0.03
        lift, _, side, *_, loads = forces(alpha=alpha, delta_t=delta_t, mach=mach, beta=0.02)
        wing_body = QBAR * 180.0 * 5.0 * (alpha + 0.034907)
        tail = QBAR * 40.0 * 3.5 * (alpha + delta_t - 0.017453 - 0.35 * alpha)
        assert lift == pytest.approx(k * (wing_body + tail), rel=1e-12)
        assert loads[4] == pytest.approx(k * tail, rel=1e-12)
        # the fin: Y_F = q S_F k_M a_F (-beta) plus the fuselage's C_Y,beta (not scaled)
        assert side == pytest.approx(QBAR * (k * 30.0 * 3.0 * -0.02 + 180 * -0.25 * 0.02), rel=1e-12)


def test_drag_rise_starts_at_the_wing_s_critical_mach():
    # generic-transport.md: critical Mach "about 0.78" (Korn factor 0.95); Korn's equation
    # with the data gives 0.792 for the lightly loaded wing (C_L 0.2), 0.752 at C_L 0.5:
    # at the cruise (C_L 0.54, Mach 0.78) the wing is just past its drag rise
    assert aero().critical_mach(0.2) == pytest.approx(0.78, abs=0.015)
    assert aero().critical_mach(0.54) < 0.78 < aero().critical_mach(0.54) + 0.04
    for cl in (0.2, 0.5):
        m_crit = aero().critical_mach(cl)
        assert aero().wave_drag(m_crit - 1e-9, cl) == 0.0
        assert aero().wave_drag(m_crit + 0.02, cl) == pytest.approx(20 * 0.02 ** 4, rel=1e-9)


def test_lateral_forces_and_moments_by_hand_with_rates_and_a_lateral_cg():
    """1.5.4 wing terms, the fin as a component with its arms from the CG, the fuselage's
    C_Y,beta and C_n,beta, and a lateral CG offset, all worked out here (Mach 0.78: k_M 1)."""
    beta, p, r, xi, zeta, y_cg = 0.03, 0.02, -0.015, 0.05, 0.02, 0.2
    lift, drag, side, rolling, _, yawing, loads = forces(beta=beta, p=p, r=r, xi=xi, zeta=zeta,
                                                         y_cg=y_cg)
    x_f, z_f = -18.33 - X_CG, -4.5 - 0.07          # fin arms from the CG
    p_hat, r_hat = p * 38 / (2 * V), r * 38 / (2 * V)
    fin = QBAR * 30 * 3.0 * (0.5 * zeta - beta - (r * x_f - p * z_f) / V)
    qsb = QBAR * 180 * 38
    assert loads[6] == pytest.approx(fin, rel=1e-12)
    assert side == pytest.approx(QBAR * 180 * -0.25 * beta + fin, rel=1e-12)
    assert rolling == pytest.approx(
        qsb * (0.12 * xi - 0.45 * p_hat - 0.07 * beta + 0.14 * r_hat) - z_f * fin + y_cg * lift,
        rel=1e-12)
    assert yawing == pytest.approx(
        qsb * (-0.06 * beta - 0.04 * p_hat - 0.02 * r_hat - 0.01 * xi) + x_f * fin - y_cg * drag,
        rel=1e-12)


def test_wing_half_pitching_moments_about_the_elastic_axis_by_hand():
    # each half: half of M_0 = q S c C_M0 plus its lift times the arm from the wing-body
    # centre (12% MAC) back to the elastic axis (37.5% MAC): (0.375 - 0.12) c
    *_, loads = forces(xi=0.05, p=0.02)
    l_s, l_p, m_s, m_p = loads[0], loads[1], loads[7], loads[8]
    half_m0 = 0.5 * QBAR * 180 * 5.31 * -0.08
    arm = (0.375 - 0.12) * 5.31
    assert l_s != l_p
    assert m_s == pytest.approx(half_m0 + l_s * arm, rel=1e-12)
    assert m_p == pytest.approx(half_m0 + l_p * arm, rel=1e-12)


def test_drag_above_the_critical_mach_adds_the_wave_drag_by_hand():
    lift, drag, *_, loads = forces(alpha=0.05, delta_t=-0.03, mach=0.80)
    cl_wb = (lift - loads[4]) / (QBAR * 180)
    cl_t = loads[4] / (QBAR * 40)
    excess = 0.80 - aero().critical_mach(cl_wb)
    assert excess > 0.02
    expected = (QBAR * 180 * (0.018 + 0.047 * cl_wb ** 2 + 20 * excess ** 4)
                + QBAR * 40 * 0.0942 * cl_t ** 2)
    assert drag == pytest.approx(expected, rel=1e-12)


def test_the_reference_mach_of_the_lift_slopes_is_checked():
    assert Aerodynamics(AIRCRAFT.replace(lift_slope_mach=0.0)).compressibility(0.0) == 1.0
    for bad in (1.2, -0.1):
        with pytest.raises(ValueError, match="lift_slope_mach"):
            Aerodynamics(AIRCRAFT.replace(lift_slope_mach=bad))


def test_flap_and_asymmetric_twist_terms_by_hand():
    base = forces()
    flapped = forces(flap=0.1)
    # flap: C_L,F = 1.2, C_M,F = -0.25, C_D,F = 0.35 per rad^2, downwash 0.15 per rad (k_M 1)
    tail_change = QBAR * 40 * 3.5 * (-0.15 * 0.1)
    assert flapped[6][4] - base[6][4] == pytest.approx(tail_change, rel=1e-9)
    wing_change = QBAR * 180 * 1.2 * 0.1
    assert flapped[0] - base[0] == pytest.approx(wing_change + tail_change, rel=1e-9)
    cl_wb = [(f[0] - f[6][4]) / (QBAR * 180) for f in (base, flapped)]
    cl_t = [f[6][4] / (QBAR * 40) for f in (base, flapped)]
    wave = [20 * max(0.0, MACH_REF - aero().critical_mach(cw)) ** 4 for cw in cl_wb]
    drag = [QBAR * 180 * (0.018 + 0.35 * flap ** 2 + 0.047 * cw ** 2 + w)
            + QBAR * 40 * 0.0942 * ct ** 2
            for flap, cw, ct, w in zip((0.0, 0.1), cl_wb, cl_t, wave)]
    assert flapped[1] - base[1] == pytest.approx(drag[1] - drag[0], rel=1e-9)
    moment_change = (QBAR * 180 * 5.31 * -0.25 * 0.1 + wing_change * (1.44 - 0.12 * 5.31)
                     - tail_change * (X_CG + 19.33))
    assert flapped[4] - base[4] == pytest.approx(moment_change, rel=1e-9)
    # twist 0.01 starboard only: the lift shift 0.5 q S a_WB 0.4 0.01 at y_MAC rolls left
    twisted = forces(twist=(0.01, 0.0))
    assert twisted[3] - base[3] == pytest.approx(-7.60 * 0.5 * QBAR * 180 * 5.0 * 0.4 * 0.01, rel=1e-9)
