"""Transformations and generalised inertia against the book's closed forms worked by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fmus.structure.components import load_structure
from fmus.structure.inertia import (component_inertia, coupling_matrices, generalised_inertia,
                                    point_transformation, stiffness)
from fmus.structure.transformations import (elementary_rotation, rotation_sequence, skew,
                                            transformation)


def test_the_planar_transformation_is_the_lever_arm_of_6_14():
    # 6.14: z1 = z0 - x theta0, theta1 = theta0; pick z0 = 0.2, theta0 = 0.01, x = 3
    t = transformation((3.0, 0.0, 0.0))
    q1 = t @ np.array([0.0, 0.0, 0.2, 0.0, 0.01, 0.0])
    assert q1[2] == pytest.approx(0.2 - 3.0 * 0.01, abs=1e-15)
    assert q1[4] == 0.01


def test_skew_matrix_is_minus_the_cross_product_of_6_19_6_21():
    r, sigma = np.array([1.5, -2.0, 0.7]), np.array([0.3, 0.1, -0.2])
    assert skew(r) @ sigma == pytest.approx(-np.cross(r, sigma), abs=1e-15)


def test_generalised_force_of_a_force_is_the_moment_r_cross_f_6_15_6_16():
    # virtual work: Q0 = T10^T Q1, so a force F at r gives the moment r x F about point 0
    r, force = np.array([2.0, 5.0, -1.0]), np.array([100.0, -30.0, 400.0])
    q0 = transformation(r).T @ np.concatenate([force, np.zeros(3)])
    assert q0[:3] == pytest.approx(force)
    assert q0[3:] == pytest.approx(np.cross(r, force))


def test_elementary_rotations_are_frame_rotations():
    # R_z(30 deg) gives the components of the body x unit vector in axes turned by 30 deg
    assert elementary_rotation("z", math.radians(30)) @ [1.0, 0, 0] == pytest.approx(
        [math.sqrt(3) / 2, -0.5, 0.0])
    assert elementary_rotation("x", 0.3) @ [0, 0, 1.0] == pytest.approx([0, math.sin(0.3), math.cos(0.3)])
    assert elementary_rotation("y", 0.3) @ [1.0, 0, 0] == pytest.approx([math.cos(0.3), 0, math.sin(0.3)])
    r = rotation_sequence([("z", 0.4), ("x", -0.1)])   # first z, then about the new x
    assert r == pytest.approx(elementary_rotation("x", -0.1) @ elementary_rotation("z", 0.4))
    with pytest.raises(ValueError, match="axis"):
        elementary_rotation("w", 0.1)


def test_rotated_transformation_has_the_form_of_6_31():
    r, rot = np.array([1.0, 2.0, 3.0]), elementary_rotation("z", 0.5)
    t = transformation(r, rot)
    assert t[:3, :3] == pytest.approx(rot) and t[3:, 3:] == pytest.approx(rot)
    assert t[:3, 3:] == pytest.approx(rot @ skew(r)) and not t[3:, :3].any()


def test_three_component_structure_matches_the_closed_form_of_6_24_to_6_29():
    s = load_structure("three_component")
    m0, j0, m1, j1, m2, j2, l = 1000.0, 500.0, 200.0, 50.0, 150.0, 40.0, 3.0
    # 6.29 worked by hand (component 1 aft, 2 forward), coordinates (z0, theta0, dth1, dth2)
    expected = np.array([
        [m0 + m1 + m2, (m1 - m2) * l, m1 * l, -m2 * l],
        [(m1 - m2) * l, j0 + j1 + j2 + (m1 + m2) * l ** 2, j1 + m1 * l ** 2, j2 + m2 * l ** 2],
        [m1 * l, j1 + m1 * l ** 2, j1 + m1 * l ** 2, 0.0],
        [-m2 * l, j2 + m2 * l ** 2, 0.0, j2 + m2 * l ** 2]])
    assert expected[0] == pytest.approx([1350.0, 150.0, 600.0, -450.0])   # by hand
    assert expected[1, 1] == pytest.approx(3740.0)
    assert generalised_inertia(s) == pytest.approx(expected, rel=1e-14, abs=1e-9)
    assert np.diag(stiffness(s)) == pytest.approx([0.0, 0.0, 2.0e5, 1.5e5])


def test_three_component_inertia_equals_the_book_s_T_and_S_form_of_6_27_to_6_29():
    # planar (z, theta): A_n = diag(m, J) at each component's point, T10, S1 as in 6.27
    m0, j0, m1, j1, m2, j2, l = 1000.0, 500.0, 200.0, 50.0, 150.0, 40.0, 3.0
    a0, a1, a2 = np.diag([m0, j0]), np.diag([m1, j1]), np.diag([m2, j2])
    t10, s1 = np.array([[1.0, l], [0.0, 1.0]]), np.array([[l], [1.0]])
    t20, s2 = np.array([[1.0, -l], [0.0, 1.0]]), np.array([[-l], [1.0]])
    book = np.block([
        [a0 + t10.T @ a1 @ t10 + t20.T @ a2 @ t20, t10.T @ a1 @ s1, t20.T @ a2 @ s2],
        [s1.T @ a1 @ t10, s1.T @ a1 @ s1, np.zeros((1, 1))],
        [s2.T @ a2 @ t20, np.zeros((1, 1)), s2.T @ a2 @ s2]])
    assert generalised_inertia(load_structure("three_component")) == pytest.approx(book, rel=1e-14)


def test_component_inertia_at_the_datum_is_the_parallel_axis_form():
    c = load_structure("three_component").component("aft")
    m = component_inertia(c)
    # mass 200 at x = -3: first moments m [c]x, J_datum = J_cg + m (|c|^2 I - c c^T)
    assert np.diag(m) == pytest.approx([200, 200, 200, 20.0, 50 + 200 * 9, 60 + 200 * 9])
    assert m[2, 4] == pytest.approx(200 * 3.0)     # heave-pitch: z = -x theta with x = -3
    assert m[1, 5] == pytest.approx(-200 * 3.0)
    assert m == pytest.approx(m.T)


def test_inertia_sparsity_follows_the_tree_as_tables_6_1_and_6_2():
    for name, stbd, port in (("wing_fuselage_5", ("W1", "F1"), ("W2", "F2")),
                             ("wing_fuselage_9", ("W1", "F1", "W2", "F2"), ("W3", "F3", "W4", "F4"))):
        s = load_structure(name)
        m = generalised_inertia(s)
        owner = np.array(s.dof_owner())
        for a in stbd:
            for b in port:   # no direct coupling between the two wings (6.41)
                block = m[np.ix_(owner == s.index(a), owner == s.index(b))]
                assert not block.any(), (name, a, b)
        block = m[np.ix_(owner == s.index("W1"), owner == s.index("F1"))]
        assert np.abs(block).max() > 0.0
    s = load_structure("wing_fuselage_9")
    owner = np.array(s.dof_owner())
    m = generalised_inertia(s)
    # Table 6.2: the inboard flap F1 and the outboard wing W2 are on different branches
    assert not m[np.ix_(owner == s.index("F1"), owner == s.index("W2"))].any()


def test_kinetic_energy_of_a_rigid_rotation_is_that_of_the_summed_mass_properties():
    # pitching the whole free aircraft at unit rate about the root datum: T = Iyy_datum / 2
    s = load_structure("aircraft_18")
    m = generalised_inertia(s)
    mp = s.mass_properties()
    rate = np.zeros(s.dof_count)
    rate[s.root_freedoms.index("pitch")] = 1.0
    iyy_datum = mp.iyy + mp.mass * (mp.x ** 2 + mp.z ** 2)
    assert rate @ m @ rate == pytest.approx(iyy_datum, rel=1e-12)


def test_point_transformation_moves_a_tip_by_the_lever_arm():
    s = load_structure("three_component")
    p = point_transformation(s, "aft", (-3.0, 0.0, 0.0))
    # z at the aft point = z0 + 3 theta0 + 3 dtheta1 (6.23)
    assert p[2] == pytest.approx([1.0, 3.0, 3.0, 0.0])
    assert len(coupling_matrices(s)) == 3
