"""The whole aircraft, end to end: both systems fly every flight of ssp/scenarios/flights.toml
with this master, and the results are checked against independent references:

* the book's constant-altitude, constant-speed range equation (4.101) with the run's own
  mean TSFC and the airframe's trimmed drag polar;
* the fuel system's burn curve (its exact model, not the FMU's tables) for the CG travel;
* the airframe's linearised modes for the short period and the phugoid identified from the
  doublet flight (a fit of the recorded response, tests/airframe/modal_fit.py);
* the structure's static deflection for the wing-tip deflection in cruise.

The systems are built from the units of this checkout (the session's FMUs), started trimmed
for the default loading and cruise exactly as `aerofmu ssp` writes the archives.
Each flight runs once per engine (a session fixture); the tests read its results.
"""

from __future__ import annotations

import collections
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "airframe"))
from modal_fit import era_eigenvalues, oscillatory_pairs, period_and_damping  # noqa: E402

from fmus.airframe.aircraft import DATA_FILE, load_aircraft
from fmus.airframe.analysis.drag import effective_polar
from fmus.airframe.analysis.modes import by_name, identify_modes, linearise
from fmus.airframe.analysis.performance import range_constant_altitude_speed
from fmus.airframe.equations_of_motion import FlightModel
from fmus.airframe.trim import trim
from fmus.common.isa import atmosphere
from fmus.common.mass_properties import add
from orchestrator.aircraft.flights import fly, flights, summary
from orchestrator.aircraft.systems import UNITS, aircraft_system, started_system
from orchestrator.aircraft.trimmed_start import TrimError
from orchestrator.master import MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate

ENGINES = ("turbofan", "turbojet")
FLIGHTS = tuple(flights())
#: the cruise is flown for its whole hour, as `aerofmu fly cruise` flies it (about two
#: minutes of CPU per engine)
AUTOPILOT_OFF = {f"fcs.{mode}": False for mode in
                 ("altitude_hold", "autothrottle", "heading_hold", "wing_leveller", "yaw_damper")}


@pytest.fixture(scope="session")
def aircraft_fmus(built):
    return {unit: built(unit) for unit in UNITS}[UNITS[0]].parent


@pytest.fixture(scope="session")
def systems(aircraft_fmus):
    return {engine: started_system(aircraft_system(engine, aircraft_fmus)) for engine in ENGINES}


@pytest.fixture(scope="session")
def flown(systems, tmp_path_factory):
    """(engine, flight) -> (FlightResult, Results), each flown once on first use."""
    out = tmp_path_factory.mktemp("flights")
    cache = {}

    def get(engine, name):
        if (engine, name) not in cache:
            result = fly(name, engine, out, system=systems[engine], progress=False)
            assert result.run.status == "completed", result.run.reason
            cache[engine, name] = result, read_results(result.output)
        return cache[engine, name]

    return get


# ------------------------------------------------------------------ the trimmed start
@pytest.mark.parametrize("engine", ENGINES)
def test_a_trimmed_start_shows_no_transient_with_the_controls_fixed(systems, engine, tmp_path):
    """10 s with every autopilot mode off, so nothing corrects a start that is not steady."""
    result = simulate(systems[engine], stop_time=10.0, options=MasterOptions(step_size=0.02),
                      parameters=AUTOPILOT_OFF, output=tmp_path / "start.h5", progress=False,
                      record=["airframe.altitude", "airframe.true_airspeed"])
    assert result.status == "completed", result.reason
    r = read_results(tmp_path / "start.h5")
    assert np.max(np.abs(r["airframe.altitude"] - 11000.0)) < 1.0
    assert np.max(np.abs(r["airframe.true_airspeed"] - 230.15)) < 0.1


def test_a_loading_the_engines_cannot_carry_is_refused_before_the_run(aircraft_fmus):
    system = aircraft_system("turbofan", aircraft_fmus)
    with pytest.raises(TrimError, match=r"engine_1: the trim needs \d+ N per engine, more than its maximum"):
        # the weight limits lifted, so the engines' limit is what refuses it
        started_system(system, {"airframe.payload_mass": 60000.0,
                                "airframe.max_zero_fuel_mass": 2e5, "airframe.max_takeoff_mass": 2e5})
    with pytest.raises(TrimError, match="fuel.initial_fuel_mass 0 kg"):
        started_system(system, {"fuel.initial_fuel_mass": 0.0})


