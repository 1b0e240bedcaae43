"""Static and manoeuvre stability: neutral point, manoeuvre point and margins (4.53-4.59).

CG positions are given as h, the fraction of the MAC aft of its leading edge (x = -h c).

* controls-fixed neutral point, the aerodynamic centre with q = 0 (4.53-4.54, 4.56): the
  CG where dC_M/d(alpha) = 0 at fixed tail angle
      h_N = [a_WB h_0 + (S_T/S_W) a_T (1 - d(eps)/d(alpha)) h_T] / a,
      a   = a_WB + (S_T/S_W) a_T (1 - d(eps)/d(alpha))         (whole-aircraft lift slope)
  which is the book's h_N = h_0 + V_T (a_T / a)(1 - d(eps)/d(alpha)) with the tail volume
  V_T = S_T (h_T - h_0) / S_W taken from the wing-body aerodynamic centre;
* controls-fixed static margin H_N = h_N - h (4.57);
* manoeuvre point, the aerodynamic centre with q not zero (4.58): the CG where the tail
  angle per g is zero in a pull-up,
  q = g (n - 1) / V; with the pitch-rate tail term L_T,q = q_bar S_T a_T l_T / V,
      h_M - h_N = rho S_T a_T l_T^2 / (2 c (m - rho S_T a_T l_T / 2))
  (the book's rho S_T a_T l_T^2 / (2 m c) when the small denominator term is dropped);
* controls-fixed manoeuvre margin H_M = h_M - h (4.59).
"""

from __future__ import annotations

from dataclasses import dataclass

from ...common.isa import atmosphere


@dataclass(frozen=True)
class StabilityMargins:
    cg: float                 #: h, fraction of MAC
    neutral_point: float      #: h_N
    manoeuvre_point: float    #: h_M
    manoeuvre_point_book: float  #: h_M by the book's approximation (no denominator term)

    @property
    def static_margin(self) -> float:
        return self.neutral_point - self.cg

    @property
    def manoeuvre_margin(self) -> float:
        return self.manoeuvre_point - self.cg


def neutral_point(aero) -> float:
    """Controls-fixed neutral point h_N (4.56) of an :class:`~..aerodynamics.Aerodynamics`.

    The lift slopes' Mach factor is common to wing-body and tail, so h_N does not depend
    on the Mach number.
    """
    tail = aero.s_t / aero.s * aero.a_t * (1.0 - aero.eps_alpha)
    h_0 = -aero.x_wb / aero.c
    h_t = -aero.x_t / aero.c
    return (aero.a_wb * h_0 + tail * h_t) / (aero.a_wb + tail)


def margins(model, altitude: float, mach: float | None = None) -> StabilityMargins:
    """Margins of a :class:`~..equations_of_motion.FlightModel` at its current mass/CG.

    The tail's lift slope in the pitch-rate term is that at ``mach`` (default: the data's
    ``lift_slope_mach``, where it is the data's a_T).
    """
    aero = model.aero
    rho = atmosphere(altitude)[2]
    arm = model.x_cg - aero.x_t
    h_n = neutral_point(aero)
    slope = aero.a_t if mach is None else aero.a_t * aero.compressibility(mach)
    pitch_rate_lift = 0.5 * rho * aero.s_t * slope * arm
    h_m = h_n + pitch_rate_lift * arm / (aero.c * (model.mass - pitch_rate_lift))
    h_m_book = h_n + pitch_rate_lift * arm / (aero.c * model.mass)
    return StabilityMargins(-model.x_cg / aero.c, h_n, h_m, h_m_book)
