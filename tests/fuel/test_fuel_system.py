"""Burn sequence, engine feed, balance, mass conservation and density (independent
values: hand sums, the specification ranges of the fuel grades)."""

from __future__ import annotations

import math

import pytest

from fmus.fuel import density
from fmus.fuel.system import FuelSystem, fill_in_order, level_draw
from fmus.fuel.tanks import load_fuel_data, load_tanks
from fmus.fuel.polyhedron import TankGeometryError

DATA = load_fuel_data()
RHO = 804.0


def test_level_draw_takes_the_fullest_first_down_to_a_common_level():
    # 100, 60, 30 kg; 70 kg taken: 100 -> 45 would need 55 + 15 = 70 with 60 -> 45
    assert level_draw([100.0, 60.0, 30.0], 70.0) == pytest.approx([55.0, 15.0, 0.0])
    assert level_draw([10.0, 5.0], 100.0) == [10.0, 5.0]
    assert sum(level_draw([3.3, 1.1, 7.7], 5.5)) == 5.5


def test_default_load_fills_the_outer_then_the_inner_wing():
    masses = fill_in_order(DATA.tanks, DATA.stages(), 25000.0, RHO)
    outer = RHO * DATA.tanks["t3r"].capacity
    # mirror tanks: capacities equal to rounding
    assert masses["t3l"] == pytest.approx(outer, rel=1e-12)
    assert masses["t3r"] == pytest.approx(outer, rel=1e-12)
    assert masses["t2l"] == pytest.approx(0.5 * (25000.0 - 2 * outer), rel=1e-12)
    assert masses["t2r"] == pytest.approx(0.5 * (25000.0 - 2 * outer), rel=1e-12)
    assert masses["t1"] == masses["t4"] == masses["t5"] == 0.0


def test_burn_order_is_t5_t4_t1_t2_t3():
    system = FuelSystem(DATA)
    system.fill(sum(RHO * t.capacity for t in DATA.tanks.values()), RHO)   # full
    emptied = []
    names = system.names
    for _ in range(4000):
        system.draw([5.0, 5.0])
        for i, name in enumerate(names):
            if system.usable(i) == 0.0 and name[:2] not in [e[:2] for e in emptied]:
                emptied.append(name)
        # a stage is drawn only when every earlier stage is empty of usable fuel
        if system.total <= sum(system.unusable) + 1e-6:
            break
    assert [n[:2] for n in emptied] == ["t5", "t4", "t1", "t2", "t3"]


def test_mass_is_conserved_exactly_and_supply_falls_below_one_when_dry():
    system = FuelSystem(DATA)
    system.fill(3000.0, RHO)              # all in T3L and T3R
    start = system.total
    delivered_total = 0.0
    supplies = []
    for _ in range(400):
        requests = [10.0, 8.0]
        delivered = system.draw(requests)
        delivered_total += sum(delivered)
        supplies.append(system.supply(requests, delivered))
        assert all(m >= 0.0 for m in system.masses)
    assert start - system.total == pytest.approx(delivered_total, rel=1e-12)
    assert system.burnt == pytest.approx(delivered_total, rel=1e-12)
    # the unusable fuel stays: 0.5 % of T3L and T3R at this density
    trapped = 0.005 * RHO * (DATA.tanks["t3l"].capacity + DATA.tanks["t3r"].capacity)
    assert system.total == pytest.approx(trapped, rel=1e-9)
    assert supplies[0] == [1.0, 1.0]
    assert any(0.0 < s < 1.0 for pair in supplies for s in pair)   # the last drops
    assert supplies[-1] == [0.0, 0.0]


def test_left_and_right_stay_balanced_and_crossfeed_balances_an_engine_out():
    system = FuelSystem(DATA)
    system.fill(20000.0, RHO)
    left, right = system.names.index("t2l"), system.names.index("t2r")
    for _ in range(100):
        system.draw([2.0, 2.0])
    assert system.masses[left] == pytest.approx(system.masses[right], rel=1e-12)
    for _ in range(100):        # engine 2 out, no crossfeed: engine 1 empties the port side
        system.draw([2.0, 0.0])
    assert system.masses[right] - system.masses[left] == pytest.approx(200.0, rel=1e-9)
    for _ in range(100):        # crossfeed: the starboard side is drawn down to the port level
        system.draw([2.0, 0.0], crossfeed=True)
    assert system.masses[right] == pytest.approx(system.masses[left], abs=1e-9)


