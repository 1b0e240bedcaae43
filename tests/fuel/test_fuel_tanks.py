"""The tank builders against closed forms: the wing box sections are rectangles whose
width and depth vary linearly along the span (Simpson's rule is exact for the volume and
the first moments), fuselage tanks lie on the fuselage circle, boxes turn with their
rotation; placement (elementary rotations) against the Euler-axis formula."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from fmus.common.mass_properties import cuboid, transformed
from fmus.fuel import polyhedron, tetrahedra
from fmus.fuel.polyhedron import WingBox
from fmus.fuel.tanks import DATA_FILE, load_tanks

BOX = tomllib.loads(DATA_FILE.read_text())["fuel"]["wing_box"]


def wing() -> WingBox:
    return WingBox(**BOX)


def local_depth(y):
    s, cr, ct = BOX["semi_span"], BOX["root_chord"], BOX["tip_chord"]
    chord = cr + (ct - cr) * abs(y) / s
    ratio = BOX["thickness_root"] + (BOX["thickness_tip"] - BOX["thickness_root"]) * abs(y) / s
    return BOX["box_depth"] * ratio * chord


def section(y, frames):
    """Width (front minus rear spar x), centre x and depth of the wing box at station y,
    from the planform numbers of the data file, worked here from scratch; the skins are
    planes through the local depth at the tank's two frames, so the depth is linear."""
    s, cr, ct = BOX["semi_span"], BOX["root_chord"], BOX["tip_chord"]
    chord = cr + (ct - cr) * abs(y) / s
    le = BOX["root_leading_edge_x"] - math.tan(BOX["leading_edge_sweep"]) * abs(y)
    front, rear = le - BOX["front_spar"] * chord, le - BOX["rear_spar"] * chord
    a, b = frames
    depth = local_depth(a) + (local_depth(b) - local_depth(a)) * (abs(y) - a) / (b - a)
    return front - rear, 0.5 * (front + rear), depth


def simpson(f, a, b):
    return (b - a) / 6.0 * (f(a) + 4.0 * f(0.5 * (a + b)) + f(b))


def to_wing_frame(points, kink_y, dihedral, incidence):
    """Undo the incidence (about body y) and the dihedral (about x at the side of body)."""
    r_inc = polyhedron.rotation_y(incidence)
    p = points @ r_inc               # R^T applied to row vectors
    p = p - np.array([0.0, kink_y, 0.0])
    p = p @ polyhedron.rotation_x(-dihedral)
    return p + np.array([0.0, kink_y, 0.0])


@pytest.mark.parametrize("y_in, y_out", [(2.0, 9.5), (9.5, 16.0)])
def test_wing_tank_volume_and_centroid_by_simpson(y_in, y_out):
    tank = polyhedron.wing_tank("w", wing(), y_in, y_out)
    mp = tetrahedra.polyhedron(tank.vertices, tank.faces)

    frames = (y_in, y_out)

    def area(y):
        width, _, depth = section(y, frames)
        return width * depth

    # width and depth are linear in y: area quadratic, y * area and x_c * area cubic
    volume = simpson(area, y_in, y_out)
    y_bar = simpson(lambda y: y * area(y), y_in, y_out) / volume
    x_bar = simpson(lambda y: section(y, frames)[1] * area(y), y_in, y_out) / volume
    # the vertical side-of-body face of T2 instead of the turned one swaps two opposite
    # wedges of equal volume to first order (the section is symmetric about the chord)
    assert mp.mass == pytest.approx(volume, rel=1e-12 if y_in > BOX["side_of_body"] else 1e-4)
    # the CG taken back to the flat wing frame (the T2 inboard face stays vertical, which
    # leaves a wedge sliver; the outer tank is fully rotated)
    cg = to_wing_frame(np.array([mp.cg]), BOX["side_of_body"], BOX["dihedral"], BOX["incidence"])[0]
    if y_in > BOX["side_of_body"]:
        assert cg == pytest.approx((x_bar, y_bar, 0.0), abs=1e-9)
    else:
        assert cg == pytest.approx((x_bar, y_bar, 0.0), abs=5e-3)


