"""The precomputed mode against the exact computation (the tables' stated accuracy):
fuel CG within 1 mm and inertia within 0.5 % over the tables' range of specific-force
directions, at random loads."""

from __future__ import annotations

import math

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
