"""Precomputed fuel mass properties: each tank's fuel CG and inertia per unit mass
tabulated over fill fraction and specific-force direction, interpolated at run time.

The direction of the specific force f is given by two angles: theta = atan2(f_x, -f_z)
(the pitch of steady level flight) and phi = asin(f_y / |f|) (zero in coordinated
flight). A table holds, at every node (theta, phi, fill), the exact results of
:mod:`.fuel_plane` (Eqs 6.77-6.79): CG (3) and inertia about the CG per unit mass (6);
the mass itself is exact (density times volume). Interpolation is cubic (four-point Lagrange) in each of
the three coordinates, the fill coordinate stretched at both ends (:func:`fill_of`). Directions outside the table fall back to the exact computation.

Tables are built once per tank definition (keyed by a hash of the tank planes, the
grid and the source of the modules that build them, :data:`BUILDER_SOURCES`) and cached
in ``fmus/fuel/generated/``, which the FuelSystem FMU bundles: the
build (``aerofmu build``) creates them when missing, an instance only reads them.
The error against the exact computation over the table's range is tested
(tests/fuel/test_fuel_tables.py): per tank, CG within 1 mm and inertia within 0.5 % of
the tank's full inertia scale, at fills above 2 %.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..common.ordered import dot
from .fuel_plane import heights_of_volumes, wet_moments
from .tanks import Tank
from .tetrahedra import from_moments

CACHE = Path(__file__).resolve().parent / "generated"
#: the modules whose code computes a table (this one, what it imports to build one, and
#: theirs), relative to ``fmus/``: a change to any of them is a new cache key. Inside an
#: FMU the bundle carries the same files byte for byte, so the FMU finds its tables.
BUILDER_SOURCES = ("fuel/tables.py", "fuel/fuel_plane.py", "fuel/tetrahedra.py",
                   "fuel/polyhedron.py", "fuel/tanks.py", "common/mass_properties.py",
                   "common/ordered.py")


@dataclass(frozen=True)
class Grid:
    theta: tuple[float, float, int] = (math.radians(-20.0), math.radians(30.0), 51)
    phi: tuple[float, float, int] = (math.radians(-3.0), math.radians(3.0), 13)
    fills: int = 41

    def axes(self):
        """theta and phi nodes, and fill nodes uniform in s = fill^(1/3): near empty the
        fuel is a corner wedge whose CG moves like the cube root of its volume."""
        s = np.linspace(0.0, 1.0, self.fills)
        return np.linspace(*self.theta), np.linspace(*self.phi), fill_of(s)


def fill_of(s):
    """Fill fraction at the table coordinate s: f = s^3 / (s^3 + (1 - s)^3), so that
    near empty (a wedge of fuel in the lowest corner) and near full (a wedge of ullage
    in the highest) the CG moves linearly with s."""
    return s ** 3 / (s ** 3 + (1.0 - s) ** 3)


def coordinate_of(fill: float) -> float:
    """Inverse of :func:`fill_of`."""
    a, b = fill ** (1.0 / 3.0), (1.0 - fill) ** (1.0 / 3.0)
    return a / (a + b)


def stencil(x: float, n: int) -> tuple[int, tuple[float, float, float, float]]:
    """Cubic Lagrange interpolation on nodes 0 .. n-1 at position x: the first of the four
    nodes used and their weights (the stencil shifts inward at the ends)."""
    i = min(max(int(x) - 1, 0), n - 4)
    t = x - i - 1.0                       # the nodes sit at t = -1, 0, 1, 2
    a, b, c = t + 1.0, t - 1.0, t - 2.0
    tb = t * b
    return i, (-tb * c / 6.0, a * b * c / 2.0, -a * t * c / 2.0, a * tb / 6.0)


def direction_angles(up) -> tuple[float, float]:
    """(theta, phi) of the unit vector ``up`` along the specific force."""
    ux, uy, uz = up
    return math.atan2(ux, -uz), math.asin(max(-1.0, min(1.0, uy)))


def up_of(theta: float, phi: float) -> np.ndarray:
    c = math.cos(phi)
    return np.array([c * math.sin(theta), math.sin(phi), -c * math.cos(theta)])


def tank_table(tank: Tank, grid: Grid) -> np.ndarray:
    """Array (n_theta, n_phi, n_fill, 9): CG and inertia per unit mass at each node."""
    thetas, phis, fills = grid.axes()
    table = np.zeros((len(thetas), len(phis), len(fills), 9))
    for i, theta in enumerate(thetas):
        for j, phi in enumerate(phis):
            up = up_of(theta, phi)
            heights = heights_of_volumes(tank.shape, up, fills * tank.capacity, tank.capacity)
            for k, height in enumerate(heights):
                if k == 0:
                    low = tank.shape.vertices[int(np.argmin(dot(tank.shape.vertices, up)))]
                    table[i, j, k, :3] = low
                    continue
                v, first, second = wet_moments(tank.shape, up, height)
                mp = from_moments(1.0, first / v, second / v)
                table[i, j, k] = mp[1:]
    return table


_MIRROR = np.array([1.0, -1.0, 1.0, 1.0, 1.0, 1.0, -1.0, 1.0, -1.0])  #: y -> -y on a row


def _mirrored(shape) -> np.ndarray:
    return np.sort(np.round(shape.vertices * (1.0, -1.0, 1.0), 9).view("f8,f8,f8"), axis=0)


def _tables_by_symmetry(tanks: list[Tank], grid: Grid) -> list[np.ndarray]:
    """Each tank's table, a mirror image (y -> -y) taken from its twin's table at -phi
    (the phi grid is symmetric), a tank symmetric about y = 0 from its own phi >= 0 half."""
    if abs(grid.phi[0] + grid.phi[1]) > 1e-15:
        return [tank_table(t, grid) for t in tanks]
    shapes = [np.sort(np.round(t.shape.vertices, 9).view("f8,f8,f8"), axis=0) for t in tanks]
    tables: list[np.ndarray] = []
    for k, tank in enumerate(tanks):
        mirror = _mirrored(tank.shape)
        twin = next((i for i in range(k) if shapes[i].shape == mirror.shape
                     and np.array_equal(shapes[i], mirror)), None)
        if twin is not None:
            tables.append(tables[twin][:, ::-1] * _MIRROR)
        elif shapes[k].shape == mirror.shape and np.array_equal(shapes[k], mirror):
            half = grid.phi[2] // 2
            upper = tank_table(tank, Grid((grid.theta), (0.0, grid.phi[1], grid.phi[2] - half),
                                          grid.fills))
            tables.append(np.concatenate([upper[:, :0:-1] * _MIRROR, upper], axis=1))
        else:
            tables.append(tank_table(tank, grid))
    return tables


def _key(tanks: list[Tank], grid: Grid, root: Path | None = None) -> str:
    """Cache key: the grid, each tank's name and planes, and the builder's source code
    (``root`` the folder holding ``fuel/`` and ``common/``: this package's parent)."""
    root = Path(__file__).resolve().parent.parent if root is None else root
    digest = hashlib.sha256(repr(grid).encode() + b"float32")
    for name in BUILDER_SOURCES:
        digest.update(name.encode() + b"\0" + (root / name).read_bytes())
    for tank in tanks:
        digest.update(tank.name.encode())
        digest.update(np.ascontiguousarray(np.round(tank.shape.planes, 12)).tobytes())
    return digest.hexdigest()[:16]


def cached_tables(tanks: list[Tank], grid: Grid = Grid(), build: bool = True) -> np.ndarray | None:
    """The tables of these tanks (n_tanks, n_theta, n_phi, n_fill, 9): read from the
    cache, else built and written there (``build``), else None."""
    path = CACHE / f"fuel_tables_{_key(tanks, grid)}.npy"
    if path.exists():
        return np.load(path)
    if not build:
        return None
    # float32: 7 significant digits, a few micrometres on a CG 20 m from the datum
    tables = np.stack(_tables_by_symmetry(tanks, grid)).astype(np.float32)
    CACHE.mkdir(exist_ok=True)
    for old in CACHE.glob("fuel_tables_*.npy"):
        old.unlink()
    temporary = path.with_suffix(".partial")
    with open(temporary, "wb") as file:
        np.save(file, tables)
    temporary.replace(path)
    return tables


def _weighed(values: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """``sum_m values[m] weights[m]`` over the first axis (four long), added in the order
    m = 0, 1, 2, 3 (``weights`` broadcasts against ``values``).

    Elementwise products and sums only (each correctly rounded by IEEE 754, whatever SIMD
    width numpy uses), never a BLAS product or a numpy reduction, whose summation order
    depends on the CPU and the batch: so a tank's value is the same bits alone, in a batch,
    blended as a column or in plain floats (``a w0 + b w1 + c w2 + d w3``, the same
    order), on every x86-64 CPU."""
    p = values * weights
    return p[0] + p[1] + p[2] + p[3]


class TableModel:
    """Interpolated mass properties of every tank.

    ``direction(theta, phi)`` sets the four-by-four direction stencil (again only when the
    direction changes); ``tanks(indices, fills)`` then weighs, for each tank, the 4 x 4 x 4
    nodes around (theta, phi, fill): over phi, then theta, then the fill, each a four-term
    sum in a fixed order (:func:`_weighed`), so the result of a tank depends on its own
    nodes and weights only. ``covers(theta, phi)`` tells whether the angles lie inside
    the table.
    """

    def __init__(self, tables: np.ndarray, grid: Grid = Grid()):
        self.tables = tables
        self.grid = grid
        self._theta0, self._theta1, nt = grid.theta
        self._phi0, self._phi1, npf = grid.phi
        self._dtheta = (self._theta1 - self._theta0) / (nt - 1)
        self._dphi = (self._phi1 - self._phi0) / (npf - 1)
        self._n = (nt, npf)
        self._nf = grid.fills - 1
        self._angles = None
        self._corner = (0, 0)
        self._wtheta = self._wphi = np.zeros(4)
        self._rows = {}
        self._seen = set()
        #: every 4 x 4 x 4 block of nodes as a view: [tank, i, j, k] -> (9, 4, 4, 4)
        self._windows = np.lib.stride_tricks.sliding_window_view(tables, (4, 4, 4), axis=(1, 2, 3))

    def covers(self, theta: float, phi: float) -> bool:
        return self._theta0 <= theta <= self._theta1 and self._phi0 <= phi <= self._phi1

    def direction(self, theta: float, phi: float) -> None:
        if (theta, phi) == self._angles:
            return
        i, wtheta = stencil((theta - self._theta0) / self._dtheta, self._n[0])
        j, wphi = stencil((phi - self._phi0) / self._dphi, self._n[1])
        self._corner = (i, j)
        self._wtheta, self._wphi = np.array(wtheta), np.array(wphi)
        self._angles = (theta, phi)
        self._rows: dict[int, list] = {}
        self._seen: set[int] = set()

    def _column(self, index: int) -> list[list[float]]:
        """Tank ``index``'s whole fill column blended over the direction (n_fill rows of 9)."""
        i, j = self._corner
        nodes = self.tables[index, i:i + 4, j:j + 4]                  # (theta, phi, fill, 9)
        over_phi = _weighed(nodes.transpose(1, 0, 2, 3), self._wphi[:, None, None, None])
        return _weighed(over_phi, self._wtheta[:, None, None]).tolist()

    def tank(self, index: int, fill: float) -> list[float]:
        """CG and inertia per unit mass of tank ``index`` at ``fill`` (0..1)."""
        return self.tanks([index], [fill])[0]

    def tanks(self, indices: list[int], fills: list[float]) -> list[list[float]]:
        """CG and inertia per unit mass of several tanks at their fills.

        A tank first seen at a direction is weighed from its 64 nodes (all such tanks in
        one gather); seen again (a tank being drawn in steady flight), its fill column is
        blended over the direction once and later calls weigh four rows in plain floats.
        Every path makes the same operations on the same numbers, so the same bits.
        """
        nf = self._nf
        out: list = [None] * len(indices)
        fresh = []                                  # (position, tank, first fill node, weights)
        for n, (index, fill) in enumerate(zip(indices, fills)):
            k, w = stencil(coordinate_of(fill) * nf, nf + 1)
            if index in self._seen and index not in self._rows:
                self._rows[index] = self._column(index)
            rows = self._rows.get(index)
            if rows is None:
                fresh.append((n, index, k, w))
                continue
            w0, w1, w2, w3 = w
            out[n] = [a * w0 + b * w1 + c * w2 + d * w3 for a, b, c, d in zip(*rows[k:k + 4])]
        if fresh:
            i, j = self._corner
            self._seen.update(f[1] for f in fresh)
            # (n, 9, theta, phi, fill) float32; the float64 weights make every product float64
            blocks = self._windows[[f[1] for f in fresh], i, j, [f[2] for f in fresh]]
            over_phi = _weighed(blocks.transpose(3, 0, 1, 2, 4), self._wphi[:, None, None, None, None])
            over_theta = _weighed(over_phi.transpose(2, 0, 1, 3), self._wtheta[:, None, None, None])
            weights = np.array([f[3] for f in fresh]).T[:, :, None]      # (fill, n, 1)
            values = _weighed(over_theta.transpose(2, 0, 1), weights).tolist()
            for (n, *_), value in zip(fresh, values):
                out[n] = value
        return out