def test_negative_demand_is_an_error():
    system = FuelSystem(DATA)
    system.fill(1000.0, RHO)
    with pytest.raises(ValueError, match="negative"):
        system.draw([-1.0, 0.0])


def test_overload_is_refused():
    with pytest.raises(ValueError, match="exceed the tank capacity"):
        fill_in_order(DATA.tanks, DATA.stages(), 1e6, RHO)


# ------------------------------------------------------------------ density (Figure 6.11)
@pytest.mark.parametrize("number, low, high", [
    (1, 751.0, 802.0),   # JP-4, MIL-DTL-5624
    (2, 788.0, 845.0),   # JP-5, MIL-DTL-5624
    (3, 775.0, 840.0),   # JP-8, MIL-DTL-83133
    (4, 775.0, 840.0),   # Jet A-1, ASTM D1655 / DEF STAN 91-091
    (5, 751.0, 802.0),   # Jet B, ASTM D6615
])
def test_density_at_15c_lies_in_the_specification_range(number, low, high):
    assert low <= density.density(number, 288.15) <= high


def test_density_fits_are_the_documented_lines():
    # rho_15 and slope of each grade as fmus/fuel/density.py documents them
    for number, (rho15, slope) in {1: (762.0, -0.78), 2: (818.0, -0.70), 3: (804.0, -0.72),
                                   4: (804.0, -0.72), 5: (762.0, -0.78)}.items():
        assert density.density(number, 288.15) == rho15
        assert density.density(number, 238.15) == pytest.approx(rho15 - 50.0 * slope, abs=1e-9)


def test_density_falls_with_temperature_at_the_kerosene_expansion_rate():
    # volumetric expansion of kerosene about 0.00085-0.00100 per K near 15 degC
    for number in density.GRADES:
        rho = density.density(number, 288.15)
        beta = -(density.density(number, 298.15) - rho) / (10.0 * rho)
        assert 0.00085 <= beta <= 0.00105


# ------------------------------------------------------------------ data checks
def test_wing_box_planform_matches_the_airframe_wing(tmp_path):
    import tomllib
    from fmus.fuel.tanks import DATA_FILE
    document = tomllib.loads(DATA_FILE.read_text())
    box, wing = document["fuel"]["wing_box"], document["airframe"]["wing"]
    cr, ct, s = box["root_chord"], box["tip_chord"], box["semi_span"]
    assert 2 * s == pytest.approx(wing["wing_span"]["value"])
    assert s * (cr + ct) == pytest.approx(wing["wing_area"]["value"], rel=1e-3)
    taper = ct / cr
    mac = 2 / 3 * cr * (1 + taper + taper ** 2) / (1 + taper)
    y_mac = s / 3 * (1 + 2 * taper) / (1 + taper)
    assert mac == pytest.approx(wing["wing_mac"]["value"], abs=0.01)
    assert y_mac == pytest.approx(wing["wing_mac_y"]["value"], abs=0.01)
    # MAC leading edge at x = 0, quarter-chord sweep 25 deg
    assert box["root_leading_edge_x"] - math.tan(box["leading_edge_sweep"]) * y_mac == pytest.approx(0.0, abs=0.01)
    quarter = math.atan(math.tan(box["leading_edge_sweep"]) - (cr - ct) / (4 * s))
    assert quarter == pytest.approx(wing["wing_sweep"]["value"], abs=0.002)


def _document_with(tanks_toml: str, path):
    text = (f"[fuel]\nburn_sequence = ['a']\n{tanks_toml}")
    path.write_text(text)
    return path


