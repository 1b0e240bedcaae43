"""Benchmark (not a test): the whole aircraft in cruise, real-time factor and where the time goes.

Flies the turbofan system (ssp/generic_transport_turbofan.ssp: Airframe, 2 x Turbofan,
FuelSystem, Structure, FlightControl) in the cruise at a 20 ms communication step with
this master (Gauss-Seidel), and prints the real-time factor beside the targets of issue 10
(at least 30x, target 100x), then the CPU time per macro step spent in each FMU's calls
(set inputs, doStep, get outputs) against the master's own. CPU time is what the run
costs when other jobs share the cores; the wall-clock figure is printed too.

    python benchmarks/aircraft_cruise.py [--seconds 120] [--engine turbofan]
"""

from __future__ import annotations

import argparse
import collections
import time

from orchestrator.aircraft.flights import OPTIONS
from orchestrator.aircraft.systems import system_path
from orchestrator.master import Master, MasterOptions
from orchestrator.ssp import load_system

MINIMUM, TARGET = 30.0, 100.0
STEP = 0.02


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=120.0, help="simulated seconds timed")
    parser.add_argument("--engine", default="turbofan", choices=("turbofan", "turbojet"))
    parser.add_argument("--extrapolation", type=int, default=OPTIONS.extrapolation, choices=(0, 1),
                        help="the flights' default: 1")
    args = parser.parse_args()

    system = load_system(system_path(args.engine))
    master = Master(system, MasterOptions(algorithm="gauss-seidel", step_size=STEP,
                                          extrapolation=args.extrapolation))
    master.initialize()
    spent = collections.Counter()
    for c in master.components.values():
        for method in ("advance", "do_step", "set_inputs", "read_outputs"):
            call = getattr(c, method)

            def timed(*a, _call=call, _name=c.name, **k):
                start = time.process_time()
                try:
                    return _call(*a, **k)
                finally:
                    spent[_name] += time.process_time() - start
            setattr(c, method, timed)
    for _ in range(100):          # warm-up: first calls, caches
        master.step()
    spent.clear()
    steps = int(round(args.seconds / STEP))
    wall, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        master.step()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    master.close()

    simulated = steps * STEP
    print(f"whole aircraft ({args.engine}), cruise, {simulated:.0f} s simulated at {STEP * 1e3:.0f} ms")
    print(f"  real-time factor (CPU time):  {simulated / cpu:7.1f} x   (at least {MINIMUM:.0f} x, "
          f"target {TARGET:.0f} x)   {'met' if simulated / cpu >= MINIMUM else 'NOT met'}")
    print(f"  real-time factor (wall time): {simulated / wall:7.1f} x")
    print(f"  CPU time per macro step: {cpu / steps * 1e6:7.0f} us")
    in_fmus = sum(spent.values())
    for name, seconds in spent.most_common():
        print(f"    {name:10s} {seconds / steps * 1e6:7.0f} us")
    print(f"    {'master':10s} {(cpu - in_fmus) / steps * 1e6:7.0f} us  (its own work)")


if __name__ == "__main__":
    main()
