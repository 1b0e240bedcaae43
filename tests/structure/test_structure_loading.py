"""Fuel and payload in the structure's mass matrix: the inertia coupling of an added body
against a pendulum worked by hand, the loaded aircraft's modes against the issue's numbers,
the mass the loaded structure carries and its rigid-body acceleration under the cruise
loads (the FMU recomputing its modes: test_structure_fmu.py)."""

from __future__ import annotations

import numpy as np
import pytest

from fmus.airframe.aircraft import load_aircraft
from fmus.common.mass_properties import MassProperties
from fmus.fuel.density import density
from fmus.fuel.system import fill_in_order
from fmus.fuel.tanks import load_fuel_data
from fmus.structure import fmu as structure_fmu
from fmus.structure.components import structure_from_dict
from fmus.structure.inertia import added_inertia
from fmus.structure.modal_dynamics import ModalModel

G0 = 9.80665


def _pendulum(tank=True):
    # a clamped root, an arm W on a roll spring k at its datum y = 1 m, its CG 4 m out;
    # a tank on the arm at y = 7 m (6 m out) holding fuel with inertia per kg j (about x)
    return structure_from_dict({
        "root_freedoms": [],
        "component": [
            {"name": "root", "mass": 1000.0, "inertia": [10.0, 10.0, 10.0]},
            {"name": "W", "parent": "root", "position": [0.0, 1.0, 0.0], "mass": 200.0,
             "cg": [0.0, 4.0, 0.0],
             "inertia": [50.0, 5.0, 50.0], "elastic": [{"name": "bending", "axis": "rx",
                                                        "stiffness": 4.0e6}]}],
        "tank": [{"name": "t", "component": "W", "point": [0.3, 7.0, 0.2],   # root axes
                  "inertia_per_kg": [0.25, 0.1, 0.3, 0.0, 0.0, 0.0]}] if tank else []})


def test_a_tank_s_fuel_adds_its_inertia_about_the_spring_axis_worked_by_hand():
    s = _pendulum()
    tank = s.tanks[0]
    fuel = 150.0
    body = MassProperties(fuel, *tank.point, *(fuel * np.array(tank.inertia_per_kg)))
    model = ModalModel(s, 1).remassed(added_inertia(s, "W", body))
    # omega^2 = k / J about the x axis through W's datum (parallel axes, 6.74):
    # arm 50 + 200 * 4^2, fuel 150 * 0.25 + 150 * (6^2 + 0.2^2)
    j = 50.0 + 200.0 * 16.0 + fuel * 0.25 + fuel * (36.0 + 0.04)
    assert model.omega[0] ** 2 == pytest.approx(4.0e6 / j, rel=1e-12)
    # and without the fuel the arm alone
    assert ModalModel(_pendulum(False), 1).omega[0] ** 2 == pytest.approx(4.0e6 / 3250.0, rel=1e-12)


def test_the_start_tank_masses_are_the_fuel_system_s_default_load():
    data = load_fuel_data()
    rho = density(data.fuel_type, data.reference_temperature)
    load = fill_in_order(data.tanks, data.stages(), data.default_mass, rho)
    assert structure_fmu._TANK_START == pytest.approx(load, abs=1e-9)
    assert list(structure_fmu._TANK_START) == list(data.tanks)   # the fuel system's names


def test_the_loaded_aircraft_s_modes_and_tip_deflection():
    # issue 19 (the components' budget before it matched the Airframe's inertia): 25 t of
    # fuel and 20 t of payload take wing bending from 1.80 to 1.32 Hz, wing torsion (fuel
    # frozen) from 5.89 to 3.50 Hz and the static cruise tip deflection from 0.265 to
    # 0.158 m; the one mass budget (the root's Ixx raised to the Airframe's, the fuselage
    # parts lighter) keeps those to 0.01 Hz and 4 mm and moves antisymmetric bending
    # (2.75 -> 2.21 Hz before) to 2.12 Hz empty, 1.74 Hz loaded
    from fmus.structure.modes import mode_name
    model = structure_fmu.loaded_model(18, 31, 0.01)
    names = [mode_name(model.structure, model.modes, 6 + i) for i in range(31)]
    f = dict(zip(reversed(names), reversed(model.frequencies_hz.tolist())))   # the first of each
    assert f["symmetric wing bending"] == pytest.approx(1.32, abs=0.01)
    assert f["symmetric wing torsion"] == pytest.approx(3.50, abs=0.015)
    assert f["antisymmetric wing bending"] == pytest.approx(1.742, abs=0.001)
    tip = model.output_values(model.static_state([structure_fmu._CRUISE[n]
                                                  for n in structure_fmu._INPUTS]))[0]
    assert tip == pytest.approx(0.158, abs=0.004)


def test_the_loaded_structure_weighs_the_whole_aircraft_and_cruise_lift_gives_one_g():
    model = structure_fmu.loaded_model(18, 20, 0.01)
    aircraft = load_aircraft()
    total = aircraft.empty().mass + aircraft.payload().mass + sum(structure_fmu._TANK_START.values())
    # the root's heave-heave term of M is the mass of everything the structure carries
    assert model.mass[2, 2] == pytest.approx(total, rel=1e-12)
    assert total == pytest.approx(100000.0, rel=1e-9)
    # rigid-body acceleration under the cruise loads: M_rr a = Q_r (the rigid block)
    x = np.array([structure_fmu._CRUISE[n] for n in structure_fmu._INPUTS])
    rigid = slice(0, 6)
    a = np.linalg.solve(model.mass[rigid, rigid], (model.generalised_forces @ x)[rigid])
    # 1 g up (body z down) to the cos(pitch) of the trim: -g cos(4.39 deg) = -9.778 m/s2,
    # within 0.5 % (the fuselage's own lift is not among the structure's loads)
    assert a[2] == pytest.approx(-G0 * np.cos(0.076544), rel=0.005)


def test_a_state_carried_over_keeps_the_deflections_the_new_modes_can_hold():
    model = structure_fmu.loaded_model(18, 20, 0.01)
    rng = np.random.default_rng(19)
    state = rng.normal(size=40)
    # to the same modes: unchanged (V^T M V = I)
    assert model.carried_state(state, model) == pytest.approx(state, abs=1e-9)
    # to the modes of all 31: the same physical deflections and rates exactly
    full = structure_fmu.loaded_model(18, 31, 0.01)
    carried = full.carried_state(state, model)
    assert full.physical(carried) == pytest.approx(model.physical(state), abs=1e-9)
    assert full.shapes @ carried[31:] == pytest.approx(model.shapes @ state[20:], abs=1e-9)


def test_the_book_s_three_component_illustration_carries_no_loading():
    # Figure 6.2's round numbers are not the aircraft: 20 t of payload on its 1 t body
    # would be nonsense, so it keeps its own modes
    own = structure_fmu.modal_model(3, 2, 0.01)
    loaded = structure_fmu.loaded_model(3, 2, 0.01)
    assert loaded.frequencies_hz.tolist() == own.frequencies_hz.tolist()
    assert not np.any(structure_fmu.added_mass(3))
    assert np.any(structure_fmu.added_mass(5))