def test_a_loading_beyond_the_weight_limits_is_refused_before_the_run_naming_it(aircraft_fmus):
    system = aircraft_system("turbofan", aircraft_fmus)
    with pytest.raises(TrimError, match="exceeds max_takeoff_mass 112000 kg"):
        started_system(system, {"fuel.initial_fuel_mass": 39000.0})
    with pytest.raises(TrimError, match="exceeds max_zero_fuel_mass 80000 kg"):
        started_system(system, {"airframe.payload_mass": 26000.0, "fuel.initial_fuel_mass": 5000.0})
    with pytest.raises(TrimError, match="exceeds the fuel capacity, 49.23 m3"):
        started_system(system, {"airframe.payload_mass": 0.0, "fuel.initial_fuel_mass": 40000.0})


def test_a_condition_beyond_stall_is_refused_before_the_run_naming_the_limit(aircraft_fmus):
    system = aircraft_system("turbofan", aircraft_fmus)
    with pytest.raises(TrimError, match="(?i)stall"):
        started_system(system, start={"airframe.initial_airspeed": 90.0})


# ------------------------------------------------------------------ multirate
#: the issue's tolerances of the flight's results against the single-rate run (issue 20)
RELATIVE, ALTITUDE, SPEED = 1e-4, 0.1, 0.01


