"""International Standard Atmosphere (ISO 2533:1975 / ICAO Doc 7488 / US 1976 to 47 km).

The one atmosphere of the project. Layers in geopotential altitude H (m):

====================  ==========  ==============  ==================
layer                 base H (m)  base T (K)      lapse rate (K/m)
====================  ==========  ==============  ==================
troposphere           0           288.15          -0.0065
tropopause            11 000      216.65          0
lower stratosphere    20 000      216.65          +0.0010
upper stratosphere    32 000      228.65          +0.0028
(top of model)        47 000      270.65
====================  ==========  ==============  ==================

The ISO extension below sea level (the troposphere's lapse rate down to H = -2000 m) is
included. Geometric altitude h and geopotential altitude H are related by
H = r0 h / (r0 + h) with the standard's earth radius r0 = 6 356 766 m.

Airspeed conversions are compressible, through the impact pressure
q_c = p [(1 + (gamma-1)/2 M^2)^(gamma/(gamma-1)) - 1] (isentropic, subsonic). They are
subsonic only: a Mach number above 1, or a calibrated airspeed above the sea-level speed
of sound a0 (where the isentropic pitot relation no longer holds, a normal shock forms in
front of the pitot), raises ValueError.

Everything is plain ``math`` on Python floats: one ``atmosphere()`` call costs about a
microsecond, so the airframe calls it inside its derivative function.
"""

from __future__ import annotations

import math

G0 = 9.80665                 #: standard gravity, m/s2
R_AIR = 287.05287            #: specific gas constant of dry air, J/(kg.K)
GAMMA = 1.4                  #: ratio of specific heats
EARTH_RADIUS = 6356766.0     #: the standard's earth radius for geopotential altitude, m
T0 = 288.15                  #: sea-level temperature, K
P0 = 101325.0                #: sea-level pressure, Pa
RHO0 = P0 / (R_AIR * T0)     #: sea-level density, 1.225 kg/m3
A0 = math.sqrt(GAMMA * R_AIR * T0)  #: sea-level speed of sound, 340.294 m/s

#: (base geopotential altitude m, base temperature K, lapse rate K/m) of each layer.
_LAYERS = ((-2000.0, 301.15, -0.0065), (11000.0, 216.65, 0.0), (20000.0, 216.65, 0.001),
           (32000.0, 228.65, 0.0028))
H_MIN = -2000.0              #: lowest geopotential altitude of the model, m
H_MAX = 47000.0              #: highest geopotential altitude of the model, m


def geopotential_altitude(h: float) -> float:
    """Geopotential altitude H (m) of geometric altitude h (m)."""
    return EARTH_RADIUS * h / (EARTH_RADIUS + h)


def geometric_altitude(geopotential: float) -> float:
    """Geometric altitude h (m) of geopotential altitude H (m)."""
    return EARTH_RADIUS * geopotential / (EARTH_RADIUS - geopotential)


ALTITUDE_MIN = geometric_altitude(H_MIN)  #: lowest geometric altitude, m (-1999.4)
ALTITUDE_MAX = geometric_altitude(H_MAX)  #: highest geometric altitude, m (47 350.1)


def _layer_pressure(p_base: float, t_base: float, lapse: float, dh: float) -> float:
    """Hydrostatic pressure dh metres (geopotential) above a layer base."""
    if lapse == 0.0:
        return p_base * math.exp(-G0 * dh / (R_AIR * t_base))
    return p_base * ((t_base + lapse * dh) / t_base) ** (-G0 / (R_AIR * lapse))


def _base_pressures() -> tuple[float, ...]:
    pressures = [_layer_pressure(P0, T0, -0.0065, _LAYERS[0][0])]  # at H = -2000 m
    for (h_base, t_base, lapse), (h_next, _, _) in zip(_LAYERS, _LAYERS[1:]):
        pressures.append(_layer_pressure(pressures[-1], t_base, lapse, h_next - h_base))
    return tuple(pressures)


_BASE_PRESSURES = _base_pressures()
_TABLE = tuple((h, t, lapse, p, -G0 / (R_AIR * lapse) if lapse else -G0 / (R_AIR * t))
               for (h, t, lapse), p in zip(_LAYERS, _BASE_PRESSURES))


_TROPOSPHERE_EXPONENT = G0 / (R_AIR * 0.0065)
_TROPOPAUSE_PRESSURE = _BASE_PRESSURES[1]
_TROPOPAUSE_RATE = -G0 / (R_AIR * 216.65)
_GAMMA_R = GAMMA * R_AIR
_exp, _sqrt = math.exp, math.sqrt


class AtmosphereRangeError(ValueError):
    """An altitude outside the model's range (-2 km to 47 km geopotential)."""


def temperature_pressure(h: float) -> tuple[float, float]:
    """Static temperature (K) and pressure (Pa) at geometric altitude h (m)."""
    geo = EARTH_RADIUS * h / (EARTH_RADIUS + h)
    if not H_MIN <= geo <= H_MAX:
        raise AtmosphereRangeError(
            f"altitude {h:.1f} m is outside the ISA model's range "
            f"{ALTITUDE_MIN:.0f} m to {ALTITUDE_MAX:.0f} m")
    for h_base, t_base, lapse, p_base, exponent in reversed(_TABLE):
        if geo >= h_base:
            break
    dh = geo - h_base
    if lapse == 0.0:
        return t_base, p_base * math.exp(exponent * dh)
    t = t_base + lapse * dh
    return t, p_base * (t / t_base) ** exponent