def test_overlapping_tanks_are_refused_naming_both(tmp_path):
    path = _document_with("[[fuel.tanks]]\nname = 'a1'\nkind = 'box'\nsize = [2, 2, 1]\nfeeds = [1]\n"
                          "[[fuel.tanks]]\nname = 'a2'\nkind = 'box'\nsize = [2, 2, 1]\n"
                          "position = [1.0, 0.0, 0.0]\nfeeds = [2]\n", tmp_path / "d.toml")
    with pytest.raises(TankGeometryError, match="tanks a1 and a2 overlap"):
        load_tanks(path)


def test_touching_tanks_pass_and_an_open_tank_is_refused_by_name(tmp_path):
    path = _document_with("[[fuel.tanks]]\nname = 'a1'\nkind = 'box'\nsize = [2, 2, 1]\nfeeds = [1]\n"
                          "[[fuel.tanks]]\nname = 'a2'\nkind = 'box'\nsize = [2, 2, 1]\n"
                          "position = [2.0, 0.0, 0.0]\nfeeds = [2]\n", tmp_path / "d.toml")
    assert set(load_tanks(path)) == {"a1", "a2"}
    path = _document_with("[[fuel.tanks]]\nname = 'leaky'\nkind = 'planes'\nfeeds = [1]\nplanes = ["
                          "[0,0,0,-1,0,0],[1,0,0,1,0,0],[0,0,0,0,-1,0],[0,1,0,0,1,0],[0,0,1,0,0,1]]\n",
                          tmp_path / "e.toml")
    with pytest.raises(TankGeometryError, match="tank leaky.*not closed"):
        load_tanks(path)


def test_the_default_tanks_touch_but_do_not_overlap():
    tanks = load_tanks()
    assert list(tanks) == ["t1", "t2l", "t2r", "t3l", "t3r", "t4", "t5"]
    # T2 starts flush at the side-of-body rib of T1: they share the plane y = 2
    assert tanks["t1"].shape.vertices[:, 1].max() == pytest.approx(2.0, abs=1e-12)
    assert tanks["t2r"].shape.vertices[:, 1].min() == pytest.approx(2.0, abs=1e-12)


def test_with_no_demand_the_supply_says_whether_an_engine_could_be_fed():
    system = FuelSystem(DATA)
    empty = {name: 0.0 for name in DATA.tanks}
    system.load({**empty, "t2l": 500.0}, RHO)        # port inner wing only
    assert system.supply([0.0, 0.0], [0.0, 0.0]) == [1.0, 0.0]
    assert system.supply([0.0, 0.0], [0.0, 0.0], crossfeed=True) == [1.0, 1.0]
    system.load({**empty, "t2l": 0.001}, RHO)        # below the unusable fuel
    assert system.supply([0.0, 0.0], [0.0, 0.0], crossfeed=True) == [0.0, 0.0]


# ------------------------------------------------------------------ feed details by hand
@pytest.mark.parametrize("usable, amount, expected", [
    ([3.0, 1.0], 0.5, [0.5, 0.0]),           # below 1 kg is drawn too
    ([3.0, 1.0], 0.0, [0.0, 0.0]),
    ([1.0, 5.0, 3.0], 3.0, [0.0, 2.5, 0.5]),  # the fullest first, whatever the order
    ([3.0, 1.0], 3.5, [2.75, 0.75]),          # down to a level below the smallest
    ([5.0, 3.0, 1.0], 7.0, [13 / 3, 7 / 3, 1 / 3]),   # three levels: 5 -> 3 -> 1 -> 2/3
])
def test_level_draw_by_hand(usable, amount, expected):
    assert level_draw(usable, amount) == pytest.approx(expected, abs=1e-15)


def test_an_engine_draws_across_a_stage_boundary_within_one_step():
    system = FuelSystem(DATA)
    empty = {name: 0.0 for name in DATA.tanks}
    # T5 holds its unusable fuel plus 10 kg: 10 kg from T5, the other 20 kg from T4
    masses = {**empty, "t5": 0.005 * RHO * DATA.tanks["t5"].capacity + 10.0, "t4": 1000.0}
    system.load(masses, RHO)
    delivered = system.draw([30.0, 0.0])
    assert delivered == pytest.approx([30.0, 0.0], rel=1e-12)
    assert system.masses[system.names.index("t4")] == pytest.approx(980.0, rel=1e-12)


