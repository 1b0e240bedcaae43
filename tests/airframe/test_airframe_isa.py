"""The ISA against the standard's tables (ISO 2533 / US Standard Atmosphere 1976) and ambiance."""

from __future__ import annotations

import math

import pytest
from ambiance import Atmosphere

from fmus.common import isa

# US Standard Atmosphere 1976, Table I (geopotential altitude), 5-6 significant figures:
# H (m), T (K), p (Pa), rho (kg/m3), a (m/s)
TABLE = [
    (0.0, 288.150, 101325.0, 1.22500, 340.294),
    (5000.0, 255.650, 54019.9, 0.736116, 320.529),
    (11000.0, 216.650, 22632.1, 0.363918, 295.070),
    (20000.0, 216.650, 5474.89, 0.0880349, 295.070),
    (32000.0, 228.650, 868.019, 0.0132250, 303.131),
    (47000.0, 270.650, 110.906, 0.00142753, 329.799),
]


@pytest.mark.parametrize("geopotential, t, p, rho, a", TABLE)
def test_matches_the_tabulated_standard(geopotential, t, p, rho, a):
    # the table gives 6 significant figures: 1e-5 relative covers its rounding
    got = isa.atmosphere(isa.geometric_altitude(geopotential))
    assert got == pytest.approx((t, p, rho, a), rel=1.5e-5)


def test_matches_ambiance_from_sea_level_to_47_km():
    # ambiance starts each layer from the standard's tabulated base pressure, this ISA
    # integrates the hydrostatic equation from sea level: they agree to 2e-6 relative
    for h in range(0, 47001, 500):
        reference = Atmosphere(float(h))
        t, p, rho, a = isa.atmosphere(float(h))
        assert t == pytest.approx(reference.temperature[0], rel=1e-12), h
        assert p == pytest.approx(reference.pressure[0], rel=3e-6), h
        assert rho == pytest.approx(reference.density[0], rel=3e-6), h
        assert a == pytest.approx(reference.speed_of_sound[0], rel=1e-12), h


def test_geometric_and_geopotential_altitude():
    # h = r0 H / (r0 - H): the tropopause at H = 11 000 m lies at h = 11 019.07 m
    assert isa.geometric_altitude(11000.0) == pytest.approx(11019.068, abs=0.001)
    for h in (0.0, 1000.0, 11000.0, 32000.0, 47000.0):
        assert isa.geopotential_altitude(isa.geometric_altitude(h)) == pytest.approx(h, abs=1e-9)


@pytest.mark.parametrize("h", [0.0, 3000.0, 11000.0, 15000.0, 25000.0, 40000.0])
def test_delta_is_sigma_times_theta(h):
    delta, theta, sigma = isa.ratios(h)
    assert delta == pytest.approx(sigma * theta, rel=1e-15)
    t, p, rho, _ = isa.atmosphere(h)
    assert (delta, theta, sigma) == pytest.approx((p / 101325.0, t / 288.15, rho / 1.225),
                                                  rel=2e-8)  # rho0 = 1.225 to 8 digits


def test_airspeeds_at_sea_level_are_equal():
    for tas in (50.0, 150.0, 300.0):
        assert isa.cas_from_tas(tas, 0.0) == pytest.approx(tas, rel=1e-12)
        assert isa.eas_from_tas(tas, 0.0) == pytest.approx(tas, rel=1e-12)


def test_cas_at_cruise_by_hand():
    # Mach 0.78 at 11 000 m geometric: p = 22 700 Pa, q_c = p ((1 + 0.2 M^2)^3.5 - 1)
    # = 11 229 Pa, CAS = a0 sqrt(5 ((q_c / p0 + 1)^(2/7) - 1)) = 132.85 m/s (by hand, 5 digits)
    tas = 0.78 * isa.atmosphere(11000.0)[3]
    assert isa.impact_pressure(0.78, isa.atmosphere(11000.0)[1]) == pytest.approx(11229.0, rel=1e-4)
    assert isa.cas_from_tas(tas, 11000.0) == pytest.approx(132.85, abs=0.01)
    # compressibility: at altitude the CAS exceeds the EAS (q_c > q)
    assert isa.cas_from_tas(tas, 11000.0) > isa.eas_from_tas(tas, 11000.0)


def test_conversions_invert_each_other():
    for h, speeds in ((0.0, (60.0, 180.0, 300.0)), (11000.0, (60.0, 120.0, 160.0)),
                      (20000.0, (40.0, 80.0))):
        for cas in speeds:
            tas = isa.tas_from_cas(cas, h)
            assert isa.cas_from_tas(tas, h) == pytest.approx(cas, rel=1e-12)
            assert isa.cas_from_eas(isa.eas_from_cas(cas, h), h) == pytest.approx(cas, rel=1e-12)
            mach = isa.mach_from_tas(tas, h)
            assert isa.tas_from_mach(mach, h) == pytest.approx(tas, rel=1e-12)


