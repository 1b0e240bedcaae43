"""Static and stagnation (total) conditions of a gas stream, Eqs 5.30-5.42 and 5.48.

All functions take plain floats (SI) and a ratio of specific heats ``gamma`` chosen by
the caller (the gas module gives it for the local temperature and fuel/air ratio).
"""

from __future__ import annotations

import math


def temperature_ratio(mach: float, gamma: float) -> float:
    """T0 / T at Mach ``mach`` (Eq. 5.38)."""
    return 1.0 + 0.5 * (gamma - 1.0) * mach * mach


def pressure_ratio(mach: float, gamma: float) -> float:
    """P0 / P at Mach ``mach``, isentropic (Eq. 5.40)."""
    return temperature_ratio(mach, gamma) ** (gamma / (gamma - 1.0))


def mach_from_pressure_ratio(p0_over_p: float, gamma: float) -> float:
    """Mach number of an isentropic expansion from P0 to P (Eq. 5.71, inverse of 5.40)."""
    if p0_over_p <= 1.0:
        return 0.0
    return math.sqrt(2.0 / (gamma - 1.0) * (p0_over_p ** ((gamma - 1.0) / gamma) - 1.0))


def critical_pressure_ratio(gamma: float) -> float:
    """P0 / P at which a convergent nozzle chokes, M = 1 (Eq. 5.72)."""
    return (0.5 * (gamma + 1.0)) ** (gamma / (gamma - 1.0))


def flow_function(mass_flow: float, total_temperature: float, total_pressure: float) -> float:
    """Q = W sqrt(T0) / P0 (Eq. 5.48), kg K^0.5 / (s Pa)."""
    return mass_flow * math.sqrt(total_temperature) / total_pressure


def flow_function_per_area(mach: float, gamma: float, gas_constant: float) -> float:
    """Q / A of a stream at Mach ``mach`` (Eq. 5.77)."""
    return (mach * math.sqrt(gamma / gas_constant)
            * temperature_ratio(mach, gamma) ** (-0.5 * (gamma + 1.0) / (gamma - 1.0)))


def stagnation_from_static(pressure: float, temperature: float, mach: float,
                           gamma: float) -> tuple[float, float]:
    """(P0, T0) of a stream at static (P, T) moving at Mach ``mach`` (Eqs 5.38, 5.40)."""
    return pressure * pressure_ratio(mach, gamma), temperature * temperature_ratio(mach, gamma)


def speed_of_sound(temperature: float, gamma: float, gas_constant: float) -> float:
    """a = sqrt(gamma R T) (Eq. 5.30)."""
    return math.sqrt(gamma * gas_constant * temperature)
