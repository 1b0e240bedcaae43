"""Benchmark (not a test): the whole aircraft in cruise, real-time factor and where the time goes.

Flies the turbofan system (ssp/generic_transport_turbofan.ssp: Airframe, 2 x Turbofan,
FuelSystem, Structure, FlightControl) in the cruise at a 20 ms communication step with
this master (Gauss-Seidel), and prints the real-time factor beside the targets of issue 10
(at least 30x, target 100x), then the CPU time per macro step spent in each FMU's calls
(set inputs, doStep, get outputs) against the master's own. CPU time is what the run
costs when other jobs share the cores; the wall-clock figure is printed too.

The real-time factor comes from a run of ``--seconds`` without instrumentation. The
split per FMU comes from a second run of the same length with every FMU call wrapped in
a timer; the timer's own cost inside the measured interval (calibrated on an empty call)
is taken off each FMU's share, and the master's own work is what remains of the
uninstrumented run's CPU time per step. Last, the same steps with every FMU call replaced
by a no-op give the master's own work alone.

The floor it is compared with is measured in the same run: a bare pythonfmu
setReal(10) + doStep + getReal(10) (``benchmarks/timing.py``), timed before and after the
flight; the whole macro step is printed in those bare steps beside issue 20's target (at
most 10), a figure that holds on any machine, and the real-time factor beside its 100x.

``--single-rate`` steps every unit at the macro step, ignoring the system's multirate
defaults (the units' ``step_multiple``).

``--build`` flies units built from this checkout (into a temporary folder, then trimmed
as ``aerofmu ssp`` would) instead of the FMUs embedded in the checked-in archive, so a
change to a unit is measured before the archives are regenerated; ``--fmus DIR`` flies
units built before into DIR (``aerofmu build``), e.g. to compare two versions.

    python benchmarks/aircraft_cruise.py [--seconds 120] [--engine turbofan] [--build | --fmus DIR]
"""

from __future__ import annotations

import argparse
import collections
import statistics
import tempfile
import time
from pathlib import Path

from timing import CLOCK, BareStep

from orchestrator.aircraft.flights import OPTIONS
from orchestrator.aircraft.systems import aircraft_system, build_units, started_system, system_path
from orchestrator.master import Master, MasterOptions
from orchestrator.products import ensure_built
from orchestrator.ssp import load_system

MINIMUM, TARGET = 30.0, 100.0
BARE_TARGET = 10.0   #: issue 20: the whole macro step in at most 10 bare pythonfmu steps
STEP = 0.02
CALLS = ("advance", "do_step", "set_inputs", "read_outputs")


def _instrument(master: Master, spent: collections.Counter, calls: collections.Counter) -> None:
    for c in master.components.values():
        for method in CALLS:
            call = getattr(c, method)

            def timed(*a, _call=call, _name=c.name, **k):
                start = CLOCK()
                try:
                    return _call(*a, **k)
                finally:
                    spent[_name] += CLOCK() - start
                    calls[_name] += 1
            setattr(c, method, timed)


def _timer_cost(repeats: int = 20000) -> float:
    """CPU seconds the wrapper adds inside its own measured interval, per call."""
    spent, calls = collections.Counter(), collections.Counter()

    def empty(*_a):
        return None

    def timed(*a, _call=empty, _name="x"):
        start = CLOCK()
        try:
            return _call(*a)
        finally:
            spent[_name] += CLOCK() - start
            calls[_name] += 1
    for _ in range(repeats):
        timed(0.0)
    return spent["x"] / repeats


def _run(master: Master, steps: int) -> tuple[float, float]:
    wall, cpu = time.perf_counter(), CLOCK()
    for _ in range(steps):
        master.step()
    return time.perf_counter() - wall, CLOCK() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=120.0, help="simulated seconds timed")
    parser.add_argument("--engine", default="turbofan", choices=("turbofan", "turbojet"))
    parser.add_argument("--extrapolation", type=int, default=OPTIONS.extrapolation, choices=(0, 1),
                        help="the flights' default: 1")
    parser.add_argument("--build", action="store_true",
                        help="fly units built from this checkout, not the archive's")
    parser.add_argument("--fmus", type=Path, help="fly the units built in this folder")
    parser.add_argument("--single-rate", action="store_true",
                        help="every unit at the macro step (not the system's multirate defaults)")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory(prefix="aerofmu_bench_") as scratch:
        if args.build or args.fmus:
            folder = args.fmus or build_units(Path(scratch))
            system = started_system(aircraft_system(args.engine, folder))
        else:
            ensure_built(notice=print)          # ssp/ archives are build products
            system = load_system(system_path(args.engine))
        bare = BareStep(scratch)
        floor = [bare.measure()]
        master = Master(system, MasterOptions(algorithm="gauss-seidel", step_size=STEP,
                                              extrapolation=args.extrapolation,
                                              multirate=not args.single_rate))
        master.initialize()
        for _ in range(100):          # warm-up: first calls, caches
            master.step()
        steps = int(round(args.seconds / STEP))
        wall, cpu = _run(master, steps)
        floor.append(bare.measure())
        spent, calls = collections.Counter(), collections.Counter()
        _instrument(master, spent, calls)
        _run(master, steps)
        for c in master.components.values():   # the master alone: every FMU call a no-op
            c.set_inputs = c.read_outputs = lambda _t: None
            c.do_step = c.advance = lambda _t, _h: None
        alone = min(_run(master, steps)[1] for _ in range(3))
        master.close()
        bare.close()
    timer = _timer_cost()
    bare_us = statistics.mean(floor)

    simulated = steps * STEP
    source = (f"units from {args.fmus}" if args.fmus else
              "units built from this checkout" if args.build else "the archive's FMUs")
    print(f"whole aircraft ({args.engine}, {source}), cruise, {simulated:.0f} s simulated "
          f"at {STEP * 1e3:.0f} ms")
    factor = simulated / cpu
    print(f"  real-time factor (CPU time):  {factor:7.1f} x   (at least {MINIMUM:.0f} x, "
          f"target {TARGET:.0f} x)   {'met' if factor >= TARGET else 'minimum met' if factor >= MINIMUM else 'NOT met'}")
    print(f"  real-time factor (wall time): {simulated / wall:7.1f} x")
    ratio = cpu / steps * 1e6 / bare_us
    print(f"  whole step in bare pythonfmu steps: {ratio:7.1f}     (target at most {BARE_TARGET:.0f})   "
          f"{'met' if ratio <= BARE_TARGET else 'NOT met'}; bare setReal(10) + doStep + getReal(10) "
          f"{bare_us:.1f} us in this run ({floor[0]:.1f} before the flight, {floor[1]:.1f} after)")
    print(f"  CPU time per macro step: {cpu / steps * 1e6:7.0f} us; split (a second, "
          f"instrumented run, less the timer's {timer * 1e6:.1f} us per call):")
    own = {name: max(0.0, seconds - timer * calls[name]) / steps for name, seconds in spent.items()}
    for name, seconds in sorted(own.items(), key=lambda item: -item[1]):
        print(f"    {name:10s} {seconds * 1e6:7.0f} us  ({calls[name] / steps:.1f} calls)")
    print(f"    {'master':10s} {(cpu / steps - sum(own.values())) * 1e6:7.0f} us  (the rest: its own work, "
          f"the calls' Python frames, caches)")
    print(f"  the master alone, every FMU call a no-op: {alone / steps * 1e6:.0f} us per macro step")


if __name__ == "__main__":
    main()