def test_the_outer_tank_vertices_are_the_rotated_box_corners():
    tank = polyhedron.wing_tank("w", wing(), 9.5, 16.0)
    flat = to_wing_frame(tank.vertices, BOX["side_of_body"], BOX["dihedral"], BOX["incidence"])
    corners = set()
    for y in (9.5, 16.0):
        width, centre, depth = section(y, (9.5, 16.0))
        for x in (centre - 0.5 * width, centre + 0.5 * width):
            for z in (-0.5 * depth, 0.5 * depth):
                corners.add((round(x, 9), round(y, 9), round(z, 9)))
    assert {tuple(np.round(v, 9)) for v in flat} == corners


def test_port_tanks_are_the_mirror_images():
    right = polyhedron.wing_tank("r", wing(), 2.0, 9.5)
    left = polyhedron.wing_tank("l", wing(), -2.0, -9.5)
    mirrored = {tuple(np.round(v * (1, -1, 1), 9)) for v in right.vertices}
    assert {tuple(np.round(v, 9)) for v in left.vertices} == mirrored


def test_centre_tank_volume_by_simpson_and_its_straight_rear_wall():
    tank = polyhedron.centre_wing_tank("c", wing())
    frames = (0.0, BOX["side_of_body"])
    rear = section(0.0, frames)[1] - 0.5 * section(0.0, frames)[0]

    def area(y):
        width, centre, depth = section(y, frames)
        return (centre + 0.5 * width - rear) * depth

    volume = 2.0 * simpson(area, 0.0, BOX["side_of_body"])
    mp = tetrahedra.polyhedron(tank.vertices, tank.faces)
    assert mp.mass == pytest.approx(volume, rel=1e-12)
    flat = tank.vertices @ polyhedron.rotation_y(BOX["incidence"])   # undo the incidence
    assert flat[:, 0].min() == pytest.approx(rear, abs=1e-12)
    assert np.abs(flat[:, 1]).max() == pytest.approx(BOX["side_of_body"], abs=1e-12)
    assert mp.y == pytest.approx(0.0, abs=1e-12)


def test_fuselage_tank_lies_on_the_circle_below_its_ceiling():
    tank = polyhedron.fuselage_tank("f", 8.0, 6.0, -0.9, 2.0, 0.4639)
    v = tank.vertices
    assert set(np.round(v[:, 0], 12)) == {6.0, 8.0}
    radius = np.hypot(v[:, 1], v[:, 2] + 0.9)
    on_ceiling = np.isclose(v[:, 2], 0.4639, atol=1e-12)
    # the vertices off the ceiling are the 24-gon's, on the circle
    assert np.allclose(radius[~on_ceiling], 2.0, atol=1e-12)
    assert np.all(radius[on_ceiling] <= 2.0 + 1e-12)
    assert v[:, 2].max() == pytest.approx(-0.9 + 2.0, abs=1e-12)    # a vertex at the bottom
    # the circle's segment below the ceiling bounds the polygon's from above
    h = -0.9 + 2.0 - 0.4639
    segment = 4.0 * math.acos((2.0 - h) / 2.0) - (2.0 - h) * math.sqrt(4.0 * h - h * h)
    volume = tetrahedra.polyhedron(tank.vertices, tank.faces).mass
    assert 0.97 * 2.0 * segment < volume < 2.0 * segment


def test_a_turned_box_has_the_turned_inertia():
    rotation = polyhedron.orientation(0.3, -0.2, 0.5)
    tank = polyhedron.box("b", (1.0, 2.0, -0.5), (3.0, 1.0, 0.4), rotation)
    mp = tetrahedra.polyhedron(tank.vertices, tank.faces, density=2.0)
    flat = cuboid(2.4, 0.0, 0.0, 0.0, 3.0, 1.0, 0.4)
    expected = transformed(flat, rotation.tolist(), (1.0, 2.0, -0.5))
    np.testing.assert_allclose([float(v) for v in mp], list(expected), rtol=1e-12, atol=1e-12)


