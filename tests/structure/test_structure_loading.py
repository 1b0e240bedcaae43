"""Fuel and payload in the structure's mass matrix: the inertia coupling of an added body
against a pendulum worked by hand, the loaded aircraft's modes against the issue's numbers,
one mass budget with the Airframe, the rigid-body acceleration under the cruise loads, and
the FMU recomputing its modes as the tanks' contents change."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import new_instance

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
    # a clamped root, an arm W on a roll spring k at the root datum, its CG at y = L;
    # a tank on the arm at y = a holding fuel with inertia per kg j (about x)
    return structure_from_dict({
        "root_freedoms": [],
        "component": [
            {"name": "root", "mass": 1000.0, "inertia": [10.0, 10.0, 10.0]},
            {"name": "W", "parent": "root", "mass": 200.0, "cg": [0.0, 4.0, 0.0],
             "inertia": [50.0, 5.0, 50.0], "elastic": [{"name": "bending", "axis": "rx",
                                                        "stiffness": 4.0e6}]}],
        "tank": [{"name": "t", "component": "W", "point": [0.3, 6.0, 0.2],
                  "inertia_per_kg": [0.25, 0.1, 0.3, 0.0, 0.0, 0.0]}] if tank else []})


def test_a_tank_s_fuel_adds_its_inertia_about_the_spring_axis_worked_by_hand():
    s = _pendulum()
    tank = s.tanks[0]
    fuel = 150.0
    body = MassProperties(fuel, *tank.point, *(fuel * np.array(tank.inertia_per_kg)))
    model = ModalModel(s, 1).remassed(added_inertia(s, "W", body))
    # omega^2 = k / J about the x axis through the root datum (parallel axes, 6.74):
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


def _started(built, **reals):
    instance = new_instance(built("Structure"), "structure")
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    if reals:
        instance.set(**reals)
    instance.slave.exitInitializationMode()
    return instance


def test_the_fmu_recomputes_its_modes_when_the_fuel_has_changed_beyond_the_threshold(built):
    frequencies = [f"mode_frequency_{k}" for k in range(1, 21)]
    start = dict(structure_fmu._TANK_START)
    instance = _started(built)
    assert instance.get(*frequencies) == pytest.approx(
        structure_fmu.loaded_model(18, 20, 0.01).frequencies_hz.tolist(), rel=1e-12)
    first = instance.get(*frequencies)
    # 200 kg burnt from the outer tanks: within the 250 kg threshold, modes kept
    instance.set(tank_t3l_mass=start["t3l"] - 100.0, tank_t3r_mass=start["t3r"] - 100.0)
    instance.slave.doStep(0.0, 0.02)
    assert instance.get(*frequencies) == first
    before = instance.get("wing_tip_deflection_stbd")[0]
    # 300 kg: recomputed for the masses the step saw
    masses = {**start, "t3l": start["t3l"] - 150.0, "t3r": start["t3r"] - 150.0}
    instance.set(tank_t3l_mass=masses["t3l"], tank_t3r_mass=masses["t3r"])
    instance.slave.doStep(0.02, 0.02)
    expected = structure_fmu.loaded_model(18, 20, 0.01, masses=tuple(masses.values()))
    assert instance.get(*frequencies) == pytest.approx(expected.frequencies_hz.tolist(), rel=1e-12)
    assert instance.get(*frequencies)[0] > first[0]        # lighter wing, higher bending
    # the deflection is carried over to the new modes (u = V^T M dq) and stepped on
    old = structure_fmu.loaded_model(18, 20, 0.01)
    x = [structure_fmu._CRUISE[n] for n in structure_fmu._INPUTS]
    carried = expected.carried_state(old.static_state(x), old)
    stepped = expected.step(carried, x, 0.02)
    assert instance.get("wing_tip_deflection_stbd")[0] == pytest.approx(
        expected.output_values(stepped)[0], rel=1e-9)
    # no jump: the carried tip deflection is the old one to 0.5 % (the rest: the mean axes,
    # which the outputs are relative to, move with the 300 kg)
    assert expected.output_values(carried)[0] == pytest.approx(before, rel=5e-3)
    instance.free()


def test_the_payload_parameters_enter_the_modes(built):
    empty = _started(built, payload_mass=0.0, **{f"tank_{n}_mass": 0.0
                                                 for n in structure_fmu._TANK_START})
    assert empty.get("mode_frequency_1")[0] == pytest.approx(1.800, abs=0.001)   # the empty aircraft's
    empty.free()
