"""The shipped structures: they are the airframe's aircraft; bad data is refused by name."""

from __future__ import annotations

import copy
import tomllib

import pytest

from fmus.airframe.aircraft import load_aircraft
from fmus.structure.components import (STRUCTURES, StructureDataError, available,
                                       load_structure, structure_from_dict)

AIRCRAFT_MODELS = ("wing_fuselage_5", "wing_fuselage_9", "aircraft_18")


def test_the_book_s_four_structures_are_shipped():
    assert set(available()) >= {"three_component", *AIRCRAFT_MODELS}
    counts = {name: len(load_structure(name).components) for name in available()}
    # Figures 6.2-6.5: 3 components, 5, 9, and the rigid body with 18 components
    assert counts["three_component"] == 3 and counts["wing_fuselage_5"] == 5
    assert counts["wing_fuselage_9"] == 9 and counts["aircraft_18"] == 19


@pytest.mark.parametrize("name", AIRCRAFT_MODELS)
def test_components_sum_to_the_airframe_s_empty_aircraft(name):
    empty = load_aircraft().empty()            # the Airframe's own empty_* parameters
    mp = load_structure(name).mass_properties()
    assert mp.mass == pytest.approx(empty.mass, rel=1e-12)
    assert mp.cg == pytest.approx(empty.cg, abs=1e-9)
    # one mass budget: the inertia about the CG too (the root takes the remainder; the
    # files round to 1e-10 m, so 1e-8 of the largest moment)
    scale = empty.izz
    for axis in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
        assert getattr(mp, axis) == pytest.approx(getattr(empty, axis), abs=1e-8 * scale), axis


def test_engines_and_loads_sit_where_the_airframe_puts_them():
    values = load_aircraft().values
    s = load_structure("aircraft_18")
    thrust = {l.input: l for l in s.loads if l.input.startswith("thrust")}
    assert thrust["thrust_1"].point == pytest.approx(
        [values["engine_1_x"], values["engine_1_y"], values["engine_1_z"]])
    assert thrust["thrust_1"].component == "W3" and thrust["thrust_2"].component == "W1"
    wing = {l.input: l for l in s.loads}["load_wing_stbd_fz"]
    # the lift centre (MAC station) on the elastic axis
    assert wing.point[1] == values["wing_mac_y"]
    # (the trapezoid's chord there is 5.308 m; the data file rounds the MAC to 5.31 m)
    assert wing.point[0] == pytest.approx(-values["wing_elastic_axis"] * values["wing_mac"], abs=2e-3)


def _document():
    with open(STRUCTURES / "wing_fuselage_5.toml", "rb") as f:
        return tomllib.load(f)


def test_negative_stiffness_is_refused_naming_the_component():
    document = _document()
    document["component"][1]["elastic"][0]["stiffness"] = -1.0e6
    with pytest.raises(StructureDataError, match="component 'W1'.*'bending'.*positive"):
        structure_from_dict(document)


@pytest.mark.parametrize("change", [dict(mass=-5.0), dict(mass=0.0),
                                    dict(inertia=[100.0, 10.0, 10.0]),   # 100 > 10 + 10
                                    dict(inertia=[10.0, 10.0, 10.0, 20.0, 0.0, 0.0])])
def test_mass_data_not_positive_definite_is_refused_naming_the_component(change):
    document = _document()
    document["component"][2].update(change)
    with pytest.raises(StructureDataError, match="component 'F1': mass data not positive definite"):
        structure_from_dict(document)


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["component"][1].update(parent="nowhere"), "parent 'nowhere' is not defined"),
    (lambda d: d["component"][1].update(parent=""), "exactly one root"),
    (lambda d: d["component"][2].update(name="W1"), "'W1' is defined twice"),
    (lambda d: d["component"][1]["elastic"][0].update(axis="qq"), "axis 'qq'"),
    (lambda d: d["component"][1].update(position=[1.0, float("nan"), 0.0]), "'position' must be three finite"),
    (lambda d: d["component"][1].update(elastic=[]), "at least one elastic DOF"),
    (lambda d: d["load"][0].update(component="Z9"), "load of input 'load_wing_stbd_fz'"),
    (lambda d: d.update(root_freedoms=["z", "twist"]), "root_freedoms"),
    # the root's datum and axes are the structure's: a rotation or offset there would be
    # silently ignored by the poses and couplings, so it is refused
    (lambda d: d["component"][0].update(rotations=[["z", 0.1]]), "'rigid_body'.*no position or rotations"),
    (lambda d: d["component"][0].update(position=[0.5, 0.0, 0.0]), "'rigid_body'.*no position or rotations"),
])
def test_broken_trees_are_refused_with_the_element_named(edit, message):
    document = copy.deepcopy(_document())
    edit(document)
    with pytest.raises(StructureDataError, match=message):
        structure_from_dict(document)


def test_a_missing_file_names_it():
    with pytest.raises(StructureDataError, match="no_such_structure"):
        load_structure("no_such_structure")