def test_low_speed_cas_tends_to_eas():
    # incompressible limit: q_c -> q, so CAS -> EAS (difference of order M^2 / 8)
    tas, h = 30.0, 11000.0
    mach = isa.mach_from_tas(tas, h)
    ratio = isa.cas_from_tas(tas, h) / isa.eas_from_tas(tas, h)
    assert ratio - 1.0 == pytest.approx(mach ** 2 / 8.0 * (1.0 - isa.ratios(h)[0]), rel=0.05)


def test_out_of_range_is_a_clear_error():
    with pytest.raises(isa.AtmosphereRangeError, match="outside the ISA model"):
        isa.atmosphere(50000.0)
    with pytest.raises(isa.AtmosphereRangeError):
        isa.atmosphere(-3000.0)
    with pytest.raises(ValueError, match="subsonic"):
        isa.impact_pressure(1.2, 101325.0)
    with pytest.raises(ValueError, match="subsonic"):
        isa.impact_pressure_from_cas(400.0)
    assert math.isfinite(isa.atmosphere(isa.ALTITUDE_MAX)[2])


@pytest.mark.parametrize("geopotential", [0.5, 10999.5, 11000.5, 19999.5, 20000.5, 25000.0])
def test_the_fast_layer_paths_end_at_their_layer_boundaries(geopotential):
    # by hand: T = 288.15 - 0.0065 H to 11 km, 216.65 K to 20 km, then + 0.001 K/m
    h = isa.geometric_altitude(geopotential)
    t, p, rho, a = isa.atmosphere(h)
    if geopotential < 11000.0:
        expected = 288.15 - 0.0065 * geopotential
    elif geopotential < 20000.0:
        expected = 216.65
    else:
        expected = 216.65 + 0.001 * (geopotential - 20000.0)
    assert t == pytest.approx(expected, abs=1e-9)
    assert (t, p) == pytest.approx(isa.temperature_pressure(h), rel=1e-13)
    reference = Atmosphere(h)
    assert p == pytest.approx(float(reference.pressure[0]), rel=2e-6)
    assert rho == pytest.approx(p / (287.05287 * t), rel=1e-12)


def test_the_model_range_and_the_subsonic_limits_are_inclusive():
    for geopotential in (isa.H_MIN, isa.H_MAX):
        t, _ = isa.temperature_pressure(isa.geometric_altitude(geopotential))
        assert t > 0.0
    p = 50000.0
    assert isa.impact_pressure(0.0, p) == 0.0
    sonic = p * (1.2 ** 3.5 - 1.0)
    assert isa.impact_pressure(1.0, p) == pytest.approx(sonic, rel=1e-15)
    assert isa.mach_from_impact_pressure(sonic, p) == pytest.approx(1.0, rel=1e-12)
    with pytest.raises(ValueError, match="subsonic"):
        isa.mach_from_impact_pressure(sonic * 1.01, p)
    assert isa.impact_pressure_from_cas(0.0) == 0.0
    sonic_cas = isa.impact_pressure_from_cas(isa.A0)
    assert sonic_cas == pytest.approx(isa.P0 * (1.2 ** 3.5 - 1.0), rel=1e-15)
    assert isa.cas_from_impact_pressure(sonic_cas * (1 - 1e-12)) == pytest.approx(isa.A0, rel=1e-9)
    with pytest.raises(ValueError, match="subsonic"):
        isa.cas_from_impact_pressure(sonic_cas * 1.01)


# ISA+dT (issue 22's dispersion of the day's temperature): the temperature at the same
# pressure rises by dT, density falls as 1/T and the speed of sound rises as sqrt(T)
@pytest.mark.parametrize("geopotential, t, p, rho, a", [TABLE[0], TABLE[2]])
@pytest.mark.parametrize("deviation", [15.0, -20.0])
def test_an_isa_plus_dt_day_by_the_standard_s_table(geopotential, t, p, rho, a, deviation):
    got = isa.atmosphere(isa.geometric_altitude(geopotential), deviation)
    hot = t + deviation
    assert got == pytest.approx((hot, p, rho * t / hot, a * math.sqrt(hot / t)), rel=1.5e-5)


@pytest.mark.parametrize("h", [0.0, 5000.0, 11000.0, 15000.0, 30000.0])
def test_no_deviation_is_the_isa_bit_for_bit(h):
    assert isa.atmosphere(h, 0.0) == isa.atmosphere(h)
