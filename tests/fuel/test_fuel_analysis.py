"""Analyses: the onion envelope of the fuel schedule (Figure 6.16) and the height/volume
curves (Figure 6.10), against sampled exact results and closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.common.mass_properties import MassProperties, add
from fmus.fuel.analysis import FuelModel, height_volume, schedule
from fmus.fuel.polyhedron import box
from fmus.fuel.tanks import Tank, load_fuel_data

ZERO_FUEL = MassProperties(75000.0, -1.33, 0.0, 0.3, 2.6e6, 4.8e6, 7.2e6, 0.0, 1.4e5, 0.0)


@pytest.fixture(scope="module")
def model():
    return FuelModel(load_fuel_data())


def test_the_onion_contains_every_sampled_attitudes_cg(model):
    rows = schedule(model, ZERO_FUEL, points=4, samples=13)
    rng = np.random.default_rng(11)
    for row in rows:
        for pitch in rng.uniform(-0.5 * math.pi, 0.5 * math.pi, 12):
            x = add(ZERO_FUEL, model.fuel(row.fuel_mass, pitch)).x
            # the envelope is each extreme refined to 1e-7 rad; 1e-6 m covers that
            assert row.cg_x_min - 1e-6 <= x <= row.cg_x_max + 1e-6
        assert row.cg_x_min <= row.cg_x <= row.cg_x_max
    # partly filled tanks move: the onion has width (a stage boundary with full tanks not)
    assert max(r.cg_x_max - r.cg_x_min for r in rows) > 0.05


def test_the_schedule_ends_at_the_zero_fuel_cg_and_full_tanks_do_not_move(model):
    rows = schedule(model, ZERO_FUEL, points=3, samples=7)
    assert rows[-1].cg_x == rows[-1].cg_x_min == rows[-1].cg_x_max == ZERO_FUEL.x
    assert rows[0].total_mass == pytest.approx(75000.0 + model.capacity)
    assert rows[0].cg_x_max - rows[0].cg_x_min < 1e-9


def test_a_box_height_is_volume_over_area_at_zero_pitch_and_tilted_ends_as_the_diagonal():
    tank = Tank("b", box("b", (0.0, 0.0, 0.0), (4.0, 2.0, 1.0)), (1,), 8.0, 0.0)
    theta = math.radians(20.0)
    curves = height_volume(tank, [0.0, theta], points=9)
    volumes, heights = curves[0.0]
    np.testing.assert_allclose(heights, volumes / 8.0, atol=1e-12)
    # tilted: the full height is the box's extent along the tilted vertical
    assert curves[theta][1][-1] == pytest.approx(4.0 * math.sin(theta) + math.cos(theta), rel=1e-9)
