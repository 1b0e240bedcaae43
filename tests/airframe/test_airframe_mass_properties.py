"""Mass, CG and inertia combination (Eqs 6.72-6.76, 6.79) on closed-form cases."""

from __future__ import annotations

import pytest

from airframe_setup import AIRCRAFT

from fmus.common.mass_properties import MassProperties, add, combine, cuboid, point_mass, remove


def test_two_point_masses_form_a_dumbbell():
    # masses m at x = +-d: CG at 0, Iyy = Izz = 2 m d^2, Ixx = 0
    m, d = 3.0, 2.0
    total = combine([point_mass(m, d, 0.0, 0.0), point_mass(m, -d, 0.0, 0.0)])
    assert (total.mass, total.x, total.y, total.z) == (6.0, 0.0, 0.0, 0.0)
    assert (total.ixx, total.iyy, total.izz) == pytest.approx((0.0, 2 * m * d * d, 2 * m * d * d))


def test_cg_is_the_mass_weighted_mean():
    total = combine([point_mass(1.0, 0.0, 0.0, 0.0), point_mass(3.0, 4.0, -2.0, 1.0)])
    assert total.cg == pytest.approx((3.0, -1.5, 0.75))


def test_products_of_inertia_and_the_tensor_signs():
    # two unit masses at (1, 1, 0) and (-1, -1, 0): Ixy = sum m x y = 2; J_xy = -Ixy (6.79)
    total = combine([point_mass(1.0, 1.0, 1.0, 0.0), point_mass(1.0, -1.0, -1.0, 0.0)])
    assert total.ixy == pytest.approx(2.0)
    assert total.ixz == total.iyz == 0.0
    j = total.tensor()
    assert j[0][1] == j[1][0] == pytest.approx(-2.0)
    assert (j[0][0], j[1][1], j[2][2]) == pytest.approx((2.0, 2.0, 4.0))


def test_a_block_split_in_two_recombines_to_the_block():
    # a 2 x 1 x 1 m block of 12 kg: Ixx = m (1 + 1)/12 = 2, Iyy = Izz = m (4 + 1)/12 = 5;
    # its two 1 m halves at x = +-0.5 recombine to exactly that (parallel axes)
    whole = cuboid(12.0, 0.0, 0.0, 0.0, 2.0, 1.0, 1.0)
    halves = [cuboid(6.0, x, 0.0, 0.0, 1.0, 1.0, 1.0) for x in (-0.5, 0.5)]
    assert (whole.ixx, whole.iyy, whole.izz) == pytest.approx((2.0, 5.0, 5.0))
    together = combine(halves)
    assert (together.ixx, together.iyy, together.izz) == pytest.approx((2.0, 5.0, 5.0))


