"""Mass, centre of gravity and inertia of an aircraft made of components.

The one mass-properties module of the project (the airframe combines its zero-fuel
mass with the fuel from the fuel ports; the fuel system combines its tanks). Book
references are to D. J. Diston, *Computational Modelling and Simulation of Aircraft and
the Environment*, Vol. 2 (Wiley 2024), section 6:

* total mass and CG (6.72, 6.73):  m = sum m_i,  r_cg = sum m_i r_i / m
* moments of inertia about the combined CG, parallel-axis theorem (6.74, 6.75):
  I_xx = sum [I_xx,i + m_i ((y_i - y)^2 + (z_i - z)^2)], likewise I_yy, I_zz
* products of inertia (6.76): I_xy = sum [I_xy,i + m_i (x_i - x)(y_i - y)], likewise
  I_xz, I_yz, where a product is defined as I_xy = integral of x y dm
* a change of frame (6.68, 6.71): p0 = r01 + R01 p1, J0 = R01 J1 R10
* the inertia tensor (6.79): J = [[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]]

Axes are body axes (x forward, y starboard, z down); each component's inertia is about
its own CG. Plain floats, no numpy: the airframe calls :func:`combine` at run time.
"""

from __future__ import annotations

from typing import Iterable, NamedTuple


class MassProperties(NamedTuple):
    """A body's mass (kg), CG (m, body axes) and inertia about its own CG (kg.m2).

    A named tuple rather than a dataclass: the airframe builds one per step while the
    fuel inputs change, and a tuple is several times cheaper to create.
    """

    mass: float
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    ixx: float = 0.0
    iyy: float = 0.0
    izz: float = 0.0
    ixy: float = 0.0
    ixz: float = 0.0
    iyz: float = 0.0

    @property
    def cg(self) -> tuple[float, float, float]:
        return self.x, self.y, self.z

    def tensor(self) -> list[list[float]]:
        """The inertia tensor J about the CG in the book's Eq. 6.79 form."""
        return [[self.ixx, -self.ixy, -self.ixz],
                [-self.ixy, self.iyy, -self.iyz],
                [-self.ixz, -self.iyz, self.izz]]

    def inertia_about(self, x: float, y: float, z: float) -> tuple[float, ...]:
        """(Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the point (x, y, z), parallel axes."""
        dx, dy, dz = self.x - x, self.y - y, self.z - z
        m = self.mass
        return (self.ixx + m * (dy * dy + dz * dz), self.iyy + m * (dx * dx + dz * dz),
                self.izz + m * (dx * dx + dy * dy), self.ixy + m * dx * dy,
                self.ixz + m * dx * dz, self.iyz + m * dy * dz)


def point_mass(mass: float, x: float, y: float, z: float) -> MassProperties:
    return MassProperties(mass, x, y, z)


def cuboid(mass: float, x: float, y: float, z: float,
           length: float, width: float, height: float) -> MassProperties:
    """A uniform rectangular block with edges along the body axes (lengths along x, y, z)."""
    k = mass / 12.0
    return MassProperties(mass, x, y, z, k * (width ** 2 + height ** 2),
                          k * (length ** 2 + height ** 2), k * (length ** 2 + width ** 2))


def combine(parts: Iterable[MassProperties]) -> MassProperties:
    """Total mass, CG and inertia about the combined CG (Eqs 6.72-6.76).

    Raises ValueError when the total mass is not positive.
    """
    parts = tuple(parts)
    mass = first_x = first_y = first_z = 0.0
    for p in parts:
        mass += p.mass
        first_x += p.mass * p.x
        first_y += p.mass * p.y
        first_z += p.mass * p.z
    if not mass > 0.0:
        raise ValueError(f"total mass {mass:.6g} kg is not positive")
    x, y, z = first_x / mass, first_y / mass, first_z / mass
    ixx = iyy = izz = ixy = ixz = iyz = 0.0
    for p in parts:
        jxx, jyy, jzz, jxy, jxz, jyz = p.inertia_about(x, y, z)
        ixx += jxx
        iyy += jyy
        izz += jzz
        ixy += jxy
        ixz += jxz
        iyz += jyz
    return MassProperties(mass, x, y, z, ixx, iyy, izz, ixy, ixz, iyz)


def add(a: MassProperties, b: MassProperties) -> MassProperties:
    """Two bodies combined: Eqs 6.72-6.76 in their two-body form.

    With the separation d = r_b - r_a and the reduced mass mu = m_a m_b / (m_a + m_b) the
    parallel-axis sums collapse to J = J_a + J_b + mu (|d|^2 1 - d d^T) about the combined
    CG. Equal to ``combine([a, b])`` (a test checks it) at a third of its cost; the
    airframe adds its fuel this way at every step the fuel inputs change.
    """
    m_a, x_a, y_a, z_a, ixx_a, iyy_a, izz_a, ixy_a, ixz_a, iyz_a = a
    m_b, x_b, y_b, z_b, ixx_b, iyy_b, izz_b, ixy_b, ixz_b, iyz_b = b
    mass = m_a + m_b
    if not mass > 0.0:
        raise ValueError(f"total mass {mass:.6g} kg is not positive")
    fraction = m_b / mass
    dx, dy, dz = x_b - x_a, y_b - y_a, z_b - z_a
    mu = m_a * fraction
    return MassProperties(mass, x_a + fraction * dx, y_a + fraction * dy, z_a + fraction * dz,
                          ixx_a + ixx_b + mu * (dy * dy + dz * dz),
                          iyy_a + iyy_b + mu * (dx * dx + dz * dz),
                          izz_a + izz_b + mu * (dx * dx + dy * dy),
                          ixy_a + ixy_b + mu * dx * dy, ixz_a + ixz_b + mu * dx * dz,
                          iyz_a + iyz_b + mu * dy * dz)


def transformed(mp: MassProperties, rotation, origin=(0.0, 0.0, 0.0)) -> MassProperties:
    """The same body seen from frame 0 when ``rotation`` R_01 turns frame-1 vectors into
    frame 0 and frame 1's origin lies at ``origin`` in frame 0: the CG p0 = r01 + R01 p1
    (6.71) and the inertia about the CG J0 = R01 J1 R10 (6.68)."""
    r = rotation
    p = mp.cg
    cg = [origin[i] + r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2] for i in range(3)]
    j = mp.tensor()
    rj = [[sum(r[i][k] * j[k][m] for k in range(3)) for m in range(3)] for i in range(3)]
    t = [[sum(rj[i][k] * r[m][k] for k in range(3)) for m in range(3)] for i in range(3)]
    return MassProperties(mp.mass, *cg, t[0][0], t[1][1], t[2][2], -t[0][1], -t[0][2], -t[1][2])


def remove(total: MassProperties, part: MassProperties) -> MassProperties:
    """The remainder when ``part`` is taken out of ``total`` (inverse of :func:`combine`)."""
    mass = total.mass - part.mass
    if not mass > 0.0:
        raise ValueError(f"remaining mass {mass:.6g} kg is not positive")
    x = (total.mass * total.x - part.mass * part.x) / mass
    y = (total.mass * total.y - part.mass * part.y) / mass
    z = (total.mass * total.z - part.mass * part.z) / mass
    whole = total.inertia_about(x, y, z)
    piece = part.inertia_about(x, y, z)
    return MassProperties(mass, x, y, z, *(a - b for a, b in zip(whole, piece)))
