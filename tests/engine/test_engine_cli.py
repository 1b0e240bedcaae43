"""The ``aerofmu engine`` commands: each prints its table and writes its figure."""

from __future__ import annotations

import argparse

import pytest

from fmus.engine.cli import register


def run(*argv):
    parser = argparse.ArgumentParser(prog="aerofmu")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(list(argv))
    return args.run(args)


@pytest.mark.parametrize("engine", ["turbojet", "turbofan"])
@pytest.mark.parametrize("command, extra, figure", [
    ("design", (), None),
    ("operating-line", ("--points", "3"), "{engine}_operating_line_throttle.png"),
    ("operating-line", ("--points", "3", "--along", "mach"), "{engine}_operating_line_mach.png"),
    ("transient", ("--duration", "4"), "{engine}_transient.png"),
    ("map", (), "{engine}_compressor_map.png"),
])
def test_command_prints_and_writes_its_figure(engine, command, extra, figure, tmp_path, capsys):
    assert run("engine", command, "--engine", engine, "--out", str(tmp_path), *extra) == 0
    printed = capsys.readouterr().out
    assert printed.strip()
    if figure:
        path = tmp_path / figure.format(engine=engine)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_design_prints_the_station_table_with_a_zero_residual(capsys):
    assert run("engine", "design", "--engine", "turbojet") == 0
    lines = capsys.readouterr().out.splitlines()
    residual = float(lines[1].rsplit(" ", 1)[-1])
    assert residual < 1e-9
    station_3 = next(line for line in lines if line.split()[:1] == ["3"])
    assert float(station_3.split()[3]) == pytest.approx(1450.0)   # T03 = turbine inlet temperature