@pytest.mark.parametrize("engine", ENGINES)
def test_engines_and_fuel_step_at_100_ms_by_default_read_from_the_archive_and_applied(
        systems, engine, tmp_path):
    """The rates of ssp/src/aircraft/: engines and fuel system every fifth 20 ms macro step,
    the rest every step; written into the SSD and read back the same; the master steps
    the units at them, or at one rate when told."""
    from orchestrator.aircraft.flights import OPTIONS
    from orchestrator.master import Master
    from orchestrator.ssp import load_system, write_ssp

    expected = {"airframe": 1, "engine_1": 5, "engine_2": 5, "fuel": 5, "structure": 1, "fcs": 1}
    system = systems[engine]
    assert {n: c.step_multiple for n, c in system.components.items()} == expected
    assert system.components["engine_1"].parameters["max_integration_step"] == 0.1
    read = load_system(write_ssp(system, tmp_path / "aircraft.ssp", embed_fmus=False))
    assert read.step_size == 0.02
    assert {n: (c.step_divisor, c.step_multiple) for n, c in read.components.items()} == \
        {n: (1, m) for n, m in expected.items()}
    for multirate, every in ((True, expected), (False, dict.fromkeys(expected, 1))):
        master = Master(read, replace(OPTIONS, multirate=multirate))
        steps = collections.Counter()
        try:
            master.initialize()
            for c in master.components.values():
                def counted(t, h, _call=c.do_step, _name=c.name):
                    steps[_name, round(h, 12)] += 1
                    return _call(t, h)
                c.do_step = counted
            for _ in range(10):
                master.step()
        finally:
            master.close()
        assert steps == {(n, round(0.02 * m, 12)): 10 // m for n, m in every.items()}


def test_multirate_flies_the_cruise_as_the_single_rate_run_within_the_tolerances(systems, tmp_path):
    """Two minutes of cruise at the default rates and at one rate: distance, fuel burnt and
    CG travel to 1e-4 relative, altitude and airspeed within 0.1 m and 0.01 m/s all along
    (measured over 600 s: 1e-10, 1.5e-7, 8e-6 relative; 1.7e-6 m, 1.2e-6 m/s)."""
    runs = {}
    for multirate in (True, False):
        result = fly("cruise", "turbofan", tmp_path / str(multirate), system=systems["turbofan"],
                     progress=False, stop_time=120.0, multirate=multirate)
        assert result.run.status == "completed", result.run.reason
        runs[multirate] = summary(result), read_results(result.output)
    (multi, m), (single, s) = runs[True], runs[False]
    for key in ("distance along the track (km)", "fuel burnt (kg)", "CG travel x (mm)"):
        assert multi[key] == pytest.approx(single[key], rel=RELATIVE), key
    assert np.max(np.abs(m["airframe.altitude"] - s["airframe.altitude"])) < ALTITUDE
    assert np.max(np.abs(m["airframe.true_airspeed"] - s["airframe.true_airspeed"])) < SPEED
    assert not np.array_equal(m["engine_1.net_thrust"], s["engine_1.net_thrust"])   # not one rate twice


# ------------------------------------------------------------------ every flight
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("name", FLIGHTS)
def test_every_flight_completes_with_both_engines(flown, engine, name):
    result, r = flown(engine, name)
    assert r.time[-1] == pytest.approx(result.flight.stop_time)
    assert all(path.stat().st_size > 10_000 for path in result.figures)
    assert np.all(np.isfinite(r.values))


def test_the_turbofan_burns_less_fuel_in_the_cruise(flown):
    burnt = {e: flown(e, "cruise")[1]["fuel.fuel_burnt"][-1] for e in ENGINES}
    # a bypass ratio of 5 against a pure jet: the turbofan's TSFC is about 40 percent lower
    assert burnt["turbofan"] < 0.8 * burnt["turbojet"]


# ------------------------------------------------------------------ cruise
def test_cruise_distance_and_fuel_follow_the_range_equation(flown):
    """R = (2 V E_max / (c g)) [atan(C_L0 / C_L,md) - atan(C_L1 / C_L,md)] (4.101), with c the
    run's mean TSFC and the polar fitted to the airframe's trim drag over the run's masses."""
    _, r = flown("turbofan", "cruise")
    m0, m1 = r["airframe.total_mass"][0], r["airframe.total_mass"][-1]
    distance = math.hypot(r["airframe.north"][-1] - r["airframe.north"][0],
                          r["airframe.east"][-1] - r["airframe.east"][0])
    fuel_flow = r["engine_1.fuel_flow"] + r["engine_2.fuel_flow"]
    thrust = r["engine_1.net_thrust"] + r["engine_2.net_thrust"]
    tsfc = np.trapezoid(fuel_flow, r.time) / np.trapezoid(thrust, r.time)
    speed = float(np.mean(r["airframe.true_airspeed"]))
    data = load_aircraft(DATA_FILE)
    model = FlightModel(data)
    model.set_mass(add(data.zero_fuel(), data.fuel_load()))
    polar = effective_polar(model, 11000.0, [speed] * 5, list(np.linspace(m0, m1, 5)))
    predicted = range_constant_altitude_speed(polar, atmosphere(11000.0)[2], speed, tsfc, m0, m1)
    assert distance == pytest.approx(predicted, rel=0.01)
    assert m0 - m1 == pytest.approx(r["fuel.fuel_burnt"][-1], rel=1e-9)   # mass conserved
    assert np.max(np.abs(r["airframe.altitude"] - 11000.0)) < 5.0       # a constant-altitude cruise
    assert np.max(np.abs(r["airframe.true_airspeed"] - 230.15)) < 0.5  # at constant speed


def test_cg_travel_follows_the_fuel_systems_burn_curve(flown):
    from fmus.fuel.analysis import FuelModel
    from fmus.fuel.tanks import load_fuel_data

    _, r = flown("turbofan", "cruise")
    fuel = FuelModel(load_fuel_data())
    zero_fuel = load_aircraft(DATA_FILE).zero_fuel()
    picks = np.linspace(0, len(r.time) - 1, 7).astype(int)
    expected = [add(zero_fuel, fuel.fuel(r["fuel.fuel_mass"][k], r["airframe.pitch"][k])).x
                for k in picks]
    travel = r["airframe.cg_x"][-1] - r["airframe.cg_x"][0]
    assert abs(travel) > 0.005                       # an hour of burn: about 11 mm to see
    # the FMU's tables are within 1 mm of the exact model; the flight is steady
    np.testing.assert_allclose(r["airframe.cg_x"][picks], expected, atol=0.002)


def test_wing_tip_deflection_in_cruise_is_the_static_deflection_under_the_cruise_load(flown, aircraft_fmus):
    from helpers import new_instance

    from fmus.structure import fmu as structure_fmu

    _, r = flown("turbofan", "cruise")
    loads = ("load_wing_stbd_fz", "load_wing_port_fz", "load_htail_fz", "load_fin_fy",
             "load_wing_stbd_my", "load_wing_port_my")
    structure = new_instance(aircraft_fmus / "Structure.fmu", "static")
    structure.slave.setupExperiment(startTime=0.0)
    structure.slave.enterInitializationMode()
    # a Structure FMU starts in static equilibrium under its load inputs (E^-1 Q)
    # and the fuel left: the default load has T5, T4 and T1 empty, so the cruise burns
    # from T2L and T2R alike (the level draw; 3.2 t of their 18.1 t)
    burnt = r["fuel.fuel_burnt"][-1]
    tanks = {f"tank_{n}_mass": m - (0.5 * burnt if n in ("t2l", "t2r") else 0.0)
             for n, m in structure_fmu._TANK_START.items()}
    structure.set(**{name: r[f"airframe.{name}"][-1] for name in loads}, **tanks,
                  thrust_1=r["engine_1.net_thrust"][-1], thrust_2=r["engine_2.net_thrust"][-1])
    structure.slave.exitInitializationMode()
    static = structure.get("wing_tip_deflection_stbd", "wing_twist_stbd")
    structure.free()
    assert r["structure.wing_tip_deflection_stbd"][-1] == pytest.approx(static[0], rel=0.01)
    assert r["structure.wing_twist_stbd"][-1] == pytest.approx(static[1], rel=0.02, abs=1e-6)
    assert static[0] > 0.1                           # lift bends the wing up


def test_wing_twist_changes_lift_in_the_physically_right_direction(aircraft_fmus):
    """Nose-up twist at the tip raises the wing's angle of attack: more lift (a more negative
    body-z force on that wing)."""
    from helpers import new_instance

    values = []
    for twist in (0.0, 0.01):
        airframe = new_instance(aircraft_fmus / "Airframe.fmu", "twist")
        airframe.initialize()
        airframe.set(wing_twist_stbd=twist)
        values.append(airframe.get("load_wing_stbd_fz", "load_wing_port_fz"))
        airframe.free()
    (stbd_0, port_0), (stbd_1, port_1) = values
    # the starboard wing gains 3.6 percent; the port wing changes only through the tail's
    # downwash and the trim state (below 1e-4)
    assert stbd_1 < stbd_0 and port_1 == pytest.approx(port_0, rel=1e-3)


# ------------------------------------------------------------------ dynamics
def test_short_period_and_phugoid_from_the_doublet_agree_with_the_linear_modes(flown):
    _, r = flown("turbofan", "doublet")
    data = load_aircraft(DATA_FILE)
    model = FlightModel(data)
    model.set_mass(add(data.zero_fuel(), data.fuel_load()))
    solution = trim(model, 6, 11000.0, 230.15)
    modes = by_name(identify_modes(linearise(model, solution, 6), 6))
    h = float(r.time[1] - r.time[0])
    # short period: the pitch rate after the doublet (t = 7 .. 17 s)
    window = (r.time >= 7.0) & (r.time < 17.0)
    response = np.column_stack([r["airframe.q"][window], r["airframe.alpha"][window]
                                - r["airframe.alpha"][0]])
    pairs = oscillatory_pairs(era_eigenvalues(response, h, order=4))
    fitted = max(pairs, key=abs)
    expected = modes["short period"].eigenvalue
    assert abs(fitted) == pytest.approx(abs(expected), rel=0.05)
    # phugoid: the airspeed after the throttle pulse (t = 70 .. 400 s), decimated to 1 s
    window = r.time >= 70.0
    speed = r["airframe.true_airspeed"][window][::int(round(1.0 / h))]
    pairs = oscillatory_pairs(era_eigenvalues((speed - speed.mean())[:, None], 1.0, order=4))
    # the fit's other two roots describe the slow drift under the burning fuel: two real
    # roots near 0, or (multirate, measured) a pair of period 4350 s, which no 330 s record
    # can identify as an oscillation; the phugoid is the slowest pair the record holds
    # (74.58 s at one rate and at the default rates)
    pairs = [p for p in pairs if 2.0 * math.pi / abs(p.imag) < speed.size]
    period, damping = period_and_damping(min(pairs, key=abs))
    expected = modes["phugoid"]
    assert period == pytest.approx(expected.period, rel=0.05)
    # its damping (0.021) is half the fixed-thrust model's (0.040): the engines' thrust
    # follows speed and altitude at the fixed throttle (fmus/airframe/README.md); with
    # the turbofan's own slopes in the linear model (0.023) it agrees, the rest being the
    # elastic wing, the spool lag and the fit
    trim_thrust = model.thrust
    slopes = _thrust_slopes(trim_thrust, 11000.0, 230.15)
    thrusted = by_name(identify_modes(linearise(model, solution, 6, slopes), 6))["phugoid"]
    assert model.thrust == trim_thrust
    assert damping == pytest.approx(thrusted.damping_ratio, rel=0.15)
    assert damping < 0.7 * expected.damping_ratio


def _thrust_slopes(thrust: float, altitude: float, speed: float) -> tuple[float, float]:
    """(dT/dV, dT/dh) of two default turbofans at the throttle that gives ``thrust``,
    from the engine's own steady states (central differences of 1 m/s and 20 m)."""
    from scipy.optimize import brentq

    from fmus.common import isa
    from fmus.engine.dynamics import EngineSystem
    from fmus.engine.specification import defaults
    from fmus.engine.turbofan import Turbofan

    engine = EngineSystem(Turbofan(), defaults("turbofan.toml"))

    def pair(h, v, throttle):
        t, p = isa.temperature_pressure(h)
        engine.set_inputs(p, t, v / isa.atmosphere(h)[3], throttle, 1.0)
        engine.trim()
        return 2.0 * engine.outputs()[0]

    throttle = brentq(lambda x: pair(altitude, speed, x) - thrust, 0.3, 1.0, xtol=1e-9)
    return ((pair(altitude, speed + 1.0, throttle) - pair(altitude, speed - 1.0, throttle)) / 2.0,
            (pair(altitude + 20.0, speed, throttle) - pair(altitude - 20.0, speed, throttle)) / 40.0)


def test_the_step_climb_reaches_the_new_altitude_within_the_vertical_speed_limit(flown):
    _, r = flown("turbofan", "step_climb")
    climb = r["airframe.true_airspeed"] * np.sin(r["airframe.flight_path_angle"])
    assert r["airframe.altitude"][-1] == pytest.approx(11000.0 + 609.6, abs=5.0)
    assert np.max(climb) < 1.1 * 5.08
    # the engines' spool lag and their thrust at 11 km: the autothrottle lets 4.6 m/s go
    assert np.max(np.abs(r["airframe.true_airspeed"] - 230.15)) < 6.0


def test_the_throttle_step_spools_up_and_the_thrust_rises(flown):
    _, r = flown("turbofan", "throttle_step")
    thrust, speed = r["engine_1.net_thrust"], r["engine_1.shaft_speed_lp"]
    before = thrust[r.time < 5.0][-1]
    assert thrust[np.searchsorted(r.time, 30.0)] > before * 1.05
    # the spool-up: the fan's speed reaches 95 percent of its change over 25 s in seconds,
    # not at once (afterwards thrust keeps changing as the aircraft accelerates)
    change = speed[np.searchsorted(r.time, 30.0)] - speed[r.time < 5.0][-1]
    reached = r.time[np.argmax(speed >= speed[r.time < 5.0][-1] + 0.95 * change)]
    assert 5.5 < reached < 20.0


def test_engine_out_keeps_the_heading_within_5_degrees(flown):
    _, r = flown("turbofan", "engine_out")
    assert r["engine_1.net_thrust"][-1] < 0.1 * r["engine_2.net_thrust"][-1]   # flamed out
    assert np.max(np.abs(np.degrees(np.unwrap(r["airframe.yaw"])))) < 5.0


def test_rate_one_turn_turns_at_3_degrees_per_second(flown):
    """README: the steady turn rate within 1 % of the command, the roll-out on the
    commanded heading (360 deg on) within 0.5 deg, passing it by less than 1 deg. The
    heading target turns at the command and heading hold closes the loop on it, so the
    steady rate error is the feed-forward's residual (measured -0.09 %); the tolerances
    leave room for other engines and masses."""
    _, r = flown("turbofan", "rate_one_turn")
    turning = (r.time > 40.0) & (r.time < 120.0)
    heading = np.unwrap(r["airframe.yaw"])
    rate = np.polyfit(r.time[turning], heading[turning], 1)[0]
    # 3 deg/s needs 38.7 deg of bank at 150 m/s; the bank limit is 40 deg
    assert rate == pytest.approx(math.radians(3.0), rel=0.01)
    commanded = heading[0] + math.radians(3.0) * 120.0
    assert abs(heading[-1] - commanded) < math.radians(0.5)
    assert np.max(heading - commanded) < math.radians(1.0)
    assert np.max(np.abs(r["airframe.roll"])) < 0.7 + math.radians(1.0)
    assert np.max(np.abs(r["airframe.altitude"] - 3000.0)) < 60.0