def atmosphere(h: float, temperature_deviation: float = 0.0) -> tuple[float, float, float, float]:
    """(temperature K, pressure Pa, density kg/m3, speed of sound m/s) at geometric h (m).

    ``temperature_deviation`` (K): an ISA+dT day as performance charts define it: the
    static temperature is the ISA's plus dT at the same pressure (the aircraft's height
    read as pressure altitude), so density and speed of sound follow the temperature and
    the pressure is the ISA's. dT = 0 gives the ISA's values bit for bit."""
    geo = EARTH_RADIUS * h / (EARTH_RADIUS + h)
    if 0.0 <= geo < 11000.0:      # fast paths: troposphere and tropopause, no layer search
        t = T0 - 0.0065 * geo
        p = P0 * (t / T0) ** _TROPOSPHERE_EXPONENT
    elif 11000.0 <= geo < 20000.0:
        t = 216.65
        p = _TROPOPAUSE_PRESSURE * _exp(_TROPOPAUSE_RATE * (geo - 11000.0))
    else:
        t, p = temperature_pressure(h)
    t += temperature_deviation
    return t, p, p / (R_AIR * t), _sqrt(_GAMMA_R * t)


def ratios(h: float) -> tuple[float, float, float]:
    """(delta, theta, sigma): relative pressure, temperature and density; delta = sigma*theta."""
    t, p = temperature_pressure(h)
    theta = t / T0
    delta = p / P0
    return delta, theta, delta / theta


def speed_of_sound(temperature: float) -> float:
    """Speed of sound (m/s) at static temperature (K)."""
    return math.sqrt(GAMMA * R_AIR * temperature)


# ---------------------------------------------------------------- airspeed conversions
def impact_pressure(mach: float, pressure: float) -> float:
    """Impact (pitot minus static) pressure q_c (Pa) at a subsonic Mach number."""
    if not 0.0 <= mach <= 1.0:
        raise ValueError(f"Mach {mach:.4g}: the impact-pressure relation is subsonic only")
    return pressure * ((1.0 + 0.2 * mach * mach) ** 3.5 - 1.0)


def mach_from_impact_pressure(qc: float, pressure: float) -> float:
    """Mach number from impact pressure and static pressure (inverse of impact_pressure)."""
    mach = math.sqrt(5.0 * ((qc / pressure + 1.0) ** (2.0 / 7.0) - 1.0))
    if mach > 1.0:
        raise ValueError(f"Mach {mach:.4g}: the impact-pressure relation is subsonic only")
    return mach


def cas_from_impact_pressure(qc: float) -> float:
    """Calibrated airspeed (m/s): the speed giving q_c at sea-level standard conditions."""
    cas = A0 * math.sqrt(5.0 * ((qc / P0 + 1.0) ** (2.0 / 7.0) - 1.0))
    if cas > A0:
        raise ValueError(f"CAS {cas:.1f} m/s above a0: the conversion is subsonic only")
    return cas


def impact_pressure_from_cas(cas: float) -> float:
    """Impact pressure (Pa) of a calibrated airspeed (m/s)."""
    if not 0.0 <= cas <= A0:
        raise ValueError(f"CAS {cas:.1f} m/s: the conversion is subsonic only (0..a0)")
    return P0 * ((1.0 + 0.2 * (cas / A0) ** 2) ** 3.5 - 1.0)


def mach_from_tas(tas: float, h: float) -> float:
    t, _ = temperature_pressure(h)
    return tas / speed_of_sound(t)


def tas_from_mach(mach: float, h: float) -> float:
    t, _ = temperature_pressure(h)
    return mach * speed_of_sound(t)


def cas_from_tas(tas: float, h: float) -> float:
    """Calibrated airspeed (m/s) of a true airspeed at geometric altitude h."""
    t, p = temperature_pressure(h)
    return cas_from_impact_pressure(impact_pressure(tas / speed_of_sound(t), p))


def tas_from_cas(cas: float, h: float) -> float:
    """True airspeed (m/s) of a calibrated airspeed at geometric altitude h."""
    t, p = temperature_pressure(h)
    return mach_from_impact_pressure(impact_pressure_from_cas(cas), p) * speed_of_sound(t)


def eas_from_tas(tas: float, h: float) -> float:
    """Equivalent airspeed (m/s): EAS = TAS sqrt(sigma)."""
    return tas * math.sqrt(ratios(h)[2])


def tas_from_eas(eas: float, h: float) -> float:
    return eas / math.sqrt(ratios(h)[2])


def cas_from_eas(eas: float, h: float) -> float:
    return cas_from_tas(tas_from_eas(eas, h), h)


def eas_from_cas(cas: float, h: float) -> float:
    return eas_from_tas(tas_from_cas(cas, h), h)
