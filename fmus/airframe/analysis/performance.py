"""Steady cruise performance of a jet (Diston Vol. 2, 4.86-4.108).

Thrust-specific fuel consumption c (kg/(N.s), the book's f) is taken constant over a
cruise. With a parabolic polar (``drag.ParabolicPolar``), E = L / D, masses m0 (start) >
m1 (end):

* SAR = -dx/dm = V / F and SE = -dt/dm = 1 / F (4.86-4.87); with F = c D (4.90):
  specific endurance 1 / (c D) (4.91), SAR = V / (c D) (4.93)
* constant altitude and constant speed, the book's cruise (4.97-4.102):
      R = (2 V E_max / (c g)) [atan(C_L0 / C_L,md) - atan(C_L1 / C_L,md)]   (4.101)
      C_L,md = sqrt(C_D0 / K),   endurance = R / V   (4.102; nondimensional form 4.103-4.106)
* fuel required to carry fuel (4.107-4.108): weightless fuel would keep the aircraft at
  its final mass m1, so over the same endurance t it would burn c D(m1) t (4.107); the
  rest of m0 - m1 is the penalty for carrying the fuel (4.108).

Standard results from outside the book (its 4.101-4.106 are the constant-altitude,
constant-speed cruise only), e.g. Eshelby, *Aircraft Performance* (2000):

* constant altitude and constant C_L, the speed falling:
      R = (2 / c) sqrt(2 / (rho S g)) (sqrt(C_L) / C_D) (sqrt(m0) - sqrt(m1)),
      endurance = (E / (c g)) ln(m0 / m1)
* cruise climb at constant C_L and speed (Breguet): R = (V E / (c g)) ln(m0 / m1), and
  the fuel-carrying penalty of such a cruise ending at m1: m1 (e^x - 1 - x),
  x = R c g / (V E).

:func:`cruise_numerically` integrates the same cruise with the trimmed model's drag, which
checks the equations and shows the effect of the trim drag.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...common.isa import G0
from .drag import ParabolicPolar, trimmed_drag


def specific_air_range(speed, drag, tsfc):
    """SAR (m/kg) = V / (c D) (4.93)."""
    return speed / (tsfc * drag)


def specific_endurance(drag, tsfc):
    """Specific endurance (s/kg) = 1 / (c D) (4.91)."""
    return 1.0 / (tsfc * drag)


def range_constant_altitude_speed(polar: ParabolicPolar, rho, speed, tsfc, m0, m1):
    """Range (m) of a constant-altitude, constant-speed cruise from m0 to m1 (4.101)."""
    qs = 0.5 * rho * speed * speed * polar.area
    cl_md = math.sqrt(polar.cd0 / polar.k)
    cl0, cl1 = m0 * G0 / qs, m1 * G0 / qs
    return (2.0 * speed * polar.max_lift_to_drag / (tsfc * G0)
            * (math.atan(cl0 / cl_md) - math.atan(cl1 / cl_md)))


def endurance_constant_altitude_speed(polar, rho, speed, tsfc, m0, m1):
    """Endurance (s) of the same cruise: R / V (4.102)."""
    return range_constant_altitude_speed(polar, rho, speed, tsfc, m0, m1) / speed


def range_constant_altitude_lift(polar: ParabolicPolar, rho, cl, tsfc, m0, m1):
    """Range (m) at constant altitude and lift coefficient, the speed falling (a standard
    result from outside the book)."""
    cd = polar.cd0 + polar.k * cl * cl
    return (2.0 / tsfc * math.sqrt(2.0 / (rho * polar.area * G0)) * math.sqrt(cl) / cd
            * (math.sqrt(m0) - math.sqrt(m1)))


def endurance_constant_lift(polar: ParabolicPolar, cl, tsfc, m0, m1):
    """Endurance (s) at constant lift coefficient (a standard result outside the book)."""
    cd = polar.cd0 + polar.k * cl * cl
    return cl / cd / (tsfc * G0) * math.log(m0 / m1)


def range_cruise_climb(speed, lift_to_drag, tsfc, m0, m1):
    """Breguet range (m) of a cruise climb at constant C_L and speed (a standard result
    outside the book)."""
    return speed * lift_to_drag / (tsfc * G0) * math.log(m0 / m1)


def fuel_to_carry_fuel(polar: ParabolicPolar, rho, speed, tsfc, m0, m1):
    """(weightless-fuel burn, penalty) in kg of the constant-altitude, constant-speed
    cruise from m0 to m1: c D(m1) t with t its endurance (4.107), and m0 - m1 minus that
    (4.108)."""
    endurance = endurance_constant_altitude_speed(polar, rho, speed, tsfc, m0, m1)
    weightless = tsfc * polar.drag(m1 * G0, rho, speed) * endurance
    return weightless, (m0 - m1) - weightless


def fuel_for_range_cruise_climb(range_m, speed, lift_to_drag, tsfc, landing_mass):
    """Fuel (kg) a Breguet cruise climb of ``range_m`` ending at ``landing_mass`` burns
    (a standard result outside the book)."""
    return landing_mass * math.expm1(range_m * tsfc * G0 / (speed * lift_to_drag))


def fuel_to_carry_fuel_cruise_climb(range_m, speed, lift_to_drag, tsfc, landing_mass):
    """The part of that fuel burnt to carry fuel, m1 (e^x - 1 - x): the cruise-climb
    variant of 4.107-4.108 (a standard result outside the book)."""
    x = range_m * tsfc * G0 / (speed * lift_to_drag)
    return landing_mass * (math.expm1(x) - x)


@dataclass(frozen=True)
class Cruise:
    range: float        #: m
    endurance: float    #: s
    fuel: float         #: kg


def cruise_numerically(model, altitude, speed, tsfc, m0, m1, steps=50) -> Cruise:
    """Constant-altitude, constant-speed cruise from m0 to m1 integrated with RK4 in mass.

    dR/dm = -V / (c D(m)) with D(m) the trimmed level-flight drag of the model at mass m
    (the CG held where the model has it).
    """
    mp = model.mass_properties

    def dr_dm(mass):
        model.set_mass(mp._replace(mass=mass))
        return -speed / (tsfc * trimmed_drag(model, altitude, speed).drag)

    h = (m1 - m0) / steps
    distance, mass = 0.0, m0
    try:
        for _ in range(steps):
            k1 = dr_dm(mass)
            k2 = dr_dm(mass + 0.5 * h)
            k4 = dr_dm(mass + h)
            distance += h / 6.0 * (k1 + 4.0 * k2 + k4)   # RK4 on a quadrature (Simpson)
            mass += h
    finally:
        model.set_mass(mp)
    return Cruise(distance, distance / speed, m0 - m1)


def performance_table(model, altitude, speeds, tsfc) -> list[tuple]:
    """Rows (V, drag, SAR, specific endurance, stall) of the trimmed model at its current
    mass; ``stall`` says why a speed is beyond stall ("" when it is not)."""
    rows = []
    for v in speeds:
        point = trimmed_drag(model, altitude, v)
        drag = point.drag
        rows.append((v, drag, specific_air_range(v, drag, tsfc), specific_endurance(drag, tsfc),
                     point.stall))
    return rows


__all__ = ["specific_air_range", "specific_endurance", "range_constant_altitude_speed",
           "endurance_constant_altitude_speed", "range_constant_altitude_lift",
           "endurance_constant_lift", "range_cruise_climb", "fuel_to_carry_fuel",
           "fuel_for_range_cruise_climb", "fuel_to_carry_fuel_cruise_climb", "Cruise",
           "cruise_numerically", "performance_table"]
