"""The precomputed mode against the exact computation (the tables' stated accuracy):
fuel CG within 1 mm and inertia within 0.5 % over the tables' range of specific-force
directions, at random loads."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fmus.fuel.mass_model import TankMassModel
from fmus.fuel.system import fill_in_order, system_properties
from fmus.fuel.tables import Grid, TableModel, cached_tables, coordinate_of, fill_of, stencil, up_of
from fmus.fuel.tanks import load_fuel_data

DATA = load_fuel_data()
TANKS = list(DATA.tanks.values())
RHO = 804.0


@pytest.fixture(scope="module")
def models():
    tables = cached_tables(TANKS)
    return TankMassModel(TANKS, TableModel(tables)), TankMassModel(TANKS)


def test_cubic_stencil_is_exact_for_cubics():
    for x in (0.0, 0.3, 1.7, 5.2, 8.9, 9.0):
        i, w = stencil(x, 10)
        values = [(i + k) ** 3 - 2.0 * (i + k) for k in range(4)]
        assert sum(a * b for a, b in zip(w, values)) == pytest.approx(x ** 3 - 2.0 * x, abs=1e-9)


def test_fill_coordinate_round_trip():
    for f in (0.0, 1e-6, 0.2, 0.5, 0.93, 1.0):
        assert fill_of(coordinate_of(f)) == pytest.approx(f, abs=1e-12)


def test_precomputed_system_fuel_within_1_mm_and_half_a_percent(models):
    table_model, exact_model = models
    grid = Grid()
    rng = np.random.default_rng(7)
    capacity = sum(RHO * t.capacity for t in TANKS)
    worst_cg = worst_j = 0.0
    for _ in range(40):
        theta = rng.uniform(grid.theta[0], grid.theta[1])
        phi = rng.uniform(grid.phi[0], grid.phi[1])
        total = rng.uniform(0.1, 1.0) * capacity
        load = fill_in_order(DATA.tanks, DATA.stages(), total, RHO)
        masses = [load[t.name] for t in TANKS]
        up = tuple(float(v) for v in up_of(theta, phi))
        table = system_properties(table_model.properties(masses, RHO, up))
        exact = system_properties(exact_model.properties(masses, RHO, up))
        assert all(math.isfinite(v) for v in table)   # max() below would pass a NaN by
        assert table.mass == exact.mass
        worst_cg = max(worst_cg, float(np.linalg.norm(np.subtract(table.cg, exact.cg))))
        scale = max(exact[4:7])
        worst_j = max(worst_j, max(abs(a - b) for a, b in zip(table[4:], exact[4:])) / scale)
    assert worst_cg < 1e-3
    assert worst_j < 0.005


def test_outside_the_tables_the_exact_computation_is_used(models):
    table_model, exact_model = models
    masses = [500.0] * len(TANKS)
    up = tuple(float(v) for v in up_of(math.radians(60.0), 0.0))
    table = table_model.properties(masses, RHO, up)
    assert table_model.outside_table
    assert table == exact_model.properties(masses, RHO, up)


def test_every_interpolation_path_gives_the_same_bits_as_one_tank_alone(models):
    """The tables are weighed three ways: all changed tanks at once (a new direction), one
    tank's 64 nodes (one tank changed), one tank's fill column blended over a direction
    seen before (steady flight). Each is the same fixed sequence of elementwise products
    and sums (tables._weighed), so a tank's value is the same bits whatever batch it is
    in or path it takes: a restored FMU state, rebuilt cold, continues bit for bit."""
    tables = cached_tables(TANKS)
    load = fill_in_order(DATA.tanks, DATA.stages(), 0.6 * sum(RHO * t.capacity for t in TANKS), RHO)
    masses = [load[t.name] for t in TANKS]
    one_tank = [0.0] * len(TANKS)
    one_tank[1] = 0.5 * RHO * TANKS[1].capacity
    steady = tuple(float(v) for v in up_of(math.radians(3.1), math.radians(0.4)))
    turned = tuple(float(v) for v in up_of(math.radians(-2.3), math.radians(-1.2)))
    model = TankMassModel(TANKS, TableModel(tables))
    for case, (loads, up) in enumerate([(masses, steady),                    # batched
                                        ([0.999 * m for m in masses], steady),  # blended columns
                                        ([0.998 * m for m in masses], steady),  # plain floats
                                        (one_tank, turned)]):                # one tank's nodes
        got = list(model.properties(loads, RHO, up))
        assert sum(p.mass for p in got) > 0.0
        for tank, mass in enumerate(loads):        # each tank alone, in a fresh model
            alone = [0.0] * len(TANKS)
            alone[tank] = mass
            want = TankMassModel(TANKS, TableModel(tables)).properties(alone, RHO, up)[tank]
            assert tuple(got[tank]) == tuple(want), (case, tank)


def test_a_batch_of_any_composition_gives_each_tank_its_own_bits():
    tables = cached_tables(TANKS)
    theta, phi = math.radians(4.3), math.radians(-0.7)
    fills = [0.9, 0.35, 0.62, 0.07, 0.5, 0.99, 0.2]
    alone = []
    for tank, fill in enumerate(fills):
        model = TableModel(tables)
        model.direction(theta, phi)
        alone.append(model.tanks([tank], [fill])[0])
    for indices in ([0, 1, 2, 3, 4, 5, 6], [6, 2], [3, 1, 5], [4, 0, 6, 1, 2]):
        model = TableModel(tables)
        model.direction(theta, phi)
        assert model.tanks(indices, [fills[i] for i in indices]) == [alone[i] for i in indices]


def test_the_stencil_worked_by_hand_at_interior_and_end_points():
    # x = 4.5: nodes 3, 4, 5, 6 (t = -1, 0, 1, 2 about node 4), weights (-1, 9, 9, -1)/16
    assert stencil(4.5, 10) == (3, (-1 / 16, 9 / 16, 9 / 16, -1 / 16))
    # on a node the weight is 1 there: x = 4 lies on node 4, the second of nodes 3..6
    assert stencil(4.0, 10) == (3, (0.0, 1.0, 0.0, 0.0))
    # x = 0.5 (first interval): nodes 0..3, t = -0.5 about node 1: (5, 15, -5, 1)/16
    assert stencil(0.5, 10) == (0, (5 / 16, 15 / 16, -5 / 16, 1 / 16))
    # x = 8.5 (last interval of nodes 0..9): nodes 6..9, t = 1.5: (1, -5, 15, 5)/16
    assert stencil(8.5, 10) == (6, (1 / 16, -5 / 16, 15 / 16, 5 / 16))


def test_the_table_model_interpolates_the_nodes_it_should():
    """A table whose every value is its node's own index (not a cubic: an offset stencil
    would still be exact for cubics): at fractional positions the interpolated value is
    the hand-weighed sum of the four nodes around the point in each coordinate."""
    grid = Grid((0.0, 10.0, 11), (-5.0, 5.0, 11), 11)
    nt, npf, nf = 11, 11, 11
    ii, jj, kk = np.meshgrid(np.arange(nt), np.arange(npf), np.arange(nf), indexing="ij")
    table = np.zeros((1, nt, npf, nf, 9), np.float32)
    table[0, ..., 0] = np.sqrt(ii + 1.0)          # distinct, non-polynomial in each axis
    table[0, ..., 1] = np.sqrt(jj + 2.0)
    table[0, ..., 2] = np.sqrt(kk + 3.0)
    model = TableModel(table, grid)
    model.direction(4.5, 0.5)                    # theta node 4.5, phi node 5.5
    fill = float(fill_of(7.5 / 10))              # fill node 7.5
    got = model.tanks([0], [fill])[0]
    w = (-1 / 16, 9 / 16, 9 / 16, -1 / 16)
    f32 = lambda v: float(np.float32(v))
    assert got[0] == pytest.approx(sum(a * f32(math.sqrt(n + 1.0)) for a, n in zip(w, range(3, 7))), rel=1e-12)
    assert got[1] == pytest.approx(sum(a * f32(math.sqrt(n + 2.0)) for a, n in zip(w, range(4, 8))), rel=1e-12)
    assert got[2] == pytest.approx(sum(a * f32(math.sqrt(n + 3.0)) for a, n in zip(w, range(6, 10))), rel=1e-9)


def test_mirrored_tanks_tables_equal_direct_ones_element_by_element():
    """The symmetry shortcut (a twin's table at -phi with y mirrored, a symmetric tank
    from its phi >= 0 half) against each tank's table computed directly, every element
    relative to its own quantity's scale in that tank (CG: the tank's size; each inertia
    element: that element's largest magnitude in the tank), not the system's."""
    from fmus.fuel.tables import _tables_by_symmetry, tank_table

    grid = Grid((math.radians(-5.0), math.radians(10.0), 3), (math.radians(-2.0), math.radians(2.0), 5), 6)
    shortcut = _tables_by_symmetry(TANKS, grid)
    for tank, table in zip(TANKS, shortcut):
        direct = tank_table(tank, grid)
        size = float(np.ptp(tank.shape.vertices, axis=0).max())
        assert np.abs(table[..., :3] - direct[..., :3]).max() <= 1e-9 * size, tank.name
        for element in range(3, 9):
            scale = max(np.abs(direct[..., element]).max(), 1e-9 * size ** 2)
            error = np.abs(table[..., element] - direct[..., element]).max()
            assert error <= 1e-7 * scale, (tank.name, element, error / scale)


def test_the_cache_key_changes_with_the_builders_source(tmp_path):
    from fmus.fuel import tables

    root = Path(tables.__file__).resolve().parent.parent
    for name in tables.BUILDER_SOURCES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes((root / name).read_bytes())
    key = tables._key(TANKS, Grid(), tmp_path)
    assert key == tables._key(TANKS, Grid())          # the copy is the source
    for name in tables.BUILDER_SOURCES:
        original = (tmp_path / name).read_bytes()
        (tmp_path / name).write_bytes(original + b"\n# changed\n")
        assert tables._key(TANKS, Grid(), tmp_path) != key, name
        (tmp_path / name).write_bytes(original)
    assert tables._key(TANKS, Grid(), tmp_path) == key


_TABLE_DIGEST = """
import hashlib, math
import numpy as np
from fmus.fuel.tables import Grid, _tables_by_symmetry
from fmus.fuel.tanks import load_fuel_data
tanks = list(load_fuel_data().tanks.values())
grid = Grid((math.radians(-5.0), math.radians(10.0), 3), (math.radians(-1.0), math.radians(1.0), 3), 5)
tables = np.stack(_tables_by_symmetry(tanks, grid))
print(hashlib.sha256(tables.tobytes()).hexdigest())
"""


def test_the_table_builder_gives_the_same_float64_bits_under_other_cpu_kernels():
    """The tables are a build product embedded in the FMU: the geometry (fmus.common.ordered
    instead of BLAS products) and the cubic of the fill search (divided differences
    instead of polyfit's LAPACK) sum in a fixed order, so even the float64 nodes, before
    the cast to float32, are the same bits with numpy's and OpenBLAS's other kernels."""
    from helpers import other_cpu_kernels, run_python_under

    here = run_python_under({}, _TABLE_DIGEST)
    for environment in other_cpu_kernels():
        assert run_python_under(environment, _TABLE_DIGEST) == here, environment


def test_ordered_dot_adds_in_index_order():
    from fmus.common.ordered import dot, norm

    a = np.array([[1e16, 1.0, -1e16], [0.1, 0.2, 0.3]])
    b = np.array([1.0, 1.0, 1.0])
    assert list(dot(a, b)) == [(1e16 + 1.0) - 1e16, (0.1 + 0.2) + 0.3]   # 0.0, 0.6000000000000001
    m = np.arange(9.0).reshape(3, 3) / 7.0
    assert dot(m, m).tolist() == [[(m[i, 0] * m[0, j] + m[i, 1] * m[1, j]) + m[i, 2] * m[2, j]
                                   for j in range(3)] for i in range(3)]
    assert dot(b, m).tolist() == [(m[0, j] + m[1, j]) + m[2, j] for j in range(3)]
    assert norm([3.0, 4.0, 12.0]) == 13.0
    with pytest.raises(ValueError, match="shapes"):
        dot(m, np.ones(2))