def test_a_lone_starboard_engine_draws_its_own_side_first():
    system = FuelSystem(DATA)
    system.fill(20000.0, RHO)
    before = list(system.masses)
    system.draw([0.0, 2.0])
    change = [a - b for a, b in zip(before, system.masses)]
    assert change[system.names.index("t2r")] == pytest.approx(2.0, rel=1e-12)
    assert sum(change) == pytest.approx(2.0, rel=1e-12)


def test_load_takes_a_list_a_full_tank_and_refuses_an_overfull_one():
    system = FuelSystem(DATA)
    full = [RHO * t.capacity for t in system.tanks]
    system.load(full, RHO)
    assert system.masses == full
    assert system.unusable == pytest.approx([0.005 * m for m in full], rel=1e-12)
    system.burnt = 5.0
    system.load(full, RHO)
    assert system.burnt == 0.0
    with pytest.raises(ValueError, match="tank t1: .* does not fit its 7917.3 kg"):
        system.load([1.5 * full[0]] + full[1:], RHO)


def test_fill_accepts_a_rounding_excess_and_names_the_capacity_when_refusing():
    capacity = sum(RHO * t.capacity for t in DATA.tanks.values())
    fill_in_order(DATA.tanks, DATA.stages(), capacity + 1e-6, RHO)     # rounding: accepted
    with pytest.raises(ValueError, match=f"\\({capacity:.1f} kg at 804.0 kg/m3\\)"):
        fill_in_order(DATA.tanks, DATA.stages(), capacity + 1.0, RHO)


def test_a_new_system_is_empty_and_feeds_nothing():
    system = FuelSystem(DATA)
    assert system.total == 0.0 and system.burnt == 0.0
    assert system.unusable == [0.0] * 7
    assert not system.can_feed(1) and not system.can_feed(2, crossfeed=True)


def test_small_demands_are_delivered_exactly():
    system = FuelSystem(DATA)
    system.fill(25000.0, RHO)
    # 20 ms of cruise: 0.012 and 0.008 kg, drawn from tanks holding 9 t each
    assert system.draw([0.012, 0.008]) == [0.012, 0.008]
    assert system.supply([0.012, 0.008], [0.012, 0.008]) == [1.0, 1.0]


def test_two_partial_stages_in_one_step_add_up():
    system = FuelSystem(DATA)
    empty = {name: 0.0 for name in DATA.tanks}
    trapped = {n: 0.005 * RHO * DATA.tanks[n].capacity for n in ("t5", "t4")}
    system.load({**empty, "t5": trapped["t5"] + 10.0, "t4": trapped["t4"] + 5.0}, RHO)
    delivered = system.draw([30.0, 0.0])
    assert delivered[0] == pytest.approx(15.0, rel=1e-12)
    assert system.supply([30.0, 0.0], delivered) == pytest.approx([0.5, 0.0])


def test_supply_and_feed_with_less_than_a_kilogram():
    system = FuelSystem(DATA)
    empty = {name: 0.0 for name in DATA.tanks}
    system.load({**empty, "t2l": 0.005 * RHO * DATA.tanks["t2l"].capacity + 0.5}, RHO)
    assert system.can_feed(1) and not system.can_feed(2)       # no crossfeed by default
    assert system.supply([0.5, 0.0], [0.25, 0.0]) == [0.5, 0.0]


def test_engines_sharing_tanks_form_one_group():
    from fmus.fuel.system import _groups
    assert _groups([[0], [1], [0, 1], [0]]) == [[0, 1, 2, 3]]
    assert _groups([[0], [1]]) == [[0], [1]]


def test_system_properties_of_small_and_absent_fuel():
    from fmus.common.mass_properties import MassProperties
    from fmus.fuel.system import EMPTY, system_properties
    assert system_properties([]) == EMPTY
    assert system_properties([MassProperties(0.0, 5.0)] * 3) == EMPTY
    small = system_properties([MassProperties(0.5, 1.0), MassProperties(0.5, 3.0), MassProperties(0.0, 9.0)])
    assert small.mass == 1.0 and small.x == 2.0 and small.iyy == pytest.approx(1.0)   # 2 x 0.5 x 1^2
