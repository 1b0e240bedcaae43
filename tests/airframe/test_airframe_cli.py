"""The ``aerofmu airframe`` commands: each prints its table and writes its figures."""

from __future__ import annotations

import argparse

import pytest

from fmus.airframe.cli import register


def run(*argv):
    parser = argparse.ArgumentParser(prog="aerofmu")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(list(argv))
    return args.run(args)


@pytest.mark.parametrize("command, figures", [
    ("trim", ()), ("stability", ()), ("drag-curve", ("drag_curve.png",)),
    ("performance", ("performance.png",)), ("modes", ("modes_speed.png", "modes_altitude.png")),
])
def test_command_prints_and_writes_its_figures(command, figures, tmp_path, capsys):
    speeds = ("--points", "5") if command in ("drag-curve", "performance") else ()
    assert run("airframe", command, "--out", str(tmp_path), *speeds) == 0
    printed = capsys.readouterr().out
    assert printed.strip()
    for name in figures:
        assert (tmp_path / name).stat().st_size > 10_000
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_trim_in_a_6dof_climbing_turn(capsys):
    assert run("airframe", "trim", "--dof", "6", "--bank", "25", "--flight-path-angle", "2") == 0
    printed = capsys.readouterr().out
    residual = float(printed.strip().splitlines()[-1].split()[-1])
    assert residual < 1e-9


def test_another_aircraft_by_its_data_file_alone(tmp_path, capsys):
    from fmus.airframe.aircraft import DATA_FILE
    text = DATA_FILE.read_text(encoding="utf-8")
    original = 'wing_area = { value = 180.0,'
    assert original in text
    other = tmp_path / "bigger_wing.toml"
    other.write_text(text.replace(original, 'wing_area = { value = 216.0,'), encoding="utf-8")
    alphas = []
    for data in (DATA_FILE, other):
        assert run("airframe", "trim", "--data", str(data)) == 0
        line = next(l for l in capsys.readouterr().out.splitlines() if l.strip().startswith("alpha"))
        alphas.append(float(line.split()[1]))
    # 1.2 x the wing area at the same weight: the wing-body lift coefficient falls to ~1/1.2
    zero_lift = -2.0
    assert (alphas[1] - zero_lift) / (alphas[0] - zero_lift) == pytest.approx(1 / 1.2, rel=0.03)


@pytest.mark.parametrize("altitude, speed", [("11000", "110"), ("0", "40")])
def test_trim_beyond_stall_is_refused_naming_the_limit(altitude, speed, capsys):
    # C_L = W / (q S) is 2.5 at 110 m/s, 11 km and 5.6 at 40 m/s at sea level: both far
    # beyond C_Lmax 1.40, where the linear model used to trim at alpha 24-72 deg
    from orchestrator.cli import main

    assert main(["airframe", "trim", "--altitude", altitude, "--airspeed", speed]) == 2
    message = capsys.readouterr().err
    assert message.startswith("aerofmu airframe trim: no trim at ") and message.count("\n") == 1
    assert "beyond stall" in message and "C_Lmax 1.400" in message
    assert "cl_max_clean" in message and "alpha_stall" in message
    assert main(["airframe", "modes", "--altitude", altitude, "--airspeed", speed]) == 2


def test_drag_curve_flags_speeds_beyond_stall(tmp_path, capsys):
    assert run("airframe", "drag-curve", "--out", str(tmp_path), "--from-speed", "120",
               "--to-speed", "240", "--points", "3") == 0
    printed = capsys.readouterr().out
    rows = [line for line in printed.splitlines()
            if line.split()[:1] in (["120.0"], ["180.0"], ["240.0"]) and "m/s" not in line]
    assert len(rows) == 3 and "BEYOND STALL" in rows[0] and "BEYOND STALL" not in rows[1]
    assert "120.0 m/s is beyond stall" in printed
    # the optimal CG (4.82-4.84) lies aft of the envelope and of the neutral point: said so
    assert "WARNING: h_D lies outside the CG envelope" in printed


def test_trim_with_no_fuel_runs_at_the_zero_fuel_mass(capsys):
    # `--fuel-mass 0` used to end in a traceback (no tank to combine)
    assert run("airframe", "trim", "--fuel-mass", "0") == 0
    printed = capsys.readouterr().out
    assert "mass 75000 kg" in printed                 # empty 55 t + payload 20 t
