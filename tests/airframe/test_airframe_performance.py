"""Drag curve and cruise performance (4.63-4.108) against closed forms and integration."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from airframe_setup import CRUISE_ALTITUDE, CRUISE_SPEED, default_model

from fmus.airframe.analysis import drag, performance
from fmus.airframe.trim import trim
from fmus.common.isa import G0, atmosphere

POLAR = drag.ParabolicPolar(0.018, 0.047, 180.0)
WEIGHT = 100000.0 * G0
RHO = atmosphere(CRUISE_ALTITUDE)[2]
TSFC = 1.6e-5  # kg/(N.s), a high-bypass turbofan at cruise


def _argmin(function, low=80.0, high=400.0):
    return minimize_scalar(function, bounds=(low, high), method="bounded",
                           options={"xatol": 1e-9}).x


def test_minimum_drag_speed_and_drag_by_hand():
    # V_md = sqrt(2 W / (rho S)) (K / C_D0)^(1/4); D_md = 2 W sqrt(K C_D0)
    v_md = math.sqrt(2 * WEIGHT / (RHO * 180.0)) * (0.047 / 0.018) ** 0.25
    assert POLAR.minimum_drag_speed(WEIGHT, RHO) == pytest.approx(v_md, rel=1e-12)
    assert _argmin(lambda v: POLAR.drag(WEIGHT, RHO, v)) == pytest.approx(v_md, rel=1e-7)
    assert POLAR.minimum_drag(WEIGHT) == pytest.approx(2 * WEIGHT * math.sqrt(0.047 * 0.018))


def test_max_range_speed_is_3_to_the_quarter_times_v_md():
    v_md = _argmin(lambda v: POLAR.drag(WEIGHT, RHO, v))
    v_mr = _argmin(lambda v: -v / POLAR.drag(WEIGHT, RHO, v))
    assert v_mr / v_md == pytest.approx(3 ** 0.25, rel=1e-7)
    assert POLAR.max_range_speed(WEIGHT, RHO) / POLAR.minimum_drag_speed(WEIGHT, RHO) == \
        pytest.approx(3 ** 0.25, rel=1e-15)


def test_relative_drag_curve():
    v_md = POLAR.minimum_drag_speed(WEIGHT, RHO)
    d_md = POLAR.minimum_drag(WEIGHT)
    for u in (0.7, 1.0, 1.15, 3 ** 0.25, 1.6):
        assert POLAR.drag(WEIGHT, RHO, u * v_md) / d_md == pytest.approx(drag.relative_drag(u))
    back, front = drag.relative_speeds_at_drag(1.2)
    assert back < 1.0 < front and drag.relative_drag(back) == pytest.approx(1.2)
    assert drag.relative_drag(front) == pytest.approx(1.2) and back * front == pytest.approx(1.0)


def test_minimum_drag_eas_depends_on_weight_only():
    rows = drag.minimum_drag_variation(POLAR, [WEIGHT, 0.8 * WEIGHT], [0.0, 6000.0, 11000.0])
    eas = {(w, h): v for w, h, _, v, _ in rows}
    for h in (6000.0, 11000.0):
        assert eas[(WEIGHT, h)] == pytest.approx(eas[(WEIGHT, 0.0)], rel=2e-8)
    assert eas[(0.8 * WEIGHT, 0.0)] / eas[(WEIGHT, 0.0)] == pytest.approx(math.sqrt(0.8))


def test_trimmed_model_minimum_drag_speed_matches_its_effective_polar():
    model = default_model()
    altitude = 3000.0            # below the drag-rise Mach numbers
    speeds = np.linspace(110.0, 190.0, 9)
    polar = drag.effective_polar(model, altitude, speeds)
    expected = polar.minimum_drag_speed(model.mass * G0, atmosphere(altitude)[2])
    assert drag.minimum_drag_speed(model, altitude) == pytest.approx(expected, rel=0.01)
    # the trimmed curve's V_mr / V_md stays near 3^(1/4): the tail load's trim drag adds
    # a term linear in C_L that moves it by about 1 percent
    ratio = drag.max_range_speed(model, altitude) / drag.minimum_drag_speed(model, altitude)
    assert ratio == pytest.approx(3 ** 0.25, rel=0.02)


def test_range_equation_matches_integration_of_the_same_cruise_within_0_1_percent():
    model = default_model()
    m0, m1 = 100000.0, 80000.0
    masses = np.linspace(m1, m0, 5)
    polar = drag.effective_polar(model, CRUISE_ALTITUDE, [CRUISE_SPEED] * 5, masses)
    equation = performance.range_constant_altitude_speed(polar, RHO, CRUISE_SPEED, TSFC, m0, m1)
    integrated = performance.cruise_numerically(model, CRUISE_ALTITUDE, CRUISE_SPEED, TSFC,
                                                m0, m1, steps=10)
    assert equation == pytest.approx(integrated.range, rel=1e-3)
    # and the closed form itself against quadrature of dR = -V dm / (c D(m))
    exact, _ = quad(lambda m: CRUISE_SPEED / (TSFC * polar.drag(m * G0, RHO, CRUISE_SPEED)), m1, m0,
                    epsabs=0, epsrel=1e-13)
    assert equation == pytest.approx(exact, rel=1e-10)


def test_constant_lift_and_cruise_climb_ranges_against_quadrature():
    m0, m1, cl = 100000.0, 80000.0, 0.5
    cd = 0.018 + 0.047 * cl * cl
    # constant altitude, constant C_L: V = sqrt(2 m g / (rho S C_L)), D = m g C_D / C_L
    exact, _ = quad(lambda m: math.sqrt(2 * m * G0 / (RHO * 180 * cl)) / (TSFC * m * G0 * cd / cl),
                    m1, m0, epsrel=1e-13)
    assert performance.range_constant_altitude_lift(POLAR, RHO, cl, TSFC, m0, m1) == \
        pytest.approx(exact, rel=1e-10)
    breguet = performance.range_cruise_climb(CRUISE_SPEED, cl / cd, TSFC, m0, m1)
    exact, _ = quad(lambda m: CRUISE_SPEED / (TSFC * m * G0 * cd / cl), m1, m0, epsrel=1e-13)
    assert breguet == pytest.approx(exact, rel=1e-10)
    endurance = performance.endurance_constant_lift(POLAR, cl, TSFC, m0, m1)
    assert endurance == pytest.approx(breguet / CRUISE_SPEED, rel=1e-12)


def test_fuel_to_carry_fuel_of_the_cruise_climb_by_hand():
    # R = 5000 km, V = 230 m/s, E = 17, c = 1.6e-5: x = R c g / (V E) = 0.200648;
    # fuel = m1 (e^x - 1) = 0.222194 m1, of which m1 (e^x - 1 - x) = 0.021546 m1 carries fuel
    x = 5.0e6 * TSFC * G0 / (230.0 * 17.0)
    assert x == pytest.approx(0.200648, abs=1e-6)
    assert performance.fuel_for_range_cruise_climb(5.0e6, 230.0, 17.0, TSFC, 1.0) == \
        pytest.approx(0.222194, abs=2e-6)
    assert performance.fuel_to_carry_fuel_cruise_climb(5.0e6, 230.0, 17.0, TSFC, 1.0) == \
        pytest.approx(0.021546, abs=2e-6)
    assert performance.range_cruise_climb(230.0, 17.0, TSFC, 1.222194, 1.0) == pytest.approx(5.0e6, rel=2e-6)


def test_fuel_to_carry_fuel_is_4_107_4_108_against_quadrature():
    # constant altitude and speed from 100 t to 80 t: endurance t = integral of dm / (c D(m));
    # weightless fuel burns c D(m1) t (4.107); the penalty is the rest (4.108)
    m0, m1, v = 100000.0, 80000.0, CRUISE_SPEED
    endurance, _ = quad(lambda m: 1.0 / (TSFC * POLAR.drag(m * G0, RHO, v)), m1, m0, epsrel=1e-13)
    weightless = TSFC * POLAR.drag(m1 * G0, RHO, v) * endurance
    got = performance.fuel_to_carry_fuel(POLAR, RHO, v, TSFC, m0, m1)
    assert got == pytest.approx((weightless, m0 - m1 - weightless), rel=1e-10)
    assert 0.0 < got[1] < 0.2 * (m0 - m1)     # a penalty, smaller than the burn


def test_sar_and_specific_endurance():
    assert performance.specific_air_range(230.0, 58000.0, TSFC) == pytest.approx(230 / (TSFC * 58000))
    assert performance.specific_endurance(58000.0, TSFC) == pytest.approx(1 / (TSFC * 58000))


def test_optimal_cg_minimises_the_trim_drag_of_4_78_and_is_flagged_outside_the_envelope():
    model = default_model()
    aero = model.aero
    qs = 0.5 * RHO * CRUISE_SPEED ** 2 * aero.s
    weight = model.mass * G0
    best = drag.optimal_cg(model)

    def drag_4_78(h):
        # 4.77 (M_0 neglected): L_WB = (l_T / l) W, L_T = (l_WB / l) W about CG h; 4.78
        l_wb = h * aero.c - 0.12 * aero.c           # CG aft of the wing-body centre
        l = 19.33 - 0.12 * aero.c                   # wing-body to tail centre
        lift_wb, lift_t = (l - l_wb) / l * weight, l_wb / l * weight
        return (qs * 0.018 + 0.047 * lift_wb ** 2 / qs
                + 0.0942 * lift_t ** 2 / (qs * 40.0 / 180.0))

    assert _argmin(drag_4_78, -1.0, 2.0) == pytest.approx(best.cg, abs=1e-6)
    # 4.82 by hand: 0.047 x 40 / (0.0942 x 180 + 0.047 x 40) = 0.099809; h_D = 0.12 + l/c x that
    assert best.lift_share == pytest.approx(1.88 / (16.956 + 1.88), rel=1e-12)
    assert best.cg == pytest.approx(0.12 + (19.33 - 0.6372) / 5.31 * 0.099809, abs=1e-6)
    assert best.drag_factor == pytest.approx(0.047 * 0.0942 / (16.956 + 1.88), rel=1e-12)
    # about 47% MAC: aft of the 38% limit and of the neutral point (4.85: neutral stability)
    assert best.aft_limit == pytest.approx(0.38, abs=1e-4)
    assert best.cg > best.aft_limit and best.cg > best.neutral_point
    assert len(best.warnings) == 2 and "outside the CG envelope" in best.warnings[0]


def test_trimmed_drag_breakdown_by_hand_at_cruise():
    # at cruise (past the drag rise) every component is non-zero; each by its formula
    model = default_model()
    point = drag.trimmed_drag(model, CRUISE_ALTITUDE, CRUISE_SPEED)
    qbar = 0.5 * RHO * CRUISE_SPEED ** 2
    cl_t = point.tail_lift / (qbar * 40.0)
    lift_wb = model.mass * G0 - point.tail_lift - model.thrust * math.sin(point.alpha)
    cl_wb = lift_wb / (qbar * 180.0)
    mach = CRUISE_SPEED / atmosphere(CRUISE_ALTITUDE)[3]
    assert point.profile == pytest.approx(qbar * 180.0 * 0.018, rel=1e-9)
    assert point.induced == pytest.approx(qbar * 180.0 * 0.047 * cl_wb ** 2, rel=1e-9)
    assert point.tail == pytest.approx(qbar * 40.0 * 0.0942 * cl_t ** 2, rel=1e-9)
    wave = 20 * (mach - model.aero.critical_mach(cl_wb)) ** 4
    assert point.wave == pytest.approx(qbar * 180.0 * wave, rel=1e-9) and point.wave > 0.0
    assert point.drag == pytest.approx(point.profile + point.induced + point.tail + point.wave,
                                       rel=1e-12)
    assert point.drag == pytest.approx(model.thrust * math.cos(point.alpha), rel=1e-9)
    assert point.speed == CRUISE_SPEED and point.stall == ""
    solution = trim(model, 4, CRUISE_ALTITUDE, CRUISE_SPEED)
    assert (point.alpha, point.delta_t) == pytest.approx((solution.alpha, solution.delta_t),
                                                         rel=1e-12)
