"""FuelSystem.fmu through fmpy: the start state shared with the Airframe, exact mass
conservation over a run, starvation, bad input, free fall, precomputed against exact."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from helpers import new_instance, refused_at_set

from fmus.fuel.default_state import FIELDS, fuel_state
from fmus.fuel.tanks import DATA_FILE, read_document

H = 0.02
MASS_PORTS = ("fuel_mass", "fuel_cg_x", "fuel_cg_y", "fuel_cg_z", "fuel_ixx", "fuel_iyy",
              "fuel_izz", "fuel_ixy", "fuel_ixz", "fuel_iyz")


def started(built, booleans=None, **values):
    instance = new_instance(built("FuelSystem"), "fuel")
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    for name, value in (booleans or {}).items():
        instance.slave.setBoolean(instance.vr(name), [value])
    if values:
        instance.set(**values)
    instance.slave.exitInitializationMode()
    return instance


def steps(instance, count, start=0.0, inputs=None):
    t = start
    for _ in range(count):
        if inputs:
            instance.set(**inputs)
        instance.slave.doStep(t, H)
        t += H
    return t


def test_start_outputs_are_the_airframes_fuel_start_values(built):
    fuel = started(built)
    outputs = fuel.get(*MASS_PORTS)
    fuel.free()
    airframe = new_instance(built("Airframe"), "af")
    starts = [float(airframe.variables[name].start) for name in MASS_PORTS]
    airframe.free()
    state = read_document(DATA_FILE)["fuel"]["default_state"]
    scale = max(outputs[4:7])
    for name, out, start, field in zip(MASS_PORTS, outputs, starts, FIELDS):
        # the generated data holds the exact state (rounding residue of the symmetric load
        # written as 0): equal to 1e-12 of each quantity's scale
        tolerance = 1e-12 * (scale if name.startswith("fuel_i") else 25000.0 if name == "fuel_mass" else 1.0)
        assert out == pytest.approx(start, abs=tolerance), name
        assert state[field] == pytest.approx(out, abs=tolerance), name


def test_the_default_state_in_the_data_is_the_fuel_models_output():
    state = read_document(DATA_FILE)["fuel"]["default_state"]
    computed = fuel_state()
    scale = max(computed[4:7])
    for field, value in zip(FIELDS, computed):
        limit = 1e-12 * (scale if field.startswith("i") else 1.0 if field.startswith("cg") else 25000.0)
        assert state[field] == pytest.approx(float(value), abs=limit), field


def test_fuel_burnt_is_the_integral_of_the_delivered_flow_exactly(built):
    instance = started(built, fuel_demand_1=0.6, fuel_demand_2=0.4)
    m0, = instance.get("fuel_mass")
    delivered = 0.0
    t = 0.0
    for _ in range(500):
        instance.slave.doStep(t, H)
        t += H
        s1, s2 = instance.get("fuel_supply_1", "fuel_supply_2")
        delivered += (0.6 * s1 + 0.4 * s2) * H
    mass, burnt = instance.get("fuel_mass", "fuel_burnt")
    tanks = instance.get(*[f"tank_{n}_mass" for n in ("t1", "t2l", "t2r", "t3l", "t3r", "t4", "t5")])
    instance.free()
    assert burnt == pytest.approx(10.0, rel=1e-12)        # 500 x 0.02 s x 1.0 kg/s, all supplied
    assert m0 - mass == pytest.approx(burnt, rel=1e-10)    # rounding of 25 t in 500 steps
    assert delivered == pytest.approx(burnt, rel=1e-12)
    assert sum(tanks) == pytest.approx(mass, rel=1e-14)


def test_demand_beyond_the_tanks_starves_the_engines_never_negative_fuel(built):
    instance = started(built, initial_fuel_mass=100.0, fuel_demand_1=3.0, fuel_demand_2=3.0)
    supplies, masses = [], []
    t = 0.0
    for _ in range(1500):
        instance.slave.doStep(t, H)
        t += H
        supplies.append(instance.get("fuel_supply_1", "fuel_supply_2"))
        masses.append(instance.get("fuel_mass")[0])
    instance.free()
    supplies = np.array(supplies)
    assert np.all(np.array(masses) >= 0.0)
    assert supplies[0].tolist() == [1.0, 1.0]
    assert np.any((supplies > 0.0) & (supplies < 1.0))
    assert supplies[-1].tolist() == [0.0, 0.0]
    # what is left is the unusable fuel only (0.5 % of the tanks the 100 kg went to)
    assert 0.0 < masses[-1] < 100.0


def test_a_negative_demand_is_refused_naming_the_port(built):
    instance = started(built)
    errors = refused_at_set(instance, fuel_demand_1=-0.1)
    instance.slave.doStep(0.0, H)     # the refused value was not stored
    instance.free()
    assert any("fuel_demand_1" in e for e in errors), errors


def test_nan_specific_force_is_refused_naming_the_port(built):
    instance = started(built)
    errors = refused_at_set(instance, accel_z=float("nan"))
    instance.slave.doStep(0.0, H)     # the refused value was not stored
    instance.free()
    assert any("accel_z" in e for e in errors), errors


def test_free_fall_keeps_the_last_fuel_plane_and_warns_once(built):
    instance = started(built, fuel_demand_1=0.0, fuel_demand_2=0.0)
    steps(instance, 2)
    before = instance.get(*MASS_PORTS)
    t = steps(instance, 5, 2 * H, dict(accel_x=0.0, accel_y=0.0, accel_z=0.0))
    during = instance.get(*MASS_PORTS)
    warnings = [m.text for m in instance.messages if m.status == 1 and "free fall" in m.text]
    steps(instance, 2, t, dict(accel_x=0.0, accel_y=0.0, accel_z=-9.80665))
    level = instance.get("fuel_cg_x")[0]
    instance.free()
    assert during == pytest.approx(before, rel=1e-14, abs=1e-12)
    assert len(warnings) == 1
    assert level != pytest.approx(before[1], abs=1e-4)      # level flight: a new plane


def test_pitching_up_moves_the_fuel_aft(built):
    instance = started(built, fuel_demand_1=0.0, fuel_demand_2=0.0)
    g = 9.80665
    x0, = instance.get("fuel_cg_x")
    steps(instance, 1, 0.0, dict(accel_x=g * math.sin(0.3), accel_z=-g * math.cos(0.3)))
    x1, = instance.get("fuel_cg_x")
    instance.free()
    assert x1 < x0 - 0.01


@pytest.mark.parametrize("pitch, roll", [(0.07662, 0.0), (0.25, 0.0), (-0.2, 0.03), (0.4, 0.0)])
def test_precomputed_outputs_against_the_exact_ones(built, pitch, roll):
    # pitch 0.4 rad lies outside the tables: the exact fallback gives equality
    g = 9.80665
    force = dict(accel_x=g * math.sin(pitch), accel_y=-g * math.cos(pitch) * math.sin(roll),
                 accel_z=-g * math.cos(pitch) * math.cos(roll))
    results = []
    for precomputed in (True, False):
        instance = started(built, {"precomputed": precomputed}, initial_fuel_mass=30000.0)
        steps(instance, 3, 0.0, force)
        results.append(instance.get(*MASS_PORTS))
        instance.free()
    table, exact = results
    assert table[0] == exact[0]                      # the mass is exact in both modes
    # the documented accuracy of the tables: CG within 1 mm, inertia within 0.5 %
    assert np.linalg.norm(np.subtract(table[1:4], exact[1:4])) < 1e-3
    scale = max(exact[4:7])
    assert np.max(np.abs(np.subtract(table[4:], exact[4:]))) < 0.005 * scale


def test_consistency_specific_force_starts_at_the_airframes_default_trim(built):
    # consistency (not validation): the FuelSystem's accel start values are the specific
    # force the Airframe outputs trimmed at the default condition with the default fuel;
    # default_pitch in the data is that trim's pitch to 1e-6 rad (g x 1e-6 = 1e-5 m/s2)
    airframe = new_instance(built("Airframe"), "af")
    airframe.initialize()
    trimmed = airframe.get("accel_x", "accel_y", "accel_z")
    airframe.free()
    fuel = new_instance(built("FuelSystem"), "fuel")
    starts = [float(fuel.variables[n].start) for n in ("accel_x", "accel_y", "accel_z")]
    fuel.free()
    assert starts == pytest.approx(trimmed, abs=1e-5)


def test_a_shut_feed_valve_passes_no_flow_while_the_demand_is_held(built):
    instance = started(built)
    start = instance.get("fuel_mass")[0]
    steps(instance, 5, inputs={"fuel_demand_1": 1.0, "fuel_demand_2": 1.0, "feed_valve_1": 0.0})
    supply_1, supply_2, mass, burnt = instance.get("fuel_supply_1", "fuel_supply_2", "fuel_mass",
                                                    "fuel_burnt")
    assert (supply_1, supply_2) == (0.0, 1.0)
    # engine 1's held demand does not pass its shut valve: only engine 2's 1 kg/s leaves
    assert burnt == pytest.approx(5 * H * 1.0, rel=1e-12)
    assert start - mass == pytest.approx(burnt, rel=1e-9)
    steps(instance, 1, start=5 * H, inputs={"feed_valve_1": 1.0})
    assert instance.get("fuel_supply_1")[0] == 1.0          # open again: it can relight
    assert instance.get("fuel_burnt")[0] == pytest.approx(burnt + H * 2.0, rel=1e-12)
    instance.free()


@pytest.mark.parametrize("precomputed", [True, False])
def test_a_specific_force_beyond_the_squares_range_keeps_its_direction(built, precomputed):
    # |f| = 1.3e154 overflows f.f; the fuel plane depends on the direction only
    pitch, g = 0.2, 9.80665
    results = []
    for scale in (1.0, 1e160):
        instance = started(built, {"precomputed": precomputed}, fuel_demand_1=0.0,
                           fuel_demand_2=0.0)
        steps(instance, 1, 0.0, dict(accel_x=scale * g * math.sin(pitch),
                                     accel_z=-scale * g * math.cos(pitch)))
        results.append(instance.get(*MASS_PORTS))
        instance.free()
    assert results[1] == pytest.approx(results[0], rel=1e-12, abs=1e-9)


def test_fuel_expanded_beyond_the_tanks_is_vented_and_the_volume_stays_within_them(built):
    # full at 15 degC (39 584 kg of Jet A-1, 804 kg/m3) heated to 90 degC: 750 kg/m3 by
    # the density line (804 - 0.72 x 75); mass/density would be 52.78 m3 of 49.23 m3 tanks
    capacity = 49.23416924067473          # the tanks' geometry (test_fuel_tanks)
    instance = started(built, initial_fuel_mass=39584.0, fuel_demand_1=0.0, fuel_demand_2=0.0)
    steps(instance, 2, inputs={"fuel_temperature": 363.15})
    mass, volume, rho, vented = instance.get("fuel_mass", "fuel_volume", "fuel_density",
                                             "fuel_vented")
    warnings = [m.text for m in instance.messages if m.status == 1 and "vented" in m.text]
    instance.free()
    assert rho == pytest.approx(804.0 - 0.72 * 75.0, rel=1e-12)
    assert volume == pytest.approx(capacity, rel=1e-9)          # the tanks full, no more
    assert mass == pytest.approx(rho * capacity, rel=1e-9)
    assert mass + vented == pytest.approx(39584.0, rel=1e-12)   # vented, not lost
    assert vented == pytest.approx(39584.0 - 750.0 * capacity, rel=1e-9)
    assert len(warnings) == 7                                   # once per tank (all full)
