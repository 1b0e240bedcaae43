"""Uniform beams built as chains of rigid components (a plain module the structure tests share).

A beam of length L, bending stiffness EI and mass per length mu is cut into N equal rigid
segments of length d = L / N (mass mu d at the segment middle, pitch inertia mu d^3 / 12
about it); neighbouring segments are joined by a pitch spring k = EI / d, so the spring
energy k dtheta^2 / 2 is the beam's EI kappa^2 d / 2 with the curvature dtheta / d lumped
at the joint. At a clamped root the first joint carries half a segment of beam, k = 2 EI / d.
The beam lies along -x (as a wing component's elastic axis would along its own y) and
bends in the xz-plane about y.
"""

from __future__ import annotations

import math

from fmus.structure.components import structure_from_dict

LENGTH, EI, MU = 10.0, 1.0e6, 10.0


def beam(n: int, clamped: bool, length=LENGTH, ei=EI, mu=MU, tip_load=None):
    d = length / n
    m = mu * d
    j = m * d * d / 12.0
    segment = dict(mass=m, cg=[-0.5 * d, 0.0, 0.0], inertia=[j, j, j])
    components = [dict(segment, name="s0")] if not clamped else [
        dict(name="ground", mass=1.0, inertia=[1.0, 1.0, 1.0])]
    for i in range(1 if not clamped else 0, n):
        k = ei / d * (2.0 if clamped and i == 0 else 1.0)
        position = [0.0, 0.0, 0.0] if clamped and i == 0 else [-d, 0.0, 0.0]
        components.append(dict(segment, name=f"s{i}" if i else "s0", parent=components[-1]["name"],
                               position=position,
                               elastic=[dict(name="bending", axis="ry", stiffness=k)]))
    document = dict(name=f"beam_{n}", root_freedoms=[] if clamped else ["z", "pitch"],
                    component=components)
    if tip_load is not None:
        document["load"] = [dict(input="tip_force", component=components[-1]["name"],
                                 point=[-length, 0.0, 0.0], force=[0.0, 0.0, 1.0])]
        document["output"] = [dict(name="tip_z", component=components[-1]["name"],
                                   point=[-length, 0.0, 0.0], translation=[0.0, 0.0, 1.0])]
    return structure_from_dict(document)


def beta_l(omega: float, length=LENGTH, ei=EI, mu=MU) -> float:
    """beta L of a bending frequency: omega = (beta L)^2 sqrt(EI / (mu L^4))."""
    return math.sqrt(omega / math.sqrt(ei / (mu * length ** 4)))
