"""The ``aerofmu`` command line."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

REPO_SSP = Path(__file__).resolve().parent.parent / "ssp"


def _build(args) -> int:
    from fmus.registry import UNITS
    from fmus.toolkit.build import BuildError, build_fmu

    wanted = args.units or list(UNITS)
    unknown = [name for name in wanted if name not in UNITS]
    if unknown:
        print(f"aerofmu build: unknown unit(s) {', '.join(unknown)}; "
              f"known: {', '.join(UNITS) or 'none yet'}", file=sys.stderr)
        return 2
    status = 0
    for name in wanted:
        try:
            path = build_fmu(UNITS[name], args.out)
            print(f"built {path}")
        except BuildError as exc:
            print(f"aerofmu build: {exc}", file=sys.stderr)
            status = 1
    if not wanted:
        print("aerofmu build: no units are registered yet (fmus/registry.py)")
    return status


def _ssp(args) -> int:
    from fmus.toolkit.contract import write_signal_dictionaries

    from .ssp import generate_all

    for path in write_signal_dictionaries(Path(args.dir) / "signals"):
        print(f"wrote {path}")
    for path in generate_all(Path(args.dir)):
        print(f"wrote {path}")
    return 0


def _key_values(items: list[str], what: str) -> dict[str, str]:
    pairs = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"aerofmu: {what} {item!r} must be NAME=VALUE")
        pairs[key] = value
    return pairs


def _number(text: str) -> float | int | bool | str:
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text.lower(), text)


def _run(args) -> int:
    import json
    import logging

    from .master import MasterOptions
    from .run import load, simulate
    from .system import SystemDefinitionError

    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        system = load(args.system)
        options = MasterOptions(
            algorithm=args.algorithm, step_size=args.step,
            adaptive=args.adaptive, rtol=args.rtol, atol=args.atol,
            extrapolation=args.extrapolation, newton=args.newton, relaxation=args.relaxation,
            max_iterations=args.max_iterations)
        result = simulate(
            system, stop_time=args.stop_time, options=options,
            parameters={k: _number(v) for k, v in _key_values(args.param, "--param").items()},
            scenario=args.scenario, replace=_key_values(args.replace, "--replace"),
            output=args.output, record=args.record, decimation=args.decimation,
            checkpoint_at=args.checkpoint_at or [], checkpoint_dir=args.checkpoint_dir,
            resume=args.resume, progress=None if args.progress else False)
    except SystemDefinitionError as exc:
        print(f"aerofmu run: {exc}", file=sys.stderr)
        return 2
    print(result.summary())
    if args.report:
        Path(args.report).write_text(json.dumps(
            {"status": result.status, "time": result.time, "reason": result.reason,
             "wall_time": result.wall_time, **result.report}, indent=2, default=str))
    return 0 if result.ok else 1


def _check_swap(args) -> int:
    from .run import load
    from .swap import check_swap
    from .system import SystemDefinitionError

    status = 0
    try:
        system = load(args.system)
        for component, fmu in _key_values(args.swaps, "swap").items():
            report = check_swap(system, component, fmu)
            print(report.text())
            status = status or (0 if report.compatible else 1)
    except SystemDefinitionError as exc:
        print(f"aerofmu check-swap: {exc}", file=sys.stderr)
        return 2
    return status


def _add_run(commands) -> None:
    from .master import ALGORITHMS

    run = commands.add_parser("run", help="run a system (an .ssp archive or an SSP folder)")
    run.add_argument("system", help="the .ssp archive, SSP folder or .ssd file")
    run.add_argument("--stop-time", type=float, help="end of the run in s (default: the system's)")
    run.add_argument("--step", type=float, help="macro step in s (default: the system's, else 0.01)")
    run.add_argument("--algorithm", choices=ALGORITHMS, default="gauss-seidel")
    run.add_argument("--adaptive", action="store_true", help="adaptive macro step (needs FMU states)")
    run.add_argument("--rtol", type=float, default=1e-3, help="relative coupling-error tolerance")
    run.add_argument("--atol", type=float, default=1e-6, help="absolute coupling-error tolerance")
    run.add_argument("--extrapolation", type=int, choices=(0, 1), default=0,
                     help="input extrapolation order (0 hold, 1 linear)")
    run.add_argument("--newton", action="store_true", help="iterative coupling by Newton's method")
    run.add_argument("--relaxation", type=float, default=1.0, help="fixed-point relaxation factor")
    run.add_argument("--max-iterations", type=int, default=20)
    run.add_argument("--param", action="append", metavar="COMPONENT.NAME=VALUE",
                     help="set a parameter or start value (repeatable)")
    run.add_argument("--scenario", help="scenario file (orchestrator/README_runs.md)")
    run.add_argument("--replace", action="append", metavar="COMPONENT=FMU",
                     help="swap a component's FMU, after checking its ports (repeatable)")
    run.add_argument("--output", help="results file (.csv, .h5)")
    run.add_argument("--record", action="append", metavar="PATTERN",
                     help="variables to record, glob patterns like 'airframe.*' (default: all outputs)")
    run.add_argument("--decimation", type=int, default=1, help="record every N-th step")
    run.add_argument("--checkpoint-at", type=float, nargs="+", metavar="T",
                     help="save checkpoints at these times")
    run.add_argument("--checkpoint-dir", default="checkpoints", help="folder for checkpoints")
    run.add_argument("--resume", help="continue from a checkpoint file")
    run.add_argument("--report", help="write the run report as JSON")
    run.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    run.set_defaults(run=_run)


def main(argv: list[str] | None = None) -> int:
    from fmus import __version__

    parser = argparse.ArgumentParser(prog="aerofmu", description=__doc__)
    parser.add_argument("--version", action="version", version=f"aerofmu {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)

    build = commands.add_parser("build", help="build the units' FMUs")
    build.add_argument("units", nargs="*", help="unit names (default: all)")
    build.add_argument("--out", default="dist", help="output folder (default: dist/)")
    build.set_defaults(run=_build)

    ssp = commands.add_parser("ssp", help="regenerate the files in ssp/ from their sources")
    ssp.add_argument("--dir", default=str(REPO_SSP), help="the ssp/ folder to write")
    ssp.set_defaults(run=_ssp)

    _add_run(commands)
    from .plot import register as register_plot
    register_plot(commands)
    from .doctor import register as register_doctor
    register_doctor(commands)
    from fmus.registry import ANALYSIS_COMMANDS
    for module in ANALYSIS_COMMANDS:
        importlib.import_module(module).register(commands)
    swap = commands.add_parser("check-swap", help="check that FMUs can replace components of a system")
    swap.add_argument("system", help="the .ssp archive, SSP folder or .ssd file")
    swap.add_argument("swaps", nargs="+", metavar="COMPONENT=FMU")
    swap.set_defaults(run=_check_swap)

    args = parser.parse_args(argv)
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
