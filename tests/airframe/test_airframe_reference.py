"""The README's reference result (fmus/airframe/README.md), pinned to the digits it prints.

These are regression pins of documented values (each quantity is validated against an
independent reference in its own test module); a change in the physics or the data that
moves one must update the README with it.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from airframe_setup import CRUISE_ALTITUDE as H, CRUISE_SPEED as V, default_model

from fmus.airframe.analysis import drag, performance, stability
from fmus.airframe.analysis.modes import approximations, by_name, identify_modes, linearise
from fmus.airframe.trim import trim
from fmus.common.isa import atmosphere

README = (Path(__file__).resolve().parents[2] / "fmus" / "airframe" / "README.md").read_text()
TABLE = README.split("## Reference result", 1)[1].split("\n\n", 3)[2]


def row(quantity: str) -> str:
    found = [line for line in TABLE.splitlines() if line.startswith(f"| {quantity} |")]
    assert len(found) == 1, f"README reference table has no row {quantity!r}"
    return found[0].split(" | ", 1)[1]


@pytest.fixture(scope="module")
def cruise():
    model = default_model()
    solution = trim(model, 4, H, V)
    return model, solution


def test_trim_and_margins(cruise):
    model, t = cruise
    assert f"CG {-model.x_cg / model.aero.c:.1%} MAC" in README
    assert row("trim alpha, tail angle, thrust") == (
        f"{math.degrees(t.alpha):.3f} deg, {math.degrees(t.delta_t):.3f} deg, "
        f"{t.thrust / 1e3:.2f} kN |")
    m = stability.margins(model, H)
    assert row("neutral point, manoeuvre point") == (
        f"{m.neutral_point:.1%}, {m.manoeuvre_point:.1%} MAC (static margin {m.static_margin:.1%}) |")


def test_modes(cruise):
    model, t = cruise
    four = by_name(identify_modes(linearise(model, t, 4), 4))
    a = approximations(model, t)
    sp, ph, roll = four["short period"], four["phugoid"], four["roll subsidence"]
    assert row("short period") == (
        f"omega_n {sp.natural_frequency:.3f} rad/s, damping {sp.damping_ratio:.3f} (two-state "
        f"with L_alpha: {a.short_period_frequency:.3f}, {a.short_period_damping:.3f}; the book's "
        f"4.129 without it: {a.short_period_frequency_book:.3f}, {a.short_period_damping_book:.3f}) |")
    assert row("phugoid") == (
        f"period {ph.period:.1f} s, damping {ph.damping_ratio:.3f} (4.132: "
        f"{2 * math.pi / a.phugoid_frequency:.1f} s, {a.phugoid_damping:.3f}) |")
    assert row("roll subsidence") == (
        f"{roll.time_constant:.2f} s (4.124: {a.roll_time_constant:.2f} s) |")
    six_model = default_model()
    six = by_name(identify_modes(linearise(six_model, trim(six_model, 6, H, V), 6), 6))
    dutch, spiral = six["Dutch roll"], six["spiral"]
    assert row("Dutch roll (6-DOF)") == (
        f"period {dutch.period:.2f} s, damping {dutch.damping_ratio:.3f} |")
    assert spiral.eigenvalue.real > 0.0
    assert row("spiral (6-DOF)") == (
        f"divergent, time to double {math.log(2) / spiral.eigenvalue.real:.0f} s |")


def test_speeds_range_and_fuel(cruise):
    model, _ = cruise
    assert row("V_md, V_mr (trimmed, with wave drag)") == (
        f"{drag.minimum_drag_speed(model, H):.1f} m/s, {drag.max_range_speed(model, H):.1f} m/s |")
    m0, m1, tsfc = 100000.0, 80000.0, 1.6e-5
    polar = drag.effective_polar(model, H, [V] * 5, np.linspace(m1, m0, 5))
    rho = atmosphere(H)[2]
    distance = performance.range_constant_altitude_speed(polar, rho, V, tsfc, m0, m1)
    assert row("range, 100 t -> 80 t at constant altitude and speed, c = 1.6e-5 kg/(N.s) (4.101)") \
        == f"{distance / 1e3:,.0f} km |".replace(",", " ")
    _, carry = performance.fuel_to_carry_fuel(polar, rho, V, tsfc, m0, m1)
    assert row("of its 20 000 kg, burnt to carry fuel (4.107-4.108)") == \
        f"{carry:,.0f} kg |".replace(",", " ")
    best = drag.optimal_cg(model)
    assert best.warnings
    assert row("CG of least trim drag (4.82-4.84)") == (
        f"{best.cg:.1%} MAC (outside the envelope, aft of the neutral point) |")