def test_orientation_turns_the_x_axis_as_the_euler_angles_say():
    roll, pitch, yaw = 0.4, -0.3, 1.2
    r = polyhedron.orientation(roll, pitch, yaw)
    x_axis = r @ np.array([1.0, 0.0, 0.0])
    expected = (math.cos(yaw) * math.cos(pitch), math.sin(yaw) * math.cos(pitch), -math.sin(pitch))
    np.testing.assert_allclose(x_axis, expected, atol=1e-15)
    # the y axis after roll: its z component is cos(pitch) sin(roll)
    assert (r @ np.array([0.0, 1.0, 0.0]))[2] == pytest.approx(math.cos(pitch) * math.sin(roll))
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-15)


def test_a_moved_tank_contains_the_moved_points():
    tank = polyhedron.box("b", (0.0, 0.0, 0.0), (2.0, 1.0, 1.0))
    rotation = polyhedron.orientation(0.1, 0.2, 0.3)
    moved = tank.moved(rotation, (5.0, -1.0, 2.0))
    inside = np.array([[0.9, 0.4, 0.4], [-0.9, -0.4, 0.0]])
    outside = np.array([[1.1, 0.0, 0.0], [0.0, 0.6, 0.0], [0.0, 0.0, -0.6]])
    to_body = lambda p: p @ rotation.T + np.array([5.0, -1.0, 2.0])   # noqa: E731
    assert moved.contains(to_body(inside)).all()
    assert not moved.contains(to_body(outside)).any()
    assert moved.contains(to_body(np.array([[1.0, 0.0, 0.0]])), tolerance=1e-12).all()
    assert not tank.contains(np.array([[1.0 + 1e-9, 0.0, 0.0]])).any()
    assert moved.size == pytest.approx(np.ptp(moved.vertices, axis=0).max())
    assert len(moved.edges()) == 12


def test_the_data_tanks_are_the_builders_tanks():
    tanks = load_tanks()
    assert tanks["t3r"].capacity == pytest.approx(
        tetrahedra.polyhedron(*(lambda p: (p.vertices, p.faces))(polyhedron.wing_tank("x", wing(), 9.5, 16.0))).mass)
    assert tanks["t2l"].feeds == (1,) and tanks["t1"].feeds == (1, 2)
    assert tanks["t4"].unusable == pytest.approx(0.005 * tanks["t4"].capacity)


def test_names_defaults_and_the_data_volumes():
    assert np.array_equal(polyhedron.orientation(), np.eye(3))
    b = polyhedron.box("b1", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0))
    assert b.name == "b1" and b.moved().name == "b1" and b.moved(name="b2").name == "b2"
    assert polyhedron.centre_wing_tank("c1", wing()).name == "c1"
    assert polyhedron.fuselage_tank("f1", 8.0, 6.0, -0.9, 2.0, 0.4639).name == "f1"
    tanks = load_tanks()
    # the ceilings were set for 2.5 m3 in the 24-gon (the data file's comment)
    assert tanks["t4"].capacity == pytest.approx(2.5, abs=2e-4)
    assert tanks["t5"].capacity == pytest.approx(2.5, abs=2e-4)


def test_the_fuel_capacity_of_the_data_is_the_tank_geometry_s_volume():
    # one source of truth: the geometry; the data's capacity and its stated volumes
    # (the [fuel] comment: 9.85, 12.93, 4.26, 2.50 m3) are the geometry's to 0.005 m3
    tanks = load_tanks()
    fuel = tomllib.loads(DATA_FILE.read_text())["fuel"]
    assert fuel["capacity"] == pytest.approx(sum(t.capacity for t in tanks.values()), abs=0.005)
    stated = {"t1": 9.85, "t2l": 12.93, "t2r": 12.93, "t3l": 4.26, "t3r": 4.26, "t4": 2.50,
              "t5": 2.50}
    assert {n: t.capacity for n, t in tanks.items()} == pytest.approx(stated, abs=0.005)
    assert sum(stated.values()) == pytest.approx(fuel["capacity"], abs=0.005)
