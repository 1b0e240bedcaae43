"""Density of aviation fuels against temperature (book Figure 6.11, after the CRC
Handbook of Aviation Fuel Properties, CRC Report 530, 1983, figure 3).

Each grade is a straight line rho = rho_15 + slope (T - 288.15 K), read from the
handbook's typical-fuel lines over -40 .. +90 degC (the figure's range; JP-4 / Jet B,
the wide-cut fuel, is drawn to +50 degC and extrapolated above). Jet A-1 shares the JP-8
line and Jet B the JP-4 line, as the figure labels them. The 15 degC values lie inside
the specification ranges (ASTM D1655 Jet A-1 775-840, MIL-DTL-5624 JP-5 788-845 and
JP-4 751-802 kg/m3), which the tests check.
"""

from __future__ import annotations

from typing import NamedTuple


class FuelGrade(NamedTuple):
    name: str
    density_15c: float   #: kg/m3 at 288.15 K
    slope: float         #: kg/(m3.K)


#: by the ``fuel_type`` number the FMU parameter uses
GRADES = {
    1: FuelGrade("JP-4", 762.0, -0.78),
    2: FuelGrade("JP-5", 818.0, -0.70),
    3: FuelGrade("JP-8", 804.0, -0.72),
    4: FuelGrade("Jet A-1", 804.0, -0.72),
    5: FuelGrade("Jet B", 762.0, -0.78),
}

TEMPERATURE_RANGE = (233.15, 363.15)   #: K, the figure's -40 .. +90 degC


def density(fuel_type: int, temperature: float) -> float:
    """Fuel density (kg/m3) of grade ``fuel_type`` at ``temperature`` (K)."""
    grade = GRADES[fuel_type]
    return grade.density_15c + grade.slope * (temperature - 288.15)

