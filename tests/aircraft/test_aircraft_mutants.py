"""The whole aircraft's own numerics, fast (tools/mutation.toml, [aircraft]): the trimmed
start's throttle search on engines whose thrust curve is a closed form, its assembly of
the start with the FMU calls replaced by stand-ins, and the flight summary from a
results file whose figures are known by construction.

The end-to-end tests (test_whole_aircraft.py) fly the FMUs and take minutes; these pin
the same code against values worked by hand: the inverse of the thrust curve, its
derivative, the distance of a straight track, the heading change across the +-pi cut.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from orchestrator.aircraft import flights as flights_module
from orchestrator.aircraft import trimmed_start as start_module
from orchestrator.aircraft.flights import Flight, FlightResult, flights, prepared_system, summary
from orchestrator.aircraft.trimmed_start import EngineAtCondition, TrimError, TrimmedStart, trimmed_start
from orchestrator.component import ComponentFailure
from orchestrator.fmu import LogMessage
from orchestrator.results import open_writer
from orchestrator.run import RunResult
from orchestrator.system import SystemDefinitionError

IDLE, MAXIMUM = 2000.0, 120000.0


class CurveEngine(EngineAtCondition):
    """An engine whose steady net thrust is IDLE + (MAXIMUM - IDLE) t^1.5 (times a scale
    parameter): the throttle for a thrust and the slope there are known in closed form."""

    def __init__(self, parameters=None):
        super().__init__("engine.fmu", parameters or {}, 22632.0, 216.65, 0.78)
        self.calls = []

    def net_thrust(self, throttle):
        self.calls.append(throttle)
        return self.parameters.get("scale", 1.0) * (IDLE + (MAXIMUM - IDLE) * throttle ** 1.5)


def inverse(thrust, scale=1.0):
    return ((thrust / scale - IDLE) / (MAXIMUM - IDLE)) ** (2.0 / 3.0)


def slope(throttle, scale=1.0):
    return scale * 1.5 * (MAXIMUM - IDLE) * math.sqrt(throttle)


# ------------------------------------------------------------------ the throttle search
@pytest.mark.parametrize("thrust", [30000.0, 60000.0, 100000.0])
def test_throttle_for_inverts_the_thrust_curve(thrust):
    throttle, derivative = CurveEngine().throttle_for(thrust, "engine_1")
    # the secant stops at 1e-7 of the thrust: the throttle within 1e-7 / (d ln T / d ln t)
    assert throttle == pytest.approx(inverse(thrust), rel=2e-7)
    # a central difference of +-0.01: truncation (0.01^2 / 6) f''' / f' = -0.01^2 / (24 t^2)
    truncation = 0.01 ** 2 / (24.0 * throttle ** 2)
    assert derivative == pytest.approx(slope(throttle) * (1.0 - truncation), rel=0.1 * truncation)


def test_throttle_for_near_full_throttle_takes_a_one_sided_difference():
    thrust = 0.999 * MAXIMUM                      # throttle 0.99934: b + 0.01 is beyond 1
    engine = CurveEngine()
    throttle, derivative = engine.throttle_for(thrust, "engine_1")
    assert throttle == pytest.approx(inverse(thrust), rel=2e-7)
    assert max(engine.calls) == 1.0               # the difference never asks beyond 1
    low = throttle - 0.01
    f = lambda t: IDLE + (MAXIMUM - IDLE) * t ** 1.5   # noqa: E731
    assert derivative == pytest.approx((f(1.0) - f(low)) / (1.0 - low), rel=1e-9)
    assert derivative == pytest.approx(slope(throttle), rel=5e-3)


def test_throttle_for_near_idle_keeps_the_difference_above_zero():
    thrust = IDLE + (MAXIMUM - IDLE) * 0.005 ** 1.5     # throttle 0.005
    engine = CurveEngine()
    throttle, derivative = engine.throttle_for(thrust, "engine_1")
    # 1e-7 of a thrust that is mostly idle: d ln T / d ln t = 0.03 here, so 3e-6 in throttle
    assert throttle == pytest.approx(0.005, rel=1e-5)
    assert min(engine.calls) >= 0.0
    f = lambda t: IDLE + (MAXIMUM - IDLE) * t ** 1.5   # noqa: E731
    assert derivative == pytest.approx((f(throttle + 0.01) - f(0.0)) / (throttle + 0.01),
                                       rel=1e-6)


def test_throttle_for_refuses_more_than_the_maximum_naming_the_engine():
    with pytest.raises(TrimError, match=r"engine_2: the trim needs 130000 N per engine, more "
                                        r"than its maximum 120000 N"):
        CurveEngine().throttle_for(130000.0, "engine_2")
    # exactly the maximum is flyable (full throttle)
    throttle, _ = CurveEngine().throttle_for(MAXIMUM, "engine_1")
    assert throttle == pytest.approx(1.0, rel=1e-9)


def test_throttle_for_refuses_a_thrust_below_idle():
    with pytest.raises(TrimError, match=r"engine_1: no throttle gives 1000 N at this condition"):
        CurveEngine().throttle_for(1000.0, "engine_1")


def test_a_flat_thrust_curve_stops_the_secant_instead_of_dividing_by_zero():
    class Flat(CurveEngine):
        def net_thrust(self, throttle):
            self.calls.append(throttle)
            return 50000.0

    engine = Flat()
    with pytest.raises(TrimError, match="no throttle gives 40000 N"):
        engine.throttle_for(40000.0, "engine_1")
    assert len(engine.calls) == 3                 # the maximum, a, b: then fa == fb stops it
    throttle, derivative = Flat().throttle_for(50000.0, "engine_1")   # already there at b
    assert throttle == 0.9 and derivative == 0.0


def test_net_thrust_starts_the_engine_alone_at_the_condition(monkeypatch):
    """The FMU calls: set-up, parameters, the air data with the throttle, and the steady
    thrust read after initialisation; the instance is freed."""
    log = []

    class Instance:
        def __init__(self, fmu, name):
            log.append(("new", fmu))
            self.slave = SimpleNamespace(
                setupExperiment=lambda startTime: log.append(("setup", startTime)),
                enterInitializationMode=lambda: log.append(("enter",)),
                exitInitializationMode=lambda: log.append(("exit",)))

        def set(self, **values):
            log.append(("set", values))

        def get(self, name):
            log.append(("get", name))
            return [4321.0]

        def free(self):
            log.append(("free",))

    names = []
    original = Instance.__init__

    def named(self, fmu, name):
        names.append(name)
        original(self, fmu, name)

    monkeypatch.setattr(Instance, "__init__", named)
    monkeypatch.setattr(start_module, "FmuInstance", Instance)
    engine = EngineAtCondition("e.fmu", {"bypass": 5.0}, 22632.0, 216.65, 0.78)
    assert engine.net_thrust(0.7) == 4321.0
    assert log == [("new", "e.fmu"), ("setup", 0.0), ("enter",), ("set", {"bypass": 5.0}),
                   ("set", dict(ambient_pressure=22632.0, ambient_temperature=216.65, mach=0.78,
                                fuel_supply=1.0, throttle=0.7)),
                   ("exit",), ("get", "net_thrust"), ("free",)]
    log.clear()
    EngineAtCondition("e.fmu", {}, 1.0, 2.0, 0.3).net_thrust(0.5)
    assert [entry[0] for entry in log] == ["new", "setup", "enter", "set", "exit", "get", "free"]
    # every trial instance has its own name (they can live in one process's log)
    assert len(set(names)) == 2 and all(n.startswith("trim") for n in names)


# ------------------------------------------------------------------ the trimmed start
class FakeSystem:
    step_size = None

    def __init__(self, engine_parameters):
        self.engines = {name: SimpleNamespace(source=f"{name}.fmu", parameters=dict(p))
                        for name, p in engine_parameters.items()}

    def component(self, name):
        return self.engines[name]


def _patched(monkeypatch, thrust=100000.0):
    asked = {}

    def initialised(system, parameters, names):
        asked.update(system=system, parameters=parameters, names=names)
        return [thrust, 22632.0, 216.65, 0.78, 11000.0, 230.15, 0.25]

    monkeypatch.setattr(start_module, "_initialised_values", initialised)
    made = []

    class Engine(CurveEngine):
        def __init__(self, fmu, parameters, pressure, temperature, mach):
            EngineAtCondition.__init__(self, fmu, parameters, pressure, temperature, mach)
            self.calls = []
            made.append(self)

    monkeypatch.setattr(start_module, "EngineAtCondition", Engine)
    return asked, made


def test_trimmed_start_shares_the_trim_thrust_between_the_engines(monkeypatch):
    asked, made = _patched(monkeypatch)
    system = FakeSystem({"engine_1": {"scale": 1.0}, "engine_2": {}})
    start = trimmed_start(system, {"airframe.payload_mass": 20000.0})
    assert asked["system"] is system
    assert asked["parameters"] == {"airframe.payload_mass": 20000.0}
    assert asked["names"][0] == "airframe.trim_thrust"
    # each engine at half of 100 kN; both at the same air data
    assert start.throttle == pytest.approx(inverse(50000.0), rel=2e-7)
    assert start.thrust_per_throttle == pytest.approx(slope(inverse(50000.0)), rel=1e-4)
    assert start.trim_thrust == 100000.0
    assert (start.altitude, start.airspeed, start.heading) == (11000.0, 230.15, 0.25)
    assert [e.inputs for e in made] == [dict(ambient_pressure=22632.0, ambient_temperature=216.65,
                                             mach=0.78, fuel_supply=1.0)] * 2
    assert [e.fmu for e in made] == ["engine_1.fmu", "engine_2.fmu"]
    assert start.parameters() == {"fcs.trim_throttle": start.throttle,
                                  "fcs.thrust_per_throttle": start.thrust_per_throttle,
                                  "fcs.target_altitude": 11000.0, "fcs.target_airspeed": 230.15,
                                  "fcs.target_heading": 0.25}


def test_trimmed_start_passes_each_engine_its_own_parameters_and_refuses_unequal_throttles(
        monkeypatch):
    _, made = _patched(monkeypatch)
    system = FakeSystem({"engine_1": {"scale": 1.0, "x": 1.0}, "engine_2": {"scale": 1.0}})
    # a parameter set on the system for engine_2 only overrides its component's value
    with pytest.raises(TrimError, match=r"the engines need different throttles \(0\.\d+, 0\.\d+\)"):
        trimmed_start(system, {"engine_2.scale": 1.1, "engine_1x.scale": 5.0})
    assert made[0].parameters == {"scale": 1.0, "x": 1.0}
    assert made[1].parameters == {"scale": 1.1}
    # a parameter whose own name holds dots keeps them
    made.clear()
    trimmed_start(system, {"engine_2.stage.bleed": 0.1})
    assert made[1].parameters == {"scale": 1.0, "stage.bleed": 0.1}


def test_trimmed_start_names_the_engine_that_cannot_give_the_thrust(monkeypatch):
    _patched(monkeypatch, thrust=300000.0)        # 150 kN each, the curve's maximum is 120
    system = FakeSystem({"engine_1": {}, "engine_2": {}})
    with pytest.raises(TrimError, match=r"^engine_1: the trim needs 150000 N per engine"):
        trimmed_start(system)


def test_trimmed_start_averages_throttles_equal_within_a_millionth(monkeypatch):
    _patched(monkeypatch)
    system = FakeSystem({"engine_1": {"scale": 1.0}, "engine_2": {"scale": 1.0 + 1e-7}})
    start = trimmed_start(system)
    t1, t2 = inverse(50000.0), inverse(50000.0, 1.0 + 1e-7)
    assert start.throttle == pytest.approx(0.5 * (t1 + t2), rel=2e-7)
    assert start.thrust_per_throttle == pytest.approx(
        0.5 * (slope(t1) + slope(t2, 1.0 + 1e-7)), rel=1e-4)


@pytest.mark.parametrize("fuel", [0.0, -10.0, math.nan])
def test_trimmed_start_refuses_no_fuel_before_starting_anything(monkeypatch, fuel):
    asked, _ = _patched(monkeypatch)
    with pytest.raises(TrimError, match="fuel.initial_fuel_mass .* kg: the engines have no fuel"):
        trimmed_start(FakeSystem({}), {"fuel.initial_fuel_mass": fuel})
    assert not asked
    start = trimmed_start(FakeSystem({"engine_1": {}, "engine_2": {}}),
                          {"fuel.initial_fuel_mass": 1.0})
    assert start.trim_thrust == 100000.0


def test_initialised_values_reads_after_initialisation_and_names_the_failing_unit(monkeypatch):
    made = []

    class Master:
        def __init__(self, system, options, parameters):
            self.system = system
            self.options, self.parameters, self.closed, self.fail = options, parameters, False, None
            self.components = {
                "airframe": SimpleNamespace(instance=SimpleNamespace(messages=[
                    LogMessage("af", 3, "error", "airframe: initialisation failed: CG aft"),
                    LogMessage("af", 3, "error", "airframe: initialisation failed: CG aft"),
                    LogMessage("af", 1, "warning", "initialisation failed: only a warning")])),
                "fuel": SimpleNamespace(instance=SimpleNamespace(messages=[
                    LogMessage("fu", 3, "error", "fuel: some other error")]))}
            made.append(self)

        def initialize(self):
            self.initialised = True

        def value(self, name):
            return {"a": 1.0, "b": 2.0}[name]

        def step(self):
            if self.fail:
                raise ComponentFailure("airframe", "fmi2DoStep", 0.0, 3)

        def close(self):
            self.closed = True

    monkeypatch.setattr(start_module, "Master", Master)
    system = SimpleNamespace(step_size=0.05)
    assert start_module._initialised_values(system, {"p": 1.0}, ["b", "a"]) == [2.0, 1.0]
    assert made[-1].options.step_size == 0.05 and made[-1].parameters == {"p": 1.0}
    assert made[-1].system is system
    assert made[-1].closed
    system.step_size = None
    start_module._initialised_values(system, {}, [])
    assert made[-1].options.step_size == 0.02

    def failing_step(self):
        raise ComponentFailure("airframe", "fmi2DoStep", 0.0, 3)

    monkeypatch.setattr(Master, "step", failing_step)
    with pytest.raises(TrimError) as caught:
        start_module._initialised_values(system, {}, ["a"])
    # the unit's own cause, once; not the warning, not the other error
    assert str(caught.value) == ("the system cannot start trimmed: airframe: initialisation "
                                 "failed: CG aft")
    assert made[-1].closed


def test_trimmed_start_is_a_frozen_record():
    start = TrimmedStart(1.0, 0.5, 2.0, 3.0, 4.0, 5.0)
    with pytest.raises(AttributeError):
        start.throttle = 0.6


# ------------------------------------------------------------------ the flights
def test_the_catalogue_is_read_with_its_defaults_and_refuses_unknown_keys(tmp_path):
    catalogue = tmp_path / "flights.toml"
    catalogue.write_text('[a]\ndescription = "A"\nstop_time = 10\nscenario = "s.toml"\n'
                         'decimation = 5\nparameters = {"fcs.x" = 1.0}\n'
                         'start = {"airframe.initial_airspeed" = 150.0}\n'
                         'loading = {"airframe.payload_mass" = 1.0}\n'
                         'title = "Flight A"\n'
                         'figures = [{ title = "T", panels = ["altitude", "pitch_rate"], until = 3 }]\n'
                         '[b]\ndescription = "B"\nstop_time = 2.5\n')
    read = flights(catalogue)
    assert read["a"] == Flight("a", "A", 10.0, tmp_path / "s.toml", 5, {"fcs.x": 1.0},
                               {"airframe.initial_airspeed": 150.0},
                               {"airframe.payload_mass": 1.0},
                               ({"title": "T", "panels": ["altitude", "pitch_rate"], "until": 3},),
                               "Flight A")
    assert read["a"].heading("turbojet") == "Flight A, turbojet"
    assert read["b"] == Flight("b", "B", 2.5) and read["b"].heading("x") == "b, x"
    # a figure naming no title, no panels, an unknown quantity or fit is refused
    for figure, message in (('{ panels = ["altitude"] }', "needs a title"),
                            ('{ title = "T", panels = ["height"] }', r"unknown \['height'\]"),
                            ('{ title = "T", panels = ["q"], fit = "dutch roll" }', "unknown quantity|unknown"),
                            ('{ title = "T", panels = ["alpha"], fit = "dutch roll" }', "unknown fit 'dutch roll'")):
        catalogue.write_text(f'[d]\ndescription = "D"\nstop_time = 1\nfigures = [{figure}]\n')
        with pytest.raises(SystemDefinitionError, match=message):
            flights(catalogue)
    assert isinstance(read["a"].stop_time, float)
    catalogue.write_text('[c]\ndescription = "C"\nstop_time = 1\nstop = 2\n')
    with pytest.raises(SystemDefinitionError, match=r"\[c\]: unknown keys \['stop'\]"):
        flights(catalogue)


def test_an_unknown_flight_is_refused_listing_the_flights(tmp_path):
    catalogue = tmp_path / "flights.toml"
    catalogue.write_text('[cruise]\ndescription = "C"\nstop_time = 1\n'
                         '[turn]\ndescription = "T"\nstop_time = 1\n')
    with pytest.raises(SystemDefinitionError, match="no flight 'nope'; the flights are cruise, turn"):
        flights_module.fly("nope", out=tmp_path / "out", catalogue=catalogue)
    assert not (tmp_path / "out").exists()           # refused before anything is written


def test_prepared_system_restarts_only_for_a_start_or_a_loading(monkeypatch, tmp_path):
    calls, loaded = [], []
    monkeypatch.setattr(flights_module, "started_system",
                        lambda system, loading, start: calls.append((loading, start))
                        or ("started", system))
    monkeypatch.setattr(flights_module, "load_system", lambda path: loaded.append(path) or "archive")
    # without a system: the engine's archive in the given folder
    assert prepared_system("turbojet", Flight("f", "", 1.0), ssp_dir=tmp_path) == "archive"
    assert loaded == [tmp_path / "generic_transport_turbojet.ssp"]
    assert prepared_system("turbofan", Flight("f", "", 1.0, start={"s": 1.0}),
                           ssp_dir=tmp_path) == ("started", "archive")
    calls.clear()
    system = object()
    assert prepared_system("turbofan", Flight("f", "", 1.0), system=system) is system
    assert not calls
    flight = Flight("f", "", 1.0, loading={"a": 1.0, "b": 2.0}, start={"s": 3.0})
    assert prepared_system("turbofan", flight, {"b": 5.0}, system=system) == ("started", system)
    assert calls == [({"a": 1.0, "b": 5.0}, {"s": 3.0})]
    assert prepared_system("turbofan", Flight("f", "", 1.0), {"b": 5.0},
                           system=system) == ("started", system)
    assert calls[-1] == ({"b": 5.0}, {})


SUMMARY_NAMES = ["airframe.north", "airframe.east", "fuel.fuel_mass", "airframe.cg_x",
                 "airframe.altitude", "airframe.true_airspeed", "airframe.yaw",
                 "engine_1.net_thrust", "engine_1.fuel_flow", "engine_2.net_thrust",
                 "engine_2.fuel_flow", "structure.wing_tip_deflection_stbd"]


def _flight_result(path: Path, wall_time: float = 4.0) -> FlightResult:
    """100 s of a flight whose summary is known by construction: a straight leg of 30 s
    at 250 m/s, then a quarter circle of radius 6 km (speed 6000 pi / 140 m/s)."""
    times = np.arange(2001) * 0.05
    turn = np.clip((times - 30.0) / 70.0, 0.0, 1.0) * math.pi / 2
    north = 1000.0 + 250.0 * np.minimum(times, 30.0) + 6000.0 * np.sin(turn)
    east = -500.0 + 6000.0 * (1.0 - np.cos(turn))
    heading = 3.0 + 0.01 * times                          # through +pi: wrapped below
    altitude = 11000.0 + np.interp(times, [0.0, 30.0, 100.0], [0.0, 7.0, -2.0])
    # engine 1 flames out at t = 50 s; engine 2 burns 1.6e-5 kg/(N.s) throughout
    thrust_1 = np.where(times < 50.0, 40000.0, 0.0)
    columns = [north, east, 20000.0 - 0.5 * times,
               -1.3 + 2e-5 * times, altitude, 230.0 + 0.015 * times,
               np.angle(np.exp(1j * heading)), thrust_1, 1.5e-5 * thrust_1,
               40000.0 + 100.0 * times, 1.6e-5 * (40000.0 + 100.0 * times),
               np.r_[np.zeros(times.size - 1), 0.42]]
    writer = open_writer(path, SUMMARY_NAMES, [None] * len(SUMMARY_NAMES))
    for k, t in enumerate(times):
        writer.write(t, [float(c[k]) for c in columns])
    writer.close()
    run = RunResult("completed", 100.0, output=path, wall_time=wall_time)
    return FlightResult(Flight("f", "", 100.0), "turbofan", run, path, [], 5.0, 1.0)


def test_summary_figures_by_hand(tmp_path):
    values = summary(_flight_result(tmp_path / "f.csv"))
    # engine 1: 40 kN until 49.95 s, then 0 from 50 s (the trapezoid halves the interval)
    impulse_1 = 40000.0 * 49.975
    impulse_2 = 40000.0 * 100.0 + 50.0 * 100.0 ** 2
    expected = {
        "simulated time (s)": 100.0,
        "real-time factor": 25.0,                         # 100 s simulated in 4 s
        "distance along the track (km)": 7.5 + 3.0 * math.pi,   # 30 s at 250 m/s + 6 km x pi/2
        "straight line start to end (km)": math.hypot(7.5 + 6.0, 6.0),
        "fuel burnt (kg)": 50.0,
        "CG travel x (mm)": 2.0,
        "altitude change (m)": -2.0,
        "largest altitude deviation (m)": 7.0,
        "airspeed change (m/s)": 1.5,
        "largest heading deviation (deg)": math.degrees(1.0),   # 3.0 to 4.0 rad, across +-pi
        "TSFC engine 1 (kg/(N.s))": 1.5e-5,
        "TSFC engine 2 (kg/(N.s))": 1.6e-5,
        "TSFC all engines (kg/(N.s))": (1.5e-5 * impulse_1 + 1.6e-5 * impulse_2)
        / (impulse_1 + impulse_2),
        "wing tip deflection at the end (m)": 0.42,
    }
    assert list(values) == list(expected)
    for key, value in expected.items():
        # the track's chords (0.05 s, 0.0011 rad of arc each) fall short of the arc by
        # (0.0011)^2 / 24 = 5e-8 of it; a CSV file keeps 17 digits, differences lose a few
        assert values[key] == pytest.approx(value, rel=1e-7, abs=1e-12), key


def test_track_length_is_the_integral_of_the_ground_speed():
    """Independent of the chords: the trapezoid of the speed of a wandering track."""
    t = np.linspace(0.0, 200.0, 4001)
    north = 230.0 * t + 400.0 * np.sin(0.05 * t)
    east = 300.0 * np.cos(0.03 * t)
    speed = np.hypot(230.0 + 20.0 * np.cos(0.05 * t), -9.0 * np.sin(0.03 * t))
    assert flights_module.track_length(north, east) == pytest.approx(
        np.trapezoid(speed, t), rel=1e-6)


def test_tsfc_of_an_engine_without_thrust_is_not_a_number():
    t = np.arange(3.0)
    assert math.isnan(flights_module.mean_tsfc(t, np.ones(3), np.zeros(3)))
    assert flights_module.mean_tsfc(t, np.array([1.0, 2.0, 3.0]), np.array([1e5, 1e5, 1e5])) \
        == pytest.approx(2e-5)
    # uneven samples (a decimated run's last row): fuel 1.5 + 2.5 x 2 = 6.5 kg over an
    # impulse of 1e5 + 1.5e5 x 2 = 4e5 N.s
    assert flights_module.mean_tsfc(np.array([0.0, 1.0, 3.0]), np.array([1.0, 2.0, 3.0]),
                                    np.array([1e5, 1e5, 2e5])) == pytest.approx(6.5 / 4e5)
    # an impulse of 0.2 N.s is an impulse: no threshold but zero
    assert flights_module.mean_tsfc(t, np.full(3, 1e-6), np.full(3, 0.1)) == pytest.approx(1e-5)


def test_engines_are_listed_in_their_numbers_order():
    class Named:
        names = ["engine_10.net_thrust", "engine_2.net_thrust", "engine_2.fuel_flow",
                 "engine_1.net_thrust", "engines.net_thrust", "engine_3.tsfc"]
    assert flights_module.engines(Named()) == ["engine_1", "engine_2", "engine_10"]


def test_real_time_factor_of_a_run_without_wall_time_is_infinite(tmp_path):
    result = _flight_result(tmp_path / "f.csv", wall_time=0.0)
    assert result.real_time_factor == math.inf
    assert _flight_result(tmp_path / "g.csv", wall_time=8.0).real_time_factor == 12.5


def test_fly_runs_the_flight_with_its_settings_and_draws_its_figures(monkeypatch, tmp_path):
    catalogue = tmp_path / "flights.toml"
    catalogue.write_text('[climb]\ndescription = "D"\nstop_time = 30\nscenario = "s.toml"\n'
                         'decimation = 5\nparameters = {"fcs.autothrottle" = false}\n'
                         'figures = [{ title = "A", panels = ["altitude"] },'
                         ' { title = "B", panels = ["thrust", "beta"] }]\n')
    prepared, simulated, plotted = [], [], []
    monkeypatch.setattr(flights_module, "prepared_system",
                        lambda *args: prepared.append(args) or "the system")

    def simulate(system, **kwargs):
        simulated.append((system, kwargs))
        return RunResult("completed", kwargs["stop_time"], output=kwargs["output"], wall_time=2.0)

    monkeypatch.setattr(flights_module, "simulate", simulate)
    monkeypatch.setattr(flights_module, "draw",
                        lambda result, out: plotted.append((result.output, out))
                        or [out / "f_1.png"])
    out = tmp_path / "new" / "out"                     # parents created too
    result = flights_module.fly("climb", "turbojet", out, loading={"fuel.x": 1.0}, progress=False,
                                catalogue=catalogue, ssp_dir=tmp_path / "ssp", system="given")
    flight = flights(catalogue)["climb"]
    assert prepared == [("turbojet", flight, {"fuel.x": 1.0}, tmp_path / "ssp", "given")]
    (system, kwargs), = simulated
    assert system == "the system"
    assert kwargs["stop_time"] == 30.0 and kwargs["decimation"] == 5
    assert kwargs["scenario"] == tmp_path / "s.toml"
    assert kwargs["parameters"] == {"fcs.autothrottle": False}
    assert kwargs["output"] == out / "climb_turbojet.h5" and kwargs["progress"] is False
    # README, "Coupling": Gauss-Seidel at 20 ms with linearly extrapolated inputs
    options = kwargs["options"]
    assert (options.algorithm, options.step_size, options.extrapolation) == ("gauss-seidel", 0.02, 1)
    assert options.multirate is True      # the system's rates (README, "Multirate")
    assert kwargs["record"] == sorted(set(flights_module.RECORDED + ["airframe.altitude",
                                                                     "engine_*.net_thrust",
                                                                     "airframe.beta"]))
    assert plotted == [(out / "climb_turbojet.h5", out)]
    assert result.figures == [out / "f_1.png"]
    assert (result.flight, result.engine, result.output) == (flight, "turbojet", out / "climb_turbojet.h5")
    assert result.run.time == 30.0 and out.is_dir()
    assert 0.0 <= result.setup_time <= result.wall_time < 60.0   # seconds of this test
    # a shorter stop time on request; a run without output draws nothing
    monkeypatch.setattr(flights_module, "simulate",
                        lambda system, **kwargs: simulated.append((system, kwargs))
                        or RunResult("failed", 1.0, output=None))
    plotted.clear()
    result = flights_module.fly("climb", "turbofan", out, catalogue=catalogue, stop_time=10.0,
                                multirate=False)
    assert simulated[-1][1]["stop_time"] == 10.0 and simulated[-1][1]["progress"] is None
    assert simulated[-1][1]["options"].multirate is False   # --single-rate
    assert flights_module.OPTIONS.multirate is True         # the flights' own options untouched
    assert simulated[-1][1]["output"] == out / "climb_turbofan.h5"
    assert prepared[-1] == ("turbofan", flight, None, flights_module.SSP_DIR, None)
    assert result.figures == [] and not plotted


def test_summary_text_lists_the_run_and_every_summary_figure(tmp_path):
    result = _flight_result(tmp_path / "f.csv")
    result.figures.append(tmp_path / "f_1.png")
    text = flights_module.summary_text(result).splitlines()
    assert text[0] == "f (turbofan): "
    assert text[1].startswith("completed at t = 100 s")
    assert f"  {'simulated time (s)':36s} {100.0:12.6g}" in text
    assert f"  {'distance along the track (km)':36s} {7.5 + 3.0 * math.pi:12.6g}" in text
    assert sum(line.startswith("  ") and line[38:].strip() != "" for line in text) >= 11
    assert text[-2] == f"  figure: {tmp_path / 'f_1.png'}"
    assert text[-1] == "  set-up (trimmed start) 1.0 s, total 5.0 s"
    result.run.output = None
    assert not any("distance" in line for line in flights_module.summary_text(result).splitlines())


def test_the_structure_carries_the_airframe_s_payload_in_a_loading():
    from orchestrator.aircraft.systems import with_structure_payload

    loading = {"airframe.payload_mass": 12000.0, "airframe.payload_cg_x": -2.0,
               "fuel.initial_fuel_mass": 9000.0}
    aircraft = SimpleNamespace(components={"airframe": None, "structure": None, "fuel": None})
    values = with_structure_payload(aircraft, loading)
    assert values == {**loading, "structure.payload_mass": 12000.0, "structure.payload_cg_x": -2.0}
    # a structure's own value given explicitly wins; a system without one is left alone
    assert with_structure_payload(aircraft, {**loading, "structure.payload_mass": 1.0})[
        "structure.payload_mass"] == 1.0
    assert with_structure_payload(SimpleNamespace(components={"airframe": None}), loading) == loading


def test_summary_text_adds_the_flights_figures_of_merit(tmp_path):
    result = _flight_result(tmp_path / "f.csv")
    result.flight = Flight("cruise", "", 100.0)
    text = flights_module.summary_text(result).splitlines()
    # the cruise's: altitude from 11 000 m to 7 m above, the fuel's 50 kg, CG +2 mm
    assert f"  {'largest altitude deviation':36s} 7.00 m (23.0 ft)" in text
    assert f"  {'fuel burnt':36s} 50.0 kg" in text
    assert f"  {'CG travel':36s} +2.00 mm" in text


@pytest.mark.parametrize("flag, multirate", [((), True), (("--single-rate",), False)])
def test_aerofmu_fly_passes_the_rate_choice_to_the_flight(monkeypatch, tmp_path, flag, multirate):
    from orchestrator.cli import main

    asked = []

    def fly(name, engine, out, **kwargs):
        asked.append((name, engine, kwargs["multirate"]))
        return _flight_result(tmp_path / "f.csv")

    monkeypatch.setattr(flights_module, "fly", fly)
    monkeypatch.setattr(flights_module, "summary_text", lambda result: "summary")
    assert main(["fly", "cruise", "--out", str(tmp_path), *flag]) == 0
    assert asked == [("cruise", "turbofan", multirate)]


def test_fly_builds_missing_or_stale_archives_first_with_a_one_line_notice(monkeypatch, capsys, tmp_path):
    """A fresh clone has no ssp/*.ssp (build products): `aerofmu fly` builds them, saying
    so in one line, then flies; with current archives it builds nothing."""
    from orchestrator import products
    from orchestrator.aircraft import cli as fly_cli

    built, flown = [], []
    monkeypatch.setattr(products, "build_all", lambda ssp_dir, *a, **k: built.append(ssp_dir) or [])
    monkeypatch.setattr(flights_module, "fly", lambda *a, **k: flown.append(a) or _flight_result(tmp_path / "f.csv"))
    monkeypatch.setattr(flights_module, "summary_text", lambda result: "summary")
    args = argparse.Namespace(list=False, payload=None, fuel=None, flight="cruise", engine="turbofan",
                              out=str(tmp_path), progress=False, stop_time=None,
                              multirate=True)
    for current in (False, True):
        monkeypatch.setattr(products, "is_current", lambda ssp_dir, current=current: current)
        fly_cli._fly(args)
    err = capsys.readouterr().err
    assert built == [flights_module.SSP_DIR] and len(flown) == 2
    assert err.count("\n") == 1 and err.startswith("aerofmu fly: ") and "building them" in err
