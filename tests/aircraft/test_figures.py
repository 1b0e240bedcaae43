"""orchestrator/aircraft/figures.py: what each figure shows, read from matplotlib's
objects (titles, labels, limits, formatters), and the figures of merit of results whose
values are known by construction. No flight is run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.aircraft import figures
from orchestrator.aircraft.flights import FlightResult, draw, flights
from orchestrator.results import open_writer, read_results
from orchestrator.run import RunResult

NAMES = ["airframe.altitude", "airframe.true_airspeed", "airframe.flight_path_angle",
         "airframe.yaw", "airframe.roll", "airframe.alpha", "airframe.beta", "airframe.q",
         "airframe.north", "airframe.east", "airframe.cg_x", "fuel.fuel_mass",
         "engine_1.net_thrust", "engine_2.net_thrust", "engine_1.fuel_flow",
         "engine_2.fuel_flow", "fcs.turn_rate_command", "fcs.pilot_elevator", "fcs.rudder",
         "fcs.elevator", "structure.wing_tip_deflection_stbd"]


def _write(path, columns: dict[str, np.ndarray], t: np.ndarray, parameters=None):
    writer = open_writer(path, list(columns), [None] * len(columns),
                         metadata={"parameters": parameters or {}})
    for k, time in enumerate(t):
        writer.write(float(time), [float(c[k]) for c in columns.values()])
    writer.close()
    return read_results(path)


def _turn_results(path, rate=math.radians(3.0), flown=math.radians(3.0) * 1.01):
    """A turn from 10 to 130 s: heading through +-pi at ``flown`` deg/s (ramps of 2 s
    at both ends), then 4 deg past the commanded heading, coming back to it."""
    t = np.arange(1801) * 0.1
    command = np.where((t >= 10.0) & (t < 130.0), rate, 0.0)
    wanted = 3.0 + rate * 120.0
    psi = np.interp(t, [0.0, 10.0, 12.0, 130.0, 135.0, 180.0],
                    [3.0, 3.0, 3.0 + 2.0 * flown / 2.0, 3.0 + flown * 119.0,
                     wanted + math.radians(4.0), wanted])
    n = t.size
    columns = {name: np.zeros(n) for name in NAMES}
    columns.update({"airframe.altitude": 3000.0 + 20.0 * np.sin(0.05 * t),
                    "airframe.true_airspeed": np.full(n, 150.0),
                    "airframe.yaw": np.angle(np.exp(1j * psi)),
                    "airframe.roll": np.where(command != 0.0, 0.68, 0.0),
                    "airframe.north": 150.0 * t, "fuel.fuel_mass": 20000.0 - t,
                    "engine_1.net_thrust": np.full(n, 3e4), "engine_2.net_thrust": np.full(n, 3e4),
                    "fcs.turn_rate_command": command})
    return _write(path, columns, t), wanted


def test_a_figure_names_the_flight_and_engine_in_degrees_feet_and_knots_without_offsets(tmp_path):
    r, _ = _turn_results(tmp_path / "turn.csv")
    spec = {"title": "bank, turn rate, heading, altitude, airspeed",
            "panels": ["bank", "turn_rate", "heading", "altitude", "true_airspeed"]}
    fig = figures.make_figure(r, spec, "Rate-one turn at 3000 m, turbofan")
    assert fig._suptitle.get_text() == ("Rate-one turn at 3000 m, turbofan: "
                                        "bank, turn rate, heading, altitude, airspeed")
    axes = [axis for axis in fig.axes if axis.get_label() != "secondary"]
    main = axes[:5]
    assert [a.get_ylabel() for a in main] == [
        "bank angle [deg]", "turn rate [deg/s]", "heading (unwrapped) [deg]", "altitude [m]",
        "true airspeed [m/s]"]
    assert main[-1].get_xlabel() == "time [s]"
    # degrees: the bank of 0.68 rad drawn as 38.96 deg
    assert np.max(main[0].lines[0].get_ydata()) == pytest.approx(math.degrees(0.68))
    # unwrapped: the heading crosses +-180 deg without a jump, from 171.9 to 171.9 + 360 + 4
    heading = main[2].lines[0].get_ydata()
    assert np.max(np.abs(np.diff(heading))) < 1.0
    assert heading[-1] - heading[0] == pytest.approx(360.0, abs=1e-6)
    # the command drawn beside the flown rate
    assert [line.get_label() for line in main[1].lines] == ["flown (heading rate)", "commanded"]
    assert np.max(main[1].lines[1].get_ydata()) == pytest.approx(3.0)
    # feet and knots on the right of altitude and airspeed, nothing on the angles'
    seconds = [child for axis in main for child in axis.child_axes]
    assert sorted(a.get_ylabel() for a in seconds) == ["[ft]", "[kt]"]
    fig.canvas.draw()
    for axis in main + seconds:
        formatter = axis.yaxis.get_major_formatter()
        assert formatter.get_useOffset() is False
        assert axis.yaxis.get_offset_text().get_text() == ""     # no "+3e3" above the axis
    feet = next(a for a in seconds if a.get_ylabel() == "[ft]")
    low, high = main[3].get_ylim()
    assert feet.get_ylim() == pytest.approx((low / 0.3048, high / 0.3048))


def test_vertical_speed_is_drawn_against_its_limit_in_feet_per_minute(tmp_path):
    t = np.arange(0.0, 60.0, 0.5)
    gamma = np.radians(1.2) * np.sin(0.1 * t)
    columns = {"airframe.true_airspeed": np.full(t.size, 230.0),
               "airframe.flight_path_angle": gamma}
    r = _write(tmp_path / "climb.csv", columns, t, {"fcs.vertical_speed_limit": 5.08})
    fig = figures.make_figure(r, {"title": "climb", "panels": ["vertical_speed"]}, "Step climb, turbojet")
    axis = fig.axes[0]
    assert axis.get_ylabel() == "vertical speed [m/s]"
    curve, limit, low = axis.lines         # it climbs and descends: both limits
    assert curve.get_ydata() == pytest.approx(230.0 * np.sin(gamma))
    assert limit.get_label() == "limit" and limit.get_ydata()[0] == 5.08 and low.get_ydata()[0] == -5.08
    climb = _write(tmp_path / "up.csv", {"airframe.true_airspeed": np.full(t.size, 230.0),
                                         "airframe.flight_path_angle": np.abs(gamma)}, t,
                   {"fcs.vertical_speed_limit": 5.08})
    panel = figures.make_figure(climb, {"title": "c", "panels": ["vertical_speed"]}, "S").axes[0]
    assert [line.get_ydata()[0] for line in panel.lines[1:]] == [5.08]   # a climb: its limit
    assert [a.get_ylabel() for a in axis.child_axes] == ["[ft/min]"]


def test_the_doublet_figure_shows_the_first_20_s_with_the_fitted_short_period(tmp_path):
    """A pitch rate after a 2 s doublet that is a damped oscillation of 1.4 rad/s,
    damping 0.35: the fit writes those on the figure."""
    omega, zeta = 1.4, 0.35
    t = np.arange(0.0, 60.0, 0.02)
    after = np.clip(t - 7.0, 0.0, None)
    q = np.where(t >= 7.0, 0.02 * np.exp(-zeta * omega * after)
                 * np.cos(omega * math.sqrt(1 - zeta ** 2) * after + 0.3), 0.0) + 1e-4 * after
    pilot = np.where((t >= 5.0) & (t < 7.0), np.where(t < 6.0, 0.017, -0.017), 0.0)
    r = _write(tmp_path / "doublet.csv", {"airframe.q": q, "airframe.alpha": 0.5 * q,
                                          "fcs.pilot_elevator": pilot, "fcs.elevator": pilot}, t)
    mode = figures.short_period(r)
    assert mode.frequency == pytest.approx(omega, rel=1e-3)
    assert mode.damping == pytest.approx(zeta, rel=1e-3)
    spec = {"title": "short period", "panels": ["pitch_rate", "alpha", "elevator"], "until": 20.0,
            "fit": "short period"}
    fig = figures.make_figure(r, spec, "Elevator doublet, turbofan")
    axes = fig.axes
    assert axes[0].get_xlim() == (0.0, 20.0)
    assert max(axes[0].lines[0].get_xdata()) <= 20.0
    assert [a.get_ylabel() for a in axes] == ["pitch rate [deg/s]", "angle of attack [deg]",
                                              "tail angle about trim [deg]"]
    texts = [text.get_text() for text in axes[0].texts]
    period = 2 * math.pi / (omega * math.sqrt(1 - zeta ** 2))
    assert texts == [f"fitted short period: 1.400 rad/s, damping 0.350, period {period:.1f} s"]


def test_fit_mode_recovers_a_slow_mode_with_drift_and_refuses_nothing_to_fit():
    t = np.arange(0.0, 330.0, 1.0)
    omega, zeta = 2 * math.pi / 75.0, 0.021
    y = 1.5 * np.exp(-zeta * omega * t) * np.cos(omega * math.sqrt(1 - zeta ** 2) * t) + 0.002 * t
    mode = figures.fit_mode(t, y, (0.06, 0.08, 0.1))
    assert mode.period == pytest.approx(75.0 / math.sqrt(1 - zeta ** 2), rel=1e-6)
    assert mode.damping == pytest.approx(0.021, rel=1e-5)


def test_the_turns_figures_of_merit(tmp_path):
    r, wanted = _turn_results(tmp_path / "turn.csv")
    merit = figures.merits("rate_one_turn", r)
    assert merit["commanded turn rate"] == "3.000 deg/s"
    # the heading ramp from 25 s to 130 s runs at 1.01 x 3 deg/s
    assert merit["steady turn rate (fit, roll-in + 15 s to roll-out)"] == "3.030 deg/s (+1.00 %)"
    assert merit["heading change commanded"] == "360.0 deg"
    assert merit["heading at the end against it"] == "+0.00 deg"
    assert merit["largest overshoot past it"] == "4.00 deg"
    assert merit["largest bank"] == f"{math.degrees(0.68):.1f} deg"
    assert figures.merits("no such flight", r) == {}


def test_the_climbs_figures_of_merit(tmp_path):
    t = np.arange(0.0, 200.0, 0.5)
    h = 11000.0 + np.interp(t, [0.0, 10.0, 130.0, 140.0, 160.0], [0.0, 0.0, 609.6 + 8.0, 609.6 + 3.0, 609.6])
    columns = {"airframe.altitude": h, "airframe.true_airspeed": 230.0 + np.sin(t),
               "airframe.flight_path_angle": np.zeros(t.size),
               "fcs.target_altitude_offset": np.where(t >= 10.0, 609.6, 0.0)}
    merit = figures.merits("step_climb", _write(tmp_path / "c.csv", columns, t,
                                                {"fcs.vertical_speed_limit": 5.08}))
    assert merit["altitude step"] == "609.6 m (2000 ft)"
    # within 5 m from 136 s on (8 m at 130 s, 3 m at 140 s: 5 m at 136 s, a sample)
    assert merit["captured (within 5 m) at"] == "136.0 s"
    assert merit["overshoot"] == "8.00 m (26.2 ft)"
    assert merit["vertical speed limit"] == "5.08 m/s (1000 ft/min)"


def test_draw_writes_every_figure_and_a_summary_page(tmp_path):
    """The catalogue's rate-one turn drawn from synthetic results: its two figures and
    the summary page, whose text holds the figures of merit."""
    r, _ = _turn_results(tmp_path / "rate_one_turn_turbofan.csv")
    flight = flights()["rate_one_turn"]
    result = FlightResult(flight, "turbofan", RunResult("completed", 180.0, output=r.path,
                                                       wall_time=5.0), r.path, [], 6.0, 1.0)
    missing = [name for name in figures.needs(flight.figures)
               if "*" not in name and name not in r]
    assert missing == ["airframe.load_factor"]
    columns = {name: r[name] for name in r.names}
    columns["airframe.load_factor"] = np.ones(r.time.size)
    path = tmp_path / "rate_one_turn_turbofan.h5"
    _write(path, columns, r.time)
    result.output = path
    paths = draw(result, tmp_path)
    assert [p.name for p in paths] == ["rate_one_turn_turbofan_1.png", "rate_one_turn_turbofan_2.png",
                                       "rate_one_turn_turbofan_summary.png"]
    assert all(p.stat().st_size > 10_000 for p in paths)
    page = figures.summary_page("Rate-one turn at 3000 m, turbofan", {"fuel burnt (kg)": 180.0},
                                figures.merits("rate_one_turn", read_results(path)))
    texts = [text.get_text() for text in page.axes[0].texts]
    assert page._suptitle.get_text() == "Rate-one turn at 3000 m, turbofan: figures of merit"
    assert "commanded turn rate" in texts and "3.000 deg/s" in texts
    assert "fuel burnt (kg)" in texts and "180" in texts


def test_figures_of_merit_of_flights_stopped_early_say_so_instead_of_failing(tmp_path):
    r, _ = _turn_results(tmp_path / "turn.csv")
    columns = {name: r[name][:150] for name in r.names}      # 15 s: 5 s of the turn
    short = _write(tmp_path / "short.csv", columns, r.time[:150])
    merit = figures.merits("rate_one_turn", short)
    assert merit["steady turn rate (fit, roll-in + 15 s to roll-out)"] == \
        "none (the turn lasted under 15 s)"
    assert figures.merits("doublet", short) == {"short period": "no fit", "phugoid": "no fit"}
    assert figures.fit_mode(np.arange(5.0), np.ones(5), (1.0,)) is None


def test_a_quantity_that_barely_moves_is_drawn_flat_on_a_readable_axis(tmp_path):
    """A heading held to 1e-14 rad: the axis spans 0.1 deg, not the rounding noise."""
    t = np.arange(0.0, 10.0, 0.5)
    r = _write(tmp_path / "held.csv", {"airframe.yaw": 1e-14 * t}, t)
    axis = figures.make_figure(r, {"title": "h", "panels": ["heading_change"]}, "C").axes[0]
    low, high = axis.get_ylim()
    assert high - low == pytest.approx(0.1) and low < 0.0 < high
