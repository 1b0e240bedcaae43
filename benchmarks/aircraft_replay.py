"""Benchmark (not a test): each unit of the whole aircraft alone, under the cruise's own inputs.

Flies the turbofan system in the cruise at 20 ms (Gauss-Seidel, extrapolated inputs, as
``aerofmu fly``) for ``--seconds``, recording every FMI call the master makes on each
component: the inputs it sets, its doSteps and the outputs it reads back. Then, for each
component, a fresh instance of the system is initialised and that component's calls are
replayed on it alone, timed (CPU time per macro step, best of ``--repeats``), and the
outputs it returns are compared with those of the coupled run: "bit-identical" says the
replayed unit computes what it computed in the system, so a faster unit can be checked
against a recording of the old one (``--record FILE`` to save, ``--against FILE`` to
compare; meaningful while the other units still compute what they did, so that the
recorded inputs are the same).
Unlike ``aircraft_cruise.py`` no timer wraps the calls, and the unit runs with its own
caches warm, so these figures are the units' floor, about 20-40 % below their share in
the coupled run.

    python benchmarks/aircraft_replay.py [--seconds 30] [--build] [--units airframe fuel]
                                         [--record FILE | --against FILE]
"""

from __future__ import annotations

import argparse
import pickle
import tempfile
import time
from pathlib import Path

import numpy as np

from orchestrator.aircraft.flights import OPTIONS
from orchestrator.aircraft.systems import aircraft_system, build_units, started_system, system_path
from orchestrator.master import Master
from orchestrator.products import ensure_built
from orchestrator.ssp import load_system

STEP = 0.02


def record(system, steps: int) -> dict[str, list]:
    """Every component's calls over ``steps`` macro steps: ("set", inputs), ("step", t, h),
    ("get", outputs)."""
    master = Master(system, OPTIONS)
    master.initialize()
    calls = {name: [] for name in master.components}
    for c in master.components.values():
        log, set_inputs, do_step, read_outputs = calls[c.name], c.set_inputs, c.do_step, c.read_outputs

        def logged_set(t, _c=c, _log=log, _call=set_inputs):
            _log.append(("set", master.U[_c.inputs].copy()))
            _call(t)

        def logged_step(t, h, _log=log, _call=do_step):
            _log.append(("step", t, h))
            _call(t, h)

        def logged_get(t, _c=c, _log=log, _call=read_outputs):
            _call(t)
            _log.append(("get", master.Y[_c.outputs].copy()))
        c.set_inputs, c.do_step, c.read_outputs = logged_set, logged_step, logged_get
    for _ in range(steps):
        master.step()
    master.close()
    return calls


def replay(system, name: str, calls: list) -> tuple[float, np.ndarray, list[str]]:
    """CPU seconds of the component's calls replayed alone, the outputs it returned and
    their names."""
    master = Master(system, OPTIONS)
    try:
        master.initialize()
        c = master.components[name]
        U, Y, inputs, outputs = master.U, master.Y, c.inputs, c.outputs
        got = []
        start = time.process_time()
        for call in calls:
            if call[0] == "set":
                U[inputs] = call[1]
                c.set_inputs(0.0)
            elif call[0] == "step":
                c.do_step(call[1], call[2])
            else:
                c.read_outputs(0.0)
                got.append(Y[outputs].copy())
        return time.process_time() - start, np.array(got), c.output_names
    finally:
        master.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated seconds recorded")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--build", action="store_true",
                        help="units built from this checkout, not the archive's")
    parser.add_argument("--units", nargs="*", help="components to replay (default: all)")
    parser.add_argument("--record", type=Path, help="save the coupled run's outputs here")
    parser.add_argument("--against", type=Path,
                        help="compare the replayed outputs with a run saved by --record")
    args = parser.parse_args()
    steps = int(round(args.seconds / STEP))
    with tempfile.TemporaryDirectory(prefix="aerofmu_replay_") as scratch:
        if args.build:
            system = started_system(aircraft_system("turbofan", build_units(Path(scratch))))
        else:
            ensure_built(notice=print)          # ssp/ archives are build products
            system = load_system(system_path("turbofan"))
        calls = record(system, steps)
        reference = {name: np.array([c[1] for c in log if c[0] == "get"]) for name, log in calls.items()}
        if args.record:
            args.record.write_bytes(pickle.dumps(reference))
        if args.against:
            reference = pickle.loads(args.against.read_bytes())
        print(f"whole aircraft (turbofan), cruise: each unit's calls of {steps} macro steps "
              f"replayed alone, CPU us per macro step (best of {args.repeats})")
        print(f"  {'unit':10s} {'calls':>5s} {'best':>7s} {'median':>7s}   outputs against "
              f"{'the saved run' if args.against else 'the coupled run'}")
        for name in args.units or list(calls):
            times = []
            for _ in range(args.repeats):
                seconds, got, names = replay(system, name, calls[name])
                times.append(seconds / steps * 1e6)
            ref = reference[name]
            if got.shape != ref.shape:
                verdict = f"not comparable (shapes {got.shape} and {ref.shape})"
            elif np.array_equal(got, ref):
                verdict = "bit-identical"
            else:
                difference = np.abs(got - ref).max(axis=0)
                worst = int(np.argmax(difference / np.maximum(np.abs(ref).max(axis=0), 1e-300)))
                verdict = (f"differs: most in {names[worst]}, by {difference[worst]:.3g} "
                           f"(largest |value| {np.abs(ref[:, worst]).max():.3g})")
            print(f"  {name:10s} {len(calls[name]) / steps:5.0f} {min(times):7.1f} "
                  f"{sorted(times)[len(times) // 2]:7.1f}   {verdict}")


if __name__ == "__main__":
    main()
