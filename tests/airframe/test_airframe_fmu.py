"""Airframe.fmu run through fmpy: trimmed flight, elevator-pulse modes, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from airframe_setup import default_model
from helpers import new_instance
from modal_fit import era_eigenvalues, oscillatory_pairs, period_and_damping

from fmus.airframe.analysis.modes import by_name, identify_modes, linearise
from fmus.airframe.trim import trim

H = 0.02
DOF = pytest.mark.parametrize("dof", [4, 6])


def started(built, dof, **parameters):
    instance = new_instance(built("Airframe"), "airframe")
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    instance.slave.setInteger(instance.vr("equations_of_motion"), [dof])
    if parameters:
        instance.set(**parameters)
    instance.slave.exitInitializationMode()
    return instance


def fly(instance, seconds, record=(), inputs=None, start=0.0):
    """Step for ``seconds``; ``inputs(t)`` may return a dict set before each step."""
    history = []
    refs = instance.vr(*record)
    for k in range(int(round(seconds / H))):
        t = start + k * H
        if inputs:
            values = inputs(t)
            if values:
                instance.set(**values)
        instance.slave.doStep(t, H)
        history.append(instance.slave.getReal(refs))
    return np.array(history)


@DOF
def test_consistency_a_trimmed_run_of_300_s_holds_altitude_within_1_m_and_speed_within_0_1_m_s(built, dof):
    instance = started(built, dof)
    trim_thrust, = instance.get("trim_thrust")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    h0, v0 = instance.get("altitude", "true_airspeed")
    history = fly(instance, 300.0, ("altitude", "true_airspeed", "roll", "alpha"))
    instance.free()
    assert np.max(np.abs(history[:, 0] - h0)) < 1.0
    assert np.max(np.abs(history[:, 1] - v0)) < 0.1
    assert np.max(np.abs(history[:, 2])) < 1e-6      # wings stay level


@DOF
def test_consistency_a_trimmed_coordinated_turn_stays_steady_for_300_s(built, dof):
    bank = math.radians(25.0)
    instance = started(built, dof, initial_bank_angle=bank)
    trim_thrust, = instance.get("trim_thrust")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    h0, v0 = instance.get("altitude", "true_airspeed")
    history = fly(instance, 300.0, ("altitude", "true_airspeed", "track_angle", "load_factor",
                                    "roll", "pitch", "alpha"))
    instance.free()
    assert np.max(np.abs(history[:, 0] - h0)) < 1.0
    assert np.max(np.abs(history[:, 1] - v0)) < 0.1
    # the bank of the wind axes from the Euler angles and alpha (beta ~ 0):
    # mu = atan2(sin(phi) cos(theta), sin(alpha) sin(theta) + cos(alpha) cos(phi) cos(theta));
    # the 4-DOF trims mu = 25 deg, the 6-DOF phi = 25 deg
    phi, theta, alpha = history[-1, 4:]
    mu = math.atan2(math.sin(phi) * math.cos(theta),
                    math.sin(alpha) * math.sin(theta) + math.cos(alpha) * math.cos(phi) * math.cos(theta))
    if dof == 4:
        assert mu == pytest.approx(bank, rel=1e-9)
    # coordinated turn: rate g tan(mu) / V, through about 340 deg in 300 s
    turned = np.sum(np.diff(np.unwrap(history[:, 2])))
    assert turned == pytest.approx(9.80665 * math.tan(mu) / v0 * (300.0 - H), rel=1e-4)
    # normal load factor in body axes: cos(alpha) / cos(mu)
    assert history[-1, 3] == pytest.approx(math.cos(alpha) / math.cos(mu), rel=1e-4)


def test_consistency_input_start_values_are_the_trim_at_the_default_condition(built):
    instance = started(built, 6)
    thrust_1, thrust_2, trim_thrust = instance.get("thrust_1", "thrust_2", "trim_thrust")
    mass, cg_x = instance.get("total_mass", "cg_x")
    instance.free()
    # the FMU's own trim with the fuel inputs at their start values (25 t of fuel)
    assert thrust_1 + thrust_2 == pytest.approx(trim_thrust, rel=1e-12)
    assert mass == pytest.approx(100000.0, rel=1e-12)
    # generic-transport.md: "drag about 58 kN in total at 100 t" at 11 km, Mach 0.78
    assert trim_thrust == pytest.approx(58000.0, rel=0.05)
    assert -2.0178 < cg_x < -0.6372
    # compressible CAS at Mach 0.78, 11 000 m (worked by hand in test_airframe_isa)
    instance = started(built, 4)
    cas, mach = instance.get("calibrated_airspeed", "mach")
    instance.free()
    # (TAS 230.15 m/s is Mach 0.7797 here: 3e-4 below 0.78, about 0.05 m/s of CAS)
    assert (cas, mach) == pytest.approx((132.85, 0.78), abs=0.05)


def test_mass_and_cg_follow_the_fuel_inputs(built):
    instance = started(built, 6)
    instance.set(fuel_mass=20000.0, fuel_cg_x=-1.5, fuel_cg_y=0.1, fuel_cg_z=-0.5)
    fly(instance, 0.02)
    mass, x, y, z = instance.get("total_mass", "cg_x", "cg_y", "cg_z")
    instance.free()
    # zero-fuel 75 t at (-1.33, 0, 0.3) plus 20 t at (-1.5, 0.1, -0.5), Eq. 6.73
    assert mass == pytest.approx(95000.0)
    assert (x, y, z) == pytest.approx(((75000 * -1.33 + 20000 * -1.5) / 95000,
                                       20000 * 0.1 / 95000,
                                       (75000 * 0.3 + 20000 * -0.5) / 95000), rel=1e-12)


def _pulse(amplitude, duration):
    def inputs(t):
        if t < duration - 1e-9:
            return {"elevator": amplitude}
        if t < duration + 0.5 * H:
            return {"elevator": 0.0}
        return None
    return inputs


@DOF
def test_elevator_pulse_response_shows_the_linearised_modes_within_3_percent(built, dof):
    """Short period and phugoid period and damping from the simulated free response."""
    instance = started(built, dof)
    trim_thrust, = instance.get("trim_thrust")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    channels = ("true_airspeed", "flight_path_angle", "q", "alpha", "altitude")
    equilibrium = np.array(instance.get(*channels))
    duration = 0.5
    history = fly(instance, 630.0, channels, _pulse(0.005, duration)) - equilibrium
    instance.free()

    model = default_model()
    modes = by_name(identify_modes(linearise(model, trim(model, dof, 11000.0, 230.15), dof), dof))

    start = int(round(duration / H))                   # free response from here on
    short = history[start:start + 750]                 # 15 s at 20 ms
    sp = oscillatory_pairs(era_eigenvalues(short, H, order=5))[0]
    slow = history[start + 1500::50]                   # from 30 s on, every 1 s
    ph = oscillatory_pairs(era_eigenvalues(slow, 1.0, order=3))[0]

    for fitted, mode in ((sp, modes["short period"]), (ph, modes["phugoid"])):
        period, damping = period_and_damping(fitted)
        assert period == pytest.approx(mode.period, rel=0.03), mode.name
        assert damping == pytest.approx(mode.damping_ratio, rel=0.03), mode.name


# ---------------------------------------------------------------------- bad input
def _errors(instance):
    """Messages of failures: errors, and discards (the physics cannot go on)."""
    return [m.text for m in instance.messages if m.status >= 2]


def _initialisation_refused(built, dof, **parameters):
    """fmi2ExitInitializationMode answers fmi2Error (FMI 2.0: the unit's setup failed);
    returns the error messages."""
    instance = new_instance(built("Airframe"), "airframe")
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    instance.slave.setInteger(instance.vr("equations_of_motion"), [dof])
    instance.set(**parameters)
    with pytest.raises(FMICallException) as failure:
        instance.slave.exitInitializationMode()
    errors = [m.text for m in instance.messages if m.status >= 3]
    instance.free()
    assert failure.value.status == 3
    return errors


def test_zero_total_mass_is_refused_with_a_clear_error(built):
    errors = _initialisation_refused(built, 6, empty_mass=0.0, payload_mass=0.0, fuel_mass=0.0)
    assert any("empty_mass" in e and "must be positive" in e for e in errors), errors


def test_a_cg_outside_the_envelope_is_refused_at_initialisation(built):
    errors = _initialisation_refused(built, 6, fuel_cg_x=-9.0)
    assert any("CG x" in e and "outside the envelope" in e for e in errors), errors


def test_weights_beyond_the_aircraft_s_limits_are_refused_naming_the_limit(built):
    # full fuel (49.23 m3 of Jet A-1 at 804 kg/m3: 39 584 kg) on the 75 t zero-fuel
    # aircraft is 114.6 t, above the 112 t maximum take-off mass
    errors = _initialisation_refused(built, 6, fuel_mass=39584.0)
    assert any("total mass 114584 kg" in e and "max_takeoff_mass 112000 kg" in e
               for e in errors), errors
    # 30 t of payload: 85 t zero-fuel mass, above its 80 t limit (and with 25 t fuel 110 t)
    errors = _initialisation_refused(built, 6, payload_mass=30000.0)
    assert any("zero-fuel mass 85000 kg" in e and "max_zero_fuel_mass 80000 kg" in e
               for e in errors), errors
    assert not any("max_takeoff_mass" in e for e in errors), errors


def test_the_weight_limits_are_ordered_so_every_accepted_loading_can_land():
    from fmus.airframe.aircraft import load_aircraft
    v = load_aircraft().values
    assert v["empty_mass"] + v["payload_mass"] <= v["max_zero_fuel_mass"]
    assert v["max_zero_fuel_mass"] < v["max_landing_mass"] < v["max_takeoff_mass"]


def test_a_cg_leaving_the_envelope_in_flight_ends_the_run(built):
    instance = started(built, 4)
    fly(instance, 0.2)
    instance.set(fuel_cg_x=-9.0)
    with pytest.raises(FMICallException):
        instance.slave.doStep(0.2, H)
    errors = _errors(instance)
    instance.free()
    assert any("outside the envelope" in e for e in errors), errors


def test_an_initial_altitude_above_the_atmosphere_is_refused(built):
    errors = _initialisation_refused(built, 6, initial_altitude=60000.0)
    assert any("initial_altitude" in e and "ISA" in e for e in errors), errors


def test_flying_into_the_ground_stops_with_ground_impact(built):
    # a 2.9 deg descent (a steeper one needs negative thrust at 120 m/s: refused at trim)
    instance = started(built, 6, initial_altitude=200.0, initial_airspeed=120.0,
                       initial_flight_path_angle=-0.05)
    trim_thrust, = instance.get("trim_thrust")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    t = 0.0
    with pytest.raises(FMICallException):
        for _ in range(4000):           # 200 m at 6.0 m/s down: 33.4 s
            instance.slave.doStep(t, H)
            t += H
    altitude, = instance.get("altitude")
    errors = _errors(instance)
    instance.free()
    assert 32.0 < t < 40.0     # the denser air below flattens the path a little
    assert 0.0 <= altitude < 1.0 and math.isfinite(altitude)
    assert any("ground impact" in e for e in errors), errors


@DOF
def test_alpha_beyond_the_data_warns_once_per_excursion_and_stays_finite(built, dof):
    instance = started(built, dof)
    trim_thrust, = instance.get("trim_thrust")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    up = {"elevator": -0.12}    # tail/elevator angle down: nose up, alpha beyond 12 deg

    def excursions(t):
        return up if (t < 1.5 or 8.0 <= t < 9.5) else {"elevator": 0.0}

    history = fly(instance, 14.0, ("alpha",), excursions)
    warnings = [m.text for m in instance.messages if m.status == 1 and "validity" in m.text]
    stall_warnings = [m.text for m in instance.messages if m.status == 1 and "beyond stall" in m.text]
    instance.free()
    alpha = history[:, 0]

    def entries_beyond(limit):
        beyond = alpha > limit
        return int(np.sum(beyond[1:] & ~beyond[:-1]) + beyond[0])

    assert np.all(np.isfinite(history))
    assert entries_beyond(0.2094) >= 2
    assert len(warnings) == entries_beyond(0.2094)
    # the pull-ups go past alpha_stall (15 deg) too: one stall warning per excursion,
    # naming the limits
    assert entries_beyond(0.2618) >= 1
    assert len(stall_warnings) == entries_beyond(0.2618)
    assert "alpha_stall 15.0 deg" in stall_warnings[0] and "C_Lmax 1.400" in stall_warnings[0]


def test_a_different_aircraft_by_parameters_alone(built):
    """The aerodynamic and mass data are FMU parameters: a bigger wing trims at less alpha."""
    default = started(built, 4)
    alpha_default, = default.get("trim_alpha")
    default.free()
    bigger = started(built, 4, wing_area=216.0, empty_mass=60000.0)
    alpha_bigger, mass = bigger.get("trim_alpha", "total_mass")
    bigger.free()
    assert mass == pytest.approx(105000.0)
    # C_L = W / (q S): 1.05 x the weight on 1.2 x the area needs 0.875 x the lift coefficient
    cl_ratio = (alpha_bigger + 0.034907) / (alpha_default + 0.034907)
    assert cl_ratio == pytest.approx(1.05 / 1.2, rel=0.02)


def test_feedthrough_outputs_follow_inputs_before_the_step_and_change_nothing_else(built):
    """Reading outputs after setting inputs (the toolkit's update hook) shows the new tail
    load and specific force at once, and the run continues exactly as without the read."""
    outputs = ("load_htail_fz", "accel_z", "altitude", "q")
    results = []
    for read_between in (False, True):
        instance = started(built, 4)
        fly(instance, 0.2)
        before = instance.get(*outputs)
        instance.set(elevator=0.02)
        if read_between:
            between = instance.get(*outputs)
            assert between[0] != before[0] and between[1] != before[1]   # feedthrough
            assert between[2:] == before[2:]                             # states unchanged
        results.append(fly(instance, 1.0, outputs, start=0.2))
        instance.free()
    assert np.array_equal(results[0], results[1])


def test_a_state_restored_into_an_instance_with_other_parameters_continues_identically(built):
    heavy = started(built, 6, empty_mass=60000.0)
    fly(heavy, 1.0)
    state = heavy.slave.serializeFMUstate(heavy.slave.getFMUstate())
    outputs = [v.name for v in heavy.model_description.modelVariables if v.causality == "output"]
    fly(heavy, 1.0, start=1.0)
    expected = heavy.get(*outputs)
    heavy.free()

    default = started(built, 6)   # 55 t empty: another aircraft until the state arrives
    default.slave.setFMUstate(default.slave.deSerializeFMUstate(state))
    assert default.get("empty_mass") == [60000.0]
    fly(default, 1.0, start=1.0)
    assert default.get(*outputs) == expected
    default.free()


@DOF
def test_a_flight_trimmed_at_sea_level_flies(built, dof):
    """initial_altitude = 0 used to end in 'ground impact at -0.00 m' on the first step."""
    instance = started(built, dof, initial_altitude=0.0, initial_airspeed=150.0)
    trim_thrust, = instance.get("trim_thrust")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    history = fly(instance, 60.0, ("altitude",))
    instance.free()
    # the trim holds (a consistency check): rounding drift only, far inside the 1 cm
    # the ground check allows
    assert np.max(np.abs(history[:, 0])) < 1e-4


def test_a_condition_beyond_stall_is_refused_at_initialisation_naming_the_limit(built):
    errors = _initialisation_refused(built, 6, initial_altitude=11000.0, initial_airspeed=110.0)
    assert any("no trim at the initial condition" in e and "beyond stall" in e
               and "C_Lmax" in e for e in errors), errors


def test_controls_beyond_their_travel_are_held_there_with_one_warning(built):
    instance = started(built, 6)
    trim_thrust, trim_elevator = instance.get("trim_thrust", "trim_elevator")
    instance.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust)
    instance.set(aileron=0.5)               # 28.6 deg > the 20 deg travel
    fly(instance, 0.1)
    held_roll_rate, = instance.get("p")
    instance.set(aileron=0.3491)            # exactly the travel: the same rolling moment
    other = started(built, 6)
    other.set(thrust_1=0.5 * trim_thrust, thrust_2=0.5 * trim_thrust, aileron=0.3491)
    fly(other, 0.1)
    at_limit_roll_rate, = other.get("p")
    other.free()
    instance.set(thrust_1=-1000.0)
    fly(instance, 0.04, start=0.1)
    warnings = [m.text for m in instance.messages if m.status == 1]
    instance.free()
    assert held_roll_rate == pytest.approx(at_limit_roll_rate, rel=1e-12)
    assert held_roll_rate > 0.0                    # positive aileron rolls right
    travel = [w for w in warnings if w.startswith("airframe") and "aileron" in w]
    assert len(travel) == 1 and "beyond the travel -20.0 .. 20.0 deg" in travel[0]
    assert sum("thrust_1 = -1000.0 N is negative" in w for w in warnings) == 1


def test_an_isa_plus_dt_day_warms_the_air_at_the_same_pressure_and_the_trim_follows(built):
    # ISA+15 at the default 11 000 m and the same true airspeed: the pressure is the ISA's,
    # the temperature 15 K higher, so the air is thinner by T/(T+15), the Mach number lower
    # by sqrt(T/(T+15)), and the trim needs more lift coefficient: a larger alpha
    standard, hot = started(built, 6), started(built, 6, isa_temperature_deviation=15.0)
    names = ("ambient_pressure", "ambient_temperature", "air_density", "mach", "trim_alpha",
             "true_airspeed", "altitude")
    (p0, t0, rho0, m0, a0, v0, h0), (p1, t1, rho1, m1, a1, v1, h1) = (standard.get(*names), hot.get(*names))
    for instance in (standard, hot):
        instance.free()
    assert (v1, h1) == (v0, h0)
    assert p1 == p0 and t1 == pytest.approx(t0 + 15.0, abs=1e-12)
    assert rho1 == pytest.approx(rho0 * t0 / t1, rel=1e-12)
    assert m1 == pytest.approx(m0 * math.sqrt(t0 / t1), rel=1e-12)
    assert a1 > a0 + math.radians(0.2)    # CL up by 7 %: about 0.3 deg more alpha here


def test_an_isa_deviation_beyond_60_k_is_refused(built):
    instance = new_instance(built("Airframe"), "airframe")
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    with pytest.raises(FMICallException):
        instance.set(isa_temperature_deviation=75.0)
    instance.free()