def test_remove_inverts_combine():
    a = MassProperties(5.0, 1.0, 2.0, 3.0, 10.0, 20.0, 30.0, 1.0, 2.0, 3.0)
    b = MassProperties(2.0, -1.0, 0.5, 0.0, 4.0, 5.0, 6.0, 0.5, -0.2, 0.1)
    back = remove(combine([a, b]), b)
    for field in ("mass", "x", "y", "z", "ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
        assert getattr(back, field) == pytest.approx(getattr(a, field), abs=1e-9), field


def test_two_body_form_equals_the_sums():
    a = MassProperties(75000.0, -1.33, 0.0, 0.3, 2.6e6, 4.8e6, 7.2e6, 0.0, 1.4e5, 0.0)
    b = MassProperties(25000.0, -1.77, 0.2, -0.6, 1.6e6, 5.9e4, 1.66e6, 10.0, 8.9e3, -3.0)
    two, many = add(a, b), combine([a, b])
    for field in MassProperties._fields:
        assert getattr(two, field) == pytest.approx(getattr(many, field), rel=1e-12, abs=1e-9), field


def test_zero_or_negative_total_mass_is_refused():
    with pytest.raises(ValueError, match="not positive"):
        combine([point_mass(1.0, 0, 0, 0), point_mass(-1.0, 0, 0, 0)])
    with pytest.raises(ValueError, match="not positive"):
        add(point_mass(1.0, 0, 0, 0), point_mass(-1.0, 0, 0, 0))


def test_empty_plus_payload_is_the_documented_zero_fuel_aircraft():
    # generic-transport.md: 75 000 kg, CG (-1.33, 0, 0.3), Ixx 2.6e6, Iyy 4.8e6, Izz 7.2e6, Ixz 1.4e5
    zfw = AIRCRAFT.zero_fuel()
    assert (zfw.mass, zfw.x, zfw.y, zfw.z) == pytest.approx((75000.0, -1.33, 0.0, 0.3))
    assert (zfw.ixx, zfw.iyy, zfw.izz, zfw.ixz) == pytest.approx((2.6e6, 4.8e6, 7.2e6, 1.4e5))


def test_default_fuel_load_is_the_fuel_systems_state_in_the_wings():
    # [fuel.default_state]: 25 000 kg against the burn order (tests/fuel checks it equals
    # FuelSystem's output): T3L + T3R full (2 x 4.264 m3 x 804 kg/m3 = 6856 kg at
    # |y| = 12.12 m), the remaining 18 144 kg in T2L and T2R (|y| about 5.2 m)
    fuel = AIRCRAFT.fuel_load()
    assert fuel.mass == pytest.approx(25000.0)
    assert fuel.y == pytest.approx(0.0, abs=1e-9)          # symmetric load
    # point-mass estimate of Ixx: 2 (9072 x 5.2^2 + 3428 x 12.12^2) = 1.50e6; the tanks'
    # own spanwise extent adds a few percent
    assert fuel.ixx == pytest.approx(1.50e6, rel=0.1)
    # between the inner and outer wing tanks' centroids (x = -0.98 and -3.97)
    assert -3.97 < fuel.x < -0.98


def test_remove_and_add_by_hand_with_offsets_in_every_axis():
    # values that are neither 0 nor +-1, so that no sign or operator can hide
    a = MassProperties(5.0, 1.5, 2.5, 3.5, 10.0, 20.0, 30.0, 1.0, 2.0, 3.0)
    b = MassProperties(2.0, -0.5, 0.75, -1.25, 4.0, 5.0, 6.0, 0.5, -0.2, 0.1)
    total = add(a, b)
    # CG: mass-weighted mean; inertia about it by the parallel axes (6.72-6.76)
    x, y, z = [(5.0 * pa + 2.0 * pb) / 7.0 for pa, pb in ((1.5, -0.5), (2.5, 0.75), (3.5, -1.25))]
    assert (total.mass, total.x, total.y, total.z) == pytest.approx((7.0, x, y, z), rel=1e-15)
    dx, dy, dz = -0.5 - 1.5, 0.75 - 2.5, -1.25 - 3.5
    reduced = 5.0 * 2.0 / 7.0
    assert total.ixx == pytest.approx(14.0 + reduced * (dy * dy + dz * dz), rel=1e-14)
    assert total.ixy == pytest.approx(1.5 + reduced * dx * dy, rel=1e-14)
    assert total.iyz == pytest.approx(3.1 + reduced * dy * dz, rel=1e-14)
    back = remove(total, b)
    for field in MassProperties._fields:
        assert getattr(back, field) == pytest.approx(getattr(a, field), rel=1e-12), field


def test_small_masses_are_masses():
    # half a kilogram is positive: combine, add and remove accept it
    small = point_mass(0.5, 0.2, 0.3, 0.4)
    assert combine([small]).mass == 0.5
    assert add(small, small).mass == 1.0
    assert remove(add(small, point_mass(0.25, 0.0, 0.0, 0.0)), point_mass(0.25, 0.0, 0.0, 0.0)).mass == \
        pytest.approx(0.5)


def test_cuboid_inertia_by_hand_and_the_tensor_of_all_products():
    block = cuboid(12.0, 0.0, 0.0, 0.0, 2.0, 3.0, 4.0)   # m (w^2 + h^2) / 12 etc.
    assert (block.ixx, block.iyy, block.izz) == pytest.approx((25.0, 20.0, 13.0), rel=1e-15)
    j = MassProperties(1.0, 0, 0, 0, 10.0, 20.0, 30.0, 1.0, 2.0, 3.0).tensor()
    assert j == [[10.0, -1.0, -2.0], [-1.0, 20.0, -3.0], [-2.0, -3.0, 30.0]]   # 6.79


def test_removing_everything_is_refused_with_the_reason():
    whole = point_mass(2.0, 0.1, 0.2, 0.3)
    with pytest.raises(ValueError, match="remaining mass 0 kg is not positive"):
        remove(whole, whole)
