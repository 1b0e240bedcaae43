"""Exact mass properties of tetrahedra and of convex polyhedra split into tetrahedra.

Book: D. J. Diston, *Aircraft Dynamics* (Wiley 2024), section 6.3.4, after Tonon (2004),
"Explicit exact formulas for the 3-D tetrahedron inertia tensor in terms of its vertex
coordinates", J. Math. Stat. 1(1) 8-11:

* centroid and mass (6.77, 6.78): P = (V1 + V2 + V3 + V4) / 4,
  m = rho / 6 det[V1 - V4, V2 - V4, V3 - V4]
* inertia about the coordinate origin (6.79): J_x = m (T_y + T_z) / 10, likewise J_y, J_z,
  J_xy = m (D_xy + S_xy) / 20, likewise J_yz, J_zx, with D_uv = sum_i u_i v_i,
  S_uv = sum_i sum_j u_i v_j and T_u = sum_i sum_{j >= i} u_i u_j; the tensor is
  [[J_x, -J_xy, -J_zx], [-J_xy, J_y, -J_yz], [-J_zx, -J_yz, J_z]], so a product is the
  integral of u v dm (the convention of :mod:`fmus.common.mass_properties`).

A convex polyhedron is split as the book describes: one vertex is chosen as the apex and
every face not containing it is fanned into N - 2 triangles, each the base of one
tetrahedron; the parts are aggregated about the origin and moved to the CG by the
parallel-axis theorem (6.64).
"""

from __future__ import annotations

import numpy as np

from ..common.mass_properties import MassProperties


def tetrahedra_moments(a, b, c, d):
    """Volume, first moments and second moments about the origin of tetrahedra.

    ``a, b, c, d``: arrays (n, 3) of vertices. Returns (volume (n,), first (n, 3) =
    volume * centroid, second (n, 6) = integrals of (x x, y y, z z, x y, x z, y z) dV).
    The volume is signed: positive when (a - d, b - d, c - d) is right-handed (6.78).
    """
    p, q, r = a - d, b - d, c - d
    volume = (p[:, 0] * (q[:, 1] * r[:, 2] - q[:, 2] * r[:, 1])
              + p[:, 1] * (q[:, 2] * r[:, 0] - q[:, 0] * r[:, 2])
              + p[:, 2] * (q[:, 0] * r[:, 1] - q[:, 1] * r[:, 0])) / 6.0
    total = a + b + c + d
    first = volume[:, None] * total / 4.0
    # sum_i sum_{j>=i} u_i u_j = (sum_i u_i^2 + (sum_i u_i)^2) / 2, and
    # D_uv + S_uv = sum_i u_i v_i + (sum u)(sum v); T_u / 10 = (D_uu + S_uu) / 20.
    squares = a[:, :, None] * a[:, None, :] + b[:, :, None] * b[:, None, :] \
        + c[:, :, None] * c[:, None, :] + d[:, :, None] * d[:, None, :]
    outer = squares + total[:, :, None] * total[:, None, :]
    second = outer * (volume / 20.0)[:, None, None]
    index = ([0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2])
    return volume, first, second[:, index[0], index[1]]


def tetrahedron(v1, v2, v3, v4, density: float = 1.0) -> MassProperties:
    """Mass, CG and inertia about the CG of one solid tetrahedron (6.77-6.79).

    The vertex order does not matter: the mass is density * |volume|.
    """
    a, b, c, d = (np.asarray(v, float)[None, :] for v in (v1, v2, v3, v4))
    volume, first, second = tetrahedra_moments(a, b, c, d)
    sign = 1.0 if volume[0] >= 0.0 else -1.0
    return from_moments(density * abs(volume[0]), first[0] / volume[0],
                        second[0] * (density * sign))


def from_moments(mass: float, cg, second) -> MassProperties:
    """MassProperties from the mass, CG and second moments ``(xx, yy, zz, xy, xz, yz)``
    (integrals of u v dm about the origin): Eq. 6.60 about the origin, then the
    parallel-axis theorem (6.64) to the CG."""
    mass = float(mass)
    x, y, z = (float(v) for v in cg)
    sxx, syy, szz, sxy, sxz, syz = (float(v) for v in second)
    cxx, cyy, czz = sxx - mass * x * x, syy - mass * y * y, szz - mass * z * z
    return MassProperties(mass, x, y, z, cyy + czz, czz + cxx, cxx + cyy,
                          sxy - mass * x * y, sxz - mass * x * z, syz - mass * y * z)


def fan(vertices, faces):
    """The book's space-filling split: tetrahedra (apex, f0, fk, fk+1) from the first
    vertex of the polyhedron over every face not containing it (faces ordered
    counter-clockwise seen from outside). Returns the four vertex arrays."""
    vertices = np.asarray(vertices, float)
    apex = faces[0][0]
    first, second, third = [], [], []
    for face in faces:
        if apex in face:
            continue
        for k in range(1, len(face) - 1):
            first.append(face[0])
            second.append(face[k + 1])
            third.append(face[k])
    a = np.broadcast_to(vertices[apex], (len(first), 3))
    return a, vertices[first], vertices[second], vertices[third]


def polyhedron_moments(vertices, faces):
    """Volume, first moments (3,) and second moments (6,) of a convex polyhedron."""
    volume, first, second = tetrahedra_moments(*fan(vertices, faces))
    return volume.sum(), first.sum(axis=0), second.sum(axis=0)


def polyhedron(vertices, faces, density: float = 1.0) -> MassProperties:
    """Mass properties of a uniform convex polyhedron (tetrahedra fan, 6.77-6.79, 6.64)."""
    volume, first, second = polyhedron_moments(vertices, faces)
    if not volume > 0.0:
        raise ValueError(f"polyhedron volume {volume:.6g} m3 is not positive")
    return from_moments(float(density * volume), first / volume, second * density)
