"""Details the main tests leave open: rotations, data defaults and refusals, mass
properties against the project's common module, generalised-force resultants, naming."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from fmus.common.mass_properties import MassProperties, combine, transformed
from fmus.structure.components import StructureDataError, load_structure, structure_from_dict
from fmus.structure.inertia import component_inertia, point_transformation
from fmus.structure.modal_dynamics import ModalModel
from fmus.structure.modes import (ModesError, mode_name, normal_modes, strain_energy_shares,
                                  structure_modes, symmetry)
from fmus.structure.transformations import elementary_rotation, skew

ROOT = dict(name="root", mass=10.0, inertia=[1.0, 1.0, 1.0])


def arm(**extra):
    return dict(dict(name="arm", parent="root", mass=2.0, inertia=[1.0, 2.0, 2.5],
                     elastic=[dict(name="flap", axis="rx", stiffness=100.0)]), **extra)


@pytest.mark.parametrize("axis", "xyz")
def test_elementary_rotations_are_proper_rotations_turning_the_frame(axis):
    angle = 0.3
    r = elementary_rotation(axis, angle)
    assert r @ r.T == pytest.approx(np.eye(3), abs=1e-15)
    assert np.linalg.det(r) == pytest.approx(1.0)
    # a frame rotation about an axis leaves that axis and turns the next one back:
    # v_new = R v; the axis after ``axis`` (cyclic) gets -sin on the one after that
    i = "xyz".index(axis)
    j, k = (i + 1) % 3, (i + 2) % 3
    e = np.eye(3)
    assert r @ e[i] == pytest.approx(e[i])
    assert r @ e[j] == pytest.approx(math.cos(angle) * e[j] - math.sin(angle) * e[k])
    assert r @ e[k] == pytest.approx(math.sin(angle) * e[j] + math.cos(angle) * e[k])


def test_skew_matrix_entries():
    assert skew((1.0, 2.0, 3.0)) == pytest.approx(np.array([[0, 3, -2], [-3, 0, 1], [2, -1, 0.0]]))


def test_mass_properties_of_a_turned_component_with_products_agree_with_common():
    rotations = [["z", 0.4], ["x", -0.1]]
    inertia = [30.0, 40.0, 50.0, 3.0, -2.0, 1.5]
    s = structure_from_dict(dict(root_freedoms=["z"], component=[
        ROOT, arm(position=[1.0, 2.0, 0.5], rotations=rotations, cg=[0.2, 1.5, -0.1],
                  inertia=inertia)]))
    rot = s.poses()[1][1]
    local = MassProperties(2.0, 0.2, 1.5, -0.1, *inertia)
    expected = combine([MassProperties(10.0, 0, 0, 0, 1.0, 1.0, 1.0),
                        transformed(local, rot.T.tolist(), (1.0, 2.0, 0.5))])
    assert tuple(s.mass_properties()) == pytest.approx(tuple(expected), rel=1e-12, abs=1e-12)
    # the 6x6 inertia at the datum keeps the tensor of 6.79 about the CG offset
    j = s.component("arm").inertia_tensor()
    assert j == pytest.approx(np.array([[30, -3, 2], [-3, 40, -1.5], [2, -1.5, 50.0]]))
    m = component_inertia(s.component("arm"))
    c = np.array([0.2, 1.5, -0.1])
    assert m[3:, 3:] == pytest.approx(j + 2.0 * (c @ c * np.eye(3) - np.outer(c, c)))


def test_defaults_of_the_data_format():
    s = structure_from_dict(dict(component=[ROOT, arm()]), "somewhere/my_beam.toml")
    assert s.name == "my_beam" and s.description == "" and s.source == "somewhere/my_beam.toml"
    assert s.root_freedoms == ("x", "y", "z", "roll", "pitch", "yaw")   # all six by default
    c = s.component("arm")
    assert c.position == (0.0, 0.0, 0.0) and c.cg == (0.0, 0.0, 0.0) and c.rotations == ()
    assert c.label == "arm" and c.group == "arm" and c.inertia[3:] == (0.0, 0.0, 0.0)
    assert s.dof_names() == ["root.x", "root.y", "root.z", "root.roll", "root.pitch",
                             "root.yaw", "arm.flap"]
    named = structure_from_dict(dict(name="n", description="d", component=[
        ROOT, arm(label="ARM", group="wing")]))
    assert (named.name, named.description) == ("n", "d")
    assert (named.component("arm").label, named.component("arm").group) == ("ARM", "wing")
    nameless = arm(elastic=[dict(axis="ry", stiffness=1.0)])
    del nameless["name"]
    with pytest.raises(StructureDataError, match="^a component has no name$"):
        structure_from_dict(dict(component=[ROOT, nameless]))
    unnamed = structure_from_dict(dict(component=[ROOT, arm(elastic=[dict(axis="ry", stiffness=1.0)],
                                                            rotations=[["y", 0.1]])]))
    assert unnamed.name == "" and unnamed.component("arm").elastic[0].name == "ry"
    assert unnamed.component("arm").rotations == (("y", 0.1),)
    shipped = load_structure("three_component")
    assert shipped.source.endswith("three_component.toml") and shipped.name == "three_component"
    assert shipped.dof_names()[0] == "body.z"


def test_components_keep_file_order_with_parents_first():
    s = structure_from_dict(dict(component=[ROOT, arm(name="tip", parent="mid"), arm(name="mid"),
                                            arm(name="other")]))
    assert [c.name for c in s.components] == ["root", "mid", "other", "tip"]
    assert s.ancestors(3) == [3, 1, 0]
    with pytest.raises(StructureDataError, match=r"\['a', 'b'\] do not hang from the root"):
        structure_from_dict(dict(component=[ROOT, arm(name="a", parent="b"),
                                            arm(name="b", parent="a")]))
    with pytest.raises(StructureDataError, match="component 'root': the root body is rigid; it has no elastic DOFs$"):
        structure_from_dict(dict(component=[dict(ROOT, elastic=arm()["elastic"])]))
    with pytest.raises(StructureDataError, match="exactly one root"):
        structure_from_dict({})


@pytest.mark.parametrize("edit, message", [
    (dict(name=""), "^a component has no name$"),
    (dict(inertia=None), r"'inertia' must be \[ixx, iyy, izz\] or \[ixx, iyy, izz, ixy, ixz, iyz\], finite, kg.m2$"),
    (dict(position=[0.0, 1.0]), "^component 'arm': 'position' must be three finite numbers"),
    (dict(mass="heavy"), "component 'arm': 'mass' must be a number"),
    (dict(mass=float("inf")), "component 'arm': 'mass' must be finite"),
    (dict(inertia=[1.0, 2.0]), r"component 'arm': 'inertia' must be \[ixx, iyy, izz\]"),
    (dict(inertia=[1.0, 2.0, 2.5, 0.0, 0.0, float("nan")]), "'inertia' must be"),
    (dict(inertia=[1.0, 2.0, "x"]), "'inertia' must be"),
    (dict(rotations=[["w", 0.1]]), r"rotation \['w', 0.1\] must be"),
    (dict(rotations=[["x", "a"]]), "rotation"),
    (dict(rotations=[["x", float("nan")]]), "rotation"),
    (dict(rotations=[["x"]]), "rotation"),
    (dict(elastic=[dict(name="flap", axis="rx", stiffness=0.0)]), "'flap' has stiffness 0"),
    (dict(elastic=[dict(name="flap", axis="rx")]), "elastic DOF 'flap': 'stiffness' is missing"),
    (dict(elastic=[dict(axis="rx", stiffness=1.0), dict(axis="rx", stiffness=1.0)]), "share an axis"),
    (dict(elastic=[]), r"at least one elastic DOF \(else it belongs to its parent\)"),
    (dict(cg=[0.0, 1.0]), "component 'arm': 'cg' must be three finite numbers"),
    (dict(inertia=[0.0, 5.0, 5.0]), "mass data not positive definite"),
    (dict(inertia=[12.1, 5.0, 7.0]), "principal moments positive and obeying the triangle inequalities$"),
])
def test_component_data_refused_with_its_name(edit, message):
    component = arm(**edit)
    if component.get("inertia", 0) is None:
        del component["inertia"]
    with pytest.raises(StructureDataError, match=message):
        structure_from_dict(dict(component=[ROOT, component]))


def test_boundary_data_is_accepted():
    # a thin plate (Izz = Ixx + Iyy exactly) and a soft spring are real
    s = structure_from_dict(dict(component=[ROOT, arm(inertia=[12.0, 5.0, 7.0],
                                                      elastic=[dict(name="f", axis="dz", stiffness=0.5)])]))
    assert s.component("arm").elastic[0].stiffness == 0.5
    missing = arm()
    del missing["mass"]
    with pytest.raises(StructureDataError, match="component 'arm': 'mass' is missing"):
        structure_from_dict(dict(component=[ROOT, missing]))


def test_loads_and_outputs_read_their_vectors():
    document = dict(component=[ROOT, arm()],
                    load=[dict(input="push", component="arm", point=[1.0, 0, 0], moment=[0, 2.0, 0])],
                    output=[dict(name="tip", component="arm", point=[1.0, 0, 0],
                                 rotation=[0, 1.0, 0])])
    s = structure_from_dict(document)
    (load,), (out,) = s.loads, s.outputs
    assert (load.input, load.force, load.moment) == ("push", (0.0, 0.0, 0.0), (0.0, 2.0, 0.0))
    assert (out.name, out.translation, out.rotation) == ("tip", (0.0, 0.0, 0.0), (0.0, 1.0, 0.0))
    bad = copy.deepcopy(document)
    del bad["load"][0]["point"]
    with pytest.raises(StructureDataError, match="load of input 'push': 'point' is missing"):
        structure_from_dict(bad)
    bad = copy.deepcopy(document)
    bad["output"][0]["component"] = "nowhere"
    with pytest.raises(StructureDataError, match="output 'tip': component 'nowhere'"):
        structure_from_dict(bad)
    bad = copy.deepcopy(document)
    bad["output"][0]["point"] = [1.0]
    with pytest.raises(StructureDataError, match="output 'tip': 'point' must be three"):
        structure_from_dict(bad)
    for table, key in (("load", "moment"), ("output", "translation"), ("output", "rotation")):
        bad = copy.deepcopy(document)
        bad[table][0][key] = [1.0]
        where = "load of input 'push'" if table == "load" else "output 'tip'"
        with pytest.raises(StructureDataError, match=f"^{where}: '{key}' must be three"):
            structure_from_dict(bad)
    bad = copy.deepcopy(document)
    bad["load"][0]["force"] = "up"
    with pytest.raises(StructureDataError, match="load of input 'push': 'force'"):
        structure_from_dict(bad)


def test_generalised_forces_at_the_root_are_the_resultants_of_the_loads():
    # virtual work (6.16) through the whole tree: the root's generalised forces for a load
    # are its force and its moment r x F + M about the root datum, summed over its points
    s = load_structure("aircraft_18")
    inputs = ("load_htail_fz", "load_wing_stbd_my", "thrust_1", "load_fin_fy")
    model = ModalModel(s, 10, 0.01, inputs)
    for k, name in enumerate(inputs):
        force, moment = np.zeros(3), np.zeros(3)
        for load in s.loads:
            if load.input == name:
                force += load.force
                moment += np.cross(load.point, load.force) + np.asarray(load.moment)
        assert model.generalised_forces[:6, k] == pytest.approx(np.concatenate([force, moment]),
                                                                abs=1e-12)
    assert model.generalised_forces[2, 0] == pytest.approx(1.0)   # two halves of 0.5


def test_acceleration_rows_are_those_of_their_point():
    s = load_structure("aircraft_18")
    model = ModalModel(s, 12, 0.03, ("thrust_1",), ("pilot_accel_z", "no_such_output"),
                       ("pilot_accel_z", "no_such_output"))
    pilot = {o.name: o for o in s.outputs}["pilot_accel_z"]
    row = point_transformation(s, pilot.component, pilot.point)[2]     # body z
    assert model.acceleration_rows[0] == pytest.approx(row)
    assert model.output_rows[0] == pytest.approx(row)
    assert not model.acceleration_rows[1].any() and not model.output_rows[1].any()
    assert model.modes.damping_ratio == 0.03
    assert model.modes.modal_damping[6:] == pytest.approx(0.06 * model.modes.omega[6:])


def test_eigenproblem_edges():
    m = np.eye(2)
    soft = normal_modes(m, np.diag([0.0, 1e-13]), 1)           # a very soft, still elastic
    assert soft.omega2.tolist() == [0.0, pytest.approx(1e-13)] and soft.rigid_count == 1
    with pytest.raises(ModesError, match="a mechanism or an inconsistent structure$"):
        normal_modes(m, np.diag([0.0, 0.0]), 1)
    with pytest.raises(ModesError, match="damping_ratio"):
        normal_modes(m, np.diag([0.0, 1.0]), 1, damping_ratio=1.0)
    _, _, modes = structure_modes(load_structure("aircraft_18"), 0.05)
    assert (modes.omega2[:6] == 0.0).all() and modes.damping_ratio == 0.05
    w, v = modes.retained(0)
    assert w.shape == (0,) and v.shape == (37, 0)
    with pytest.raises(ModesError, match="retained_modes = -1"):
        modes.retained(-1)


def test_mode_names_from_strain_energy_and_mirror_symmetry():
    s = load_structure("aircraft_18")
    _, e, modes = structure_modes(s)
    shares = strain_energy_shares(s, modes, 6)
    energy = np.diag(e) * modes.shapes[:, 6] ** 2
    owners, names = s.dof_owner(), s.dof_names()
    wing = sum(energy[j] for j in range(6, 37) if s.components[owners[j]].group == "wing"
               and names[j].endswith(".bending"))
    assert shares[("wing", "bending")] == pytest.approx(wing / energy.sum(), rel=1e-12)
    assert sum(shares.values()) == pytest.approx(1.0)
    assert symmetry(s, modes.shapes[:, 6]) == pytest.approx(1.0, abs=1e-6)    # symmetric
    assert symmetry(s, modes.shapes[:, 7]) == pytest.approx(-1.0, abs=1e-6)   # antisymmetric
    assert mode_name(s, modes, 7) == "antisymmetric wing bending"
    three = load_structure("three_component")
    _, _, planar = structure_modes(three)
    assert symmetry(three, planar.shapes[:, 2]) == pytest.approx(1.0)  # all on the centreline
    assert mode_name(three, planar, 2) in ("symmetric side component pitch",)


def test_a_broken_file_is_refused_naming_file_and_component(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('''[[component]]
name = "root"
mass = 1.0
inertia = [1.0, 1.0, 1.0]
[[component]]
name = "wing"
parent = "root"
mass = 1.0
inertia = [1.0, 1.0, 1.0]
elastic = [{ name = "bending", axis = "rx", stiffness = -5.0 }]
''')
    with pytest.raises(StructureDataError, match="^structure file mine.toml: component 'wing'"):
        load_structure(path)
