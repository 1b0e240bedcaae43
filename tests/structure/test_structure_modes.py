"""Normal modes against Euler-Bernoulli beam theory, orthogonality, damping, truncation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from beams import beam, beta_l
from fmus.structure.components import load_structure
from fmus.structure.modes import (ModesError, damping_matrix, mode_name, normal_modes,
                                  structure_modes)

# Euler-Bernoulli first roots (Blevins, Formulas for Natural Frequency, table 8-1)
CANTILEVER_BETA_L2 = 3.5160   # (beta L)^2 = 1.87510^2
FREE_FREE_BETA_L = 4.7300


def test_cantilever_chain_converges_to_euler_bernoulli():
    print("\n   N   (beta L)^2   error")
    errors = {}
    for n in (5, 10, 20, 50):
        _, _, modes = structure_modes(beam(n, clamped=True), 0.0)
        value = beta_l(modes.omega[0]) ** 2
        errors[n] = abs(value - CANTILEVER_BETA_L2) / CANTILEVER_BETA_L2
        print(f"{n:4d}   {value:10.5f}   {100 * errors[n]:.3f} %")
    assert errors[50] < 0.002       # the 0.2 % at N = 50
    # second order in 1/N (the lumped curvature): halving d quarters the error, roughly
    assert errors[10] / errors[20] == pytest.approx(4.0, rel=0.25)
    assert errors[5] > errors[10] > errors[20] > errors[50]


def test_free_free_chain_first_elastic_frequency_converges_to_4_730():
    print("\n   N   beta L   error")
    for n in (10, 50):
        _, _, modes = structure_modes(beam(n, clamped=False), 0.0)
        assert modes.rigid_count == 2 and modes.omega[:2].tolist() == [0.0, 0.0]
        value = beta_l(modes.omega[2])
        print(f"{n:4d}   {value:.5f}   {100 * abs(value / FREE_FREE_BETA_L - 1):.3f} %")
    assert value == pytest.approx(FREE_FREE_BETA_L, rel=0.002)


@pytest.mark.parametrize("name, rigid", [("three_component", 2), ("wing_fuselage_5", 6),
                                         ("wing_fuselage_9", 6), ("aircraft_18", 6)])
def test_modes_diagonalise_inertia_and_stiffness_6_47(name, rigid):
    m, e, modes = structure_modes(load_structure(name))
    v = modes.shapes
    n = len(m)
    assert v.T @ m @ v == pytest.approx(np.eye(n), abs=1e-9)   # mass-normalised
    off = v.T @ e @ v - np.diag(np.diag(v.T @ e @ v))
    assert np.abs(off).max() < 1e-9 * np.abs(np.diag(e)).max()
    assert np.diag(v.T @ e @ v) == pytest.approx(modes.omega ** 2, rel=1e-9, abs=1e-6)
    assert modes.rigid_count == rigid and (modes.omega[:rigid] == 0).all()
    assert (modes.omega[rigid:] > 0.1).all()        # no second zero: no mechanism
    assert np.abs(e @ v[:, :rigid]).max() < 1e-6 * np.abs(e).max()   # rigid: no strain


def test_modal_damping_is_one_percent_of_critical_6_49_to_6_52():
    m, e, modes = structure_modes(load_structure("wing_fuselage_9"))
    d = modes.modal_damping
    crit = 2.0 * np.sqrt(modes.modal_mass * modes.modal_stiffness)
    assert d[6:] == pytest.approx(0.01 * crit[6:], rel=1e-12)
    assert d[6:] == pytest.approx(0.02 * modes.omega[6:], rel=1e-9)   # m_i = 1
    physical = damping_matrix(m, modes)
    assert modes.shapes.T @ physical @ modes.shapes == pytest.approx(np.diag(d), abs=1e-8)


def test_truncation_keeps_the_lowest_elastic_modes_and_refuses_too_many():
    _, _, modes = structure_modes(load_structure("aircraft_18"))
    w, v = modes.retained(5)
    assert w == pytest.approx(modes.omega[6:11]) and v.shape == (37, 5)
    with pytest.raises(ModesError, match="retained_modes = 32.*31 elastic"):
        modes.retained(32)


def test_a_mechanism_is_refused():
    m, e, _ = structure_modes(load_structure("three_component"))
    e[3, 3] = 0.0
    with pytest.raises(ModesError, match="3 zero-frequency"):
        normal_modes(m, e, 2)
    with pytest.raises(ModesError, match="damping_ratio"):
        normal_modes(m, np.diag([0, 0, 1.0, 1.0]), 2, damping_ratio=1.5)


def test_two_mass_hand_check_of_the_eigenproblem():
    # clamped 3-component variant: only the couplings move; uncoupled 1-DOF each,
    # w^2 = k / (J + m l^2): 2e5 / 1850 and 1.5e5 / 1390 (worked by hand)
    s = load_structure("three_component")
    m = np.array([[1850.0, 0.0], [0.0, 1390.0]])
    _, _, full = structure_modes(s)
    clamped = normal_modes(m, np.diag([2.0e5, 1.5e5]), 0)
    assert sorted(clamped.omega ** 2) == pytest.approx(sorted([2e5 / 1850, 1.5e5 / 1390]))
    # the free body lets the reaction move it: every elastic frequency rises (inertia relief)
    assert full.omega[2] > clamped.omega[0]


def test_aircraft_modes_sit_on_the_targets_of_generic_transport():
    import tomllib
    from fmus.airframe.aircraft import DATA_FILE
    with open(DATA_FILE, "rb") as f:
        targets = tomllib.load(f)["structure"]
    s = load_structure("aircraft_18")
    _, _, modes = structure_modes(s)
    first = {}
    for k in range(6, len(modes.omega)):
        first.setdefault(mode_name(s, modes, k), modes.frequencies_hz[k])
    print({k: round(float(v), 3) for k, v in first.items()})
    # the sizing scaled the stiffness families onto these (1 % where a family alone sets
    # the mode; torsion couples with in-plane bending through the engines: 3 %)
    assert first["symmetric wing bending"] == pytest.approx(targets["first_wing_bending_hz"], rel=0.01)
    assert first["symmetric fuselage vertical bending"] == pytest.approx(
        targets["first_fuselage_bending_hz"], rel=0.01)
    assert first["symmetric tailplane bending"] == pytest.approx(targets["first_htail_bending_hz"], rel=0.01)
    torsion = min(f for name, f in first.items() if name.endswith("wing torsion"))
    assert torsion == pytest.approx(targets["first_wing_torsion_hz"], rel=0.03)
    assert mode_name(s, modes, 6) == "symmetric wing bending"     # the lowest elastic mode
    assert mode_name(s, modes, 0) == "rigid body"
