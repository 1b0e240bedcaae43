"""The trim drag curve and the minimum-drag speeds (Diston Vol. 2, 4.63-4.85, 4.94-4.96).

* Parabolic polar C_D = C_D0 + K C_L^2 in level flight (4.63-4.65):
  D = q S C_D0 + K W^2 / (q S); minimum drag D_min = 2 W sqrt(K C_D0) (4.66) at
  V_md = sqrt(2 W / (rho S)) (K / C_D0)^(1/4) (4.67).
* Relative speed u = V / V_md (4.68) and relative drag d = D / D_min = (u^2 + 1/u^2) / 2
  (4.70-4.72); the two speeds of a given relative drag are the roots of 4.72.
* V_md grows as sqrt(W / sigma): its EAS depends on the weight only, D_md on the weight
  only, not the altitude (4.73-4.76).
* Speed of maximum V / D (the jet's maximum-range speed) V_mr = 3^(1/4) V_md; speed
  stability: the front side V > V_md (dD/dV > 0), the back side below; 1.15 V_md is the
  customary lowest cruise speed with a margin of speed stability (4.94-4.96).
* Trim drag (4.78-4.80): with the tail carrying C_L,T the induced drag is
  K_WB C_L,WB^2 + (S_T / S_W) K_T C_L,T^2; the curve here is computed by trimming the
  model at each speed, so it includes the trim drag and the wave drag.
* CG for minimum drag (4.77-4.84): with M_0 neglected (4.77) the lifts share the weight
  as L_WB = (l_T / l) W, L_T = (l_WB / l) W, l the distance from the wing-body to the tail
  aerodynamic centre and l_WB, l_T the CG's distances from them; the drag 4.78-4.81 is
  least for l_WB / l = k_DWB S_T / (k_DT S_W + k_DWB S_T) (4.82-4.84), i.e. the CG at
  h_D = h_0 + (l / c) k_DWB S_T / (k_DT S_W + k_DWB S_T). For the default aircraft this
  lies aft of the neutral point and of the aft CG limit (the book's point: least drag
  asks for about neutral stability, 4.85); :func:`optimal_cg` says so.
* Points beyond stall (see ``trim.stall_problems``) are computed with the linear model
  and flagged (``DragPoint.stall``), not refused, so that a sweep of speeds completes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from ...common.isa import G0, atmosphere
from ..trim import stall_problems, trim_4dof

MAX_RANGE_FACTOR = 3.0 ** 0.25   #: V_mr / V_md for a parabolic polar (4.96)
SPEED_STABLE_FACTOR = 1.15       #: the customary 1.15 V_md (4.96)


@dataclass(frozen=True)
class ParabolicPolar:
    """C_D = C_D0 + K C_L^2 on reference area ``area``."""

    cd0: float
    k: float
    area: float

    def drag(self, weight, rho, speed):
        qs = 0.5 * rho * speed * speed * self.area
        return qs * self.cd0 + self.k * weight * weight / qs

    def minimum_drag_speed(self, weight, rho):
        """V_md (4.67)."""
        return math.sqrt(2.0 * weight / (rho * self.area)) * (self.k / self.cd0) ** 0.25

    def minimum_drag(self, weight):
        """D_min = 2 W sqrt(K C_D0) (4.66)."""
        return 2.0 * weight * math.sqrt(self.k * self.cd0)

    @property
    def max_lift_to_drag(self):
        return 0.5 / math.sqrt(self.k * self.cd0)

    def max_range_speed(self, weight, rho):
        """V_mr = 3^(1/4) V_md (4.96)."""
        return MAX_RANGE_FACTOR * self.minimum_drag_speed(weight, rho)


def relative_drag(u):
    """d = D / D_min at relative speed u = V / V_md (4.71-4.72)."""
    return 0.5 * (u * u + 1.0 / (u * u))


def relative_speeds_at_drag(ratio):
    """The two relative speeds (back side, front side) of a relative drag d >= 1 (roots of 4.72)."""
    root = math.sqrt(ratio * ratio - 1.0)
    return math.sqrt(ratio - root), math.sqrt(ratio + root)


@dataclass(frozen=True)
class DragPoint:
    speed: float
    drag: float
    profile: float      #: zero-lift plus flap drag, N
    induced: float      #: wing-body induced drag, N
    tail: float         #: tail induced (trim) drag, N
    wave: float         #: N
    alpha: float
    delta_t: float
    tail_lift: float    #: N
    stall: str = ""     #: why the point is beyond stall ("" when it is not)


def trimmed_drag(model, altitude, speed) -> DragPoint:
    """Level-flight drag at ``speed`` with the model trimmed (its mass and CG as set)."""
    t = trim_4dof(model, altitude, speed, check_stall=False)
    _, _, rho, sound = atmosphere(altitude)
    qbar = 0.5 * rho * speed * speed
    aero = model.aero
    # trim_4dof leaves the model configured with the trim's controls
    lift, drag, *_, loads = aero.forces(t.alpha, 0.0, speed, qbar, speed / sound, 0.0, 0.0, 0.0,
                                        0.0)
    induced = loads[2] + loads[3]
    cl_wb = (lift - loads[4]) / (qbar * aero.s)
    wave = qbar * aero.s * aero.wave_drag(speed / sound, cl_wb)
    return DragPoint(speed, drag, drag - induced - loads[5] - wave, induced, loads[5], wave,
                     t.alpha, t.delta_t, loads[4],
                     "; ".join(stall_problems(model, t.alpha, speed, altitude)))


def drag_curve(model, altitude, speeds) -> list[DragPoint]:
    return [trimmed_drag(model, altitude, v) for v in speeds]


def minimum_drag_speed(model, altitude, low=100.0, high=None) -> float:
    """V_md of the trimmed model: the speed of least level-flight drag."""
    high = high or 0.95 * atmosphere(altitude)[3]
    found = minimize_scalar(lambda v: trimmed_drag(model, altitude, v).drag,
                            bounds=(low, high), method="bounded", options={"xatol": 1e-4})
    return float(found.x)


def max_range_speed(model, altitude, low=100.0, high=None) -> float:
    """V_mr of the trimmed model: the speed of greatest V / D."""
    high = high or 0.95 * atmosphere(altitude)[3]
    found = minimize_scalar(lambda v: -v / trimmed_drag(model, altitude, v).drag,
                            bounds=(low, high), method="bounded", options={"xatol": 1e-4})
    return float(found.x)


def effective_polar(model, altitude, speeds, masses=None) -> ParabolicPolar:
    """Least-squares C_D0 and K of the trimmed level-flight drag.

    Sampled at each of ``speeds`` at the model's mass, or, with ``masses``, at each mass
    (same length as ``speeds``, CG held): the polar that best represents the trim drag
    over a cruise's range of C_L.
    """
    rho = atmosphere(altitude)[2]
    area = model.aero.s
    mp = model.mass_properties
    masses = [mp.mass] * len(speeds) if masses is None else masses
    rows, values = [], []
    try:
        for v, mass in zip(speeds, masses):
            model.set_mass(mp._replace(mass=mass))
            point = trimmed_drag(model, altitude, v)
            qs = 0.5 * rho * v * v * area
            rows.append([1.0, (mass * G0 / qs) ** 2])
            values.append(point.drag / qs)
    finally:
        model.set_mass(mp)
    (cd0, k), *_ = np.linalg.lstsq(np.array(rows), np.array(values), rcond=None)
    return ParabolicPolar(float(cd0), float(k), area)


def minimum_drag_variation(polar: ParabolicPolar, weights, altitudes) -> list[tuple]:
    """Rows (weight N, altitude m, V_md TAS, V_md EAS, D_md) showing 4.73-4.76."""
    rows = []
    for weight in weights:
        for altitude in altitudes:
            rho = atmosphere(altitude)[2]
            v_md = polar.minimum_drag_speed(weight, rho)
            rows.append((weight, altitude, v_md, v_md * math.sqrt(rho / 1.225),
                         polar.minimum_drag(weight)))
    return rows


@dataclass(frozen=True)
class OptimalCG:
    """The CG of least trim drag by 4.82-4.84, and where it lies (fractions of the MAC)."""

    cg: float                   #: h_D
    lift_share: float           #: l_WB / l (4.82)
    drag_factor: float          #: F_D (4.83)
    forward_limit: float
    aft_limit: float
    neutral_point: float

    @property
    def warnings(self) -> list[str]:
        found = []
        if not self.forward_limit <= self.cg <= self.aft_limit:
            found.append(f"outside the CG envelope {self.forward_limit:.1%} .. "
                         f"{self.aft_limit:.1%} MAC")
        if self.cg > self.neutral_point:
            found.append(f"aft of the neutral point {self.neutral_point:.1%} MAC "
                         "(statically unstable)")
        return found


def optimal_cg(model) -> OptimalCG:
    """CG of least trim drag (4.82-4.84), M_0 neglected as in 4.77, with the envelope check."""
    from .stability import neutral_point
    aero, v = model.aero, model.aero.data_values
    share = aero.k_wb * aero.s_t / (aero.k_t * aero.s + aero.k_wb * aero.s_t)
    factor = aero.k_wb * aero.k_t / (aero.k_t * aero.s + aero.k_wb * aero.s_t)
    arm = aero.x_wb - aero.x_t                               # l, wing-body to tail centre
    cg = (-aero.x_wb + share * arm) / aero.c
    return OptimalCG(cg, share, factor, -v["cg_x_forward_limit"] / aero.c,
                     -v["cg_x_aft_limit"] / aero.c, neutral_point(aero))
