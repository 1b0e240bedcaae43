"""Benchmark (not a test): per-step cost of an engine running and windmilling (issue 18).

Each engine alone (the engine system, no FMI), started at the default cruise (11 000 m,
Mach 0.78, half the trim thrust, typical bleed and offtake): 10 s running, then the fuel
cut (fuel_supply 0) and 10 s to run down, then 20 s windmilling. Prints the CPU time per
20 ms step (step + outputs, best of repeats) running and windmilling, the ROS2 steps per
communication step (halving shows there) and the windmilling spool speeds; target: a
windmilling engine costs no more per step than a running one (ratio <= 1.3).

    python benchmarks/engine_windmill.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import time

from fmus.engine.analysis import system_for
from fmus.engine.fmu import cruise_start
from fmus.engine.turbofan import Turbofan
from fmus.engine.turbojet import Turbojet

H = 0.02
ENGINES = {"turbojet": Turbojet, "turbofan": Turbofan}


def per_step(system, seconds, repeats):
    """(best CPU us per step, ROS2 steps per communication step) over ``seconds``."""
    solver = system._solver
    calls = [0]
    step = solver.step

    def counted(*args, **kwargs):
        calls[0] += 1
        return step(*args, **kwargs)

    solver.step = counted
    best, n = float("inf"), round(seconds / H)
    state = (list(system.u), system.lit)
    for _ in range(repeats):
        system.u, system.lit = list(state[0]), state[1]
        calls[0] = 0
        c0 = time.process_time()
        for _ in range(n):
            system.step(H)
            system.outputs()
        best = min(best, (time.process_time() - c0) / n * 1e6)
    solver.step = step
    return best, calls[0] / n


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    status = 0
    print(f"{'engine':<10}{'running us':>11}{'windmill us':>12}{'ratio':>7}{'ROS2/step':>16}  windmilling NH, NL")
    for name, engine_class in ENGINES.items():
        p, t, mach, throttle, _, bleed, offtake = cruise_start(engine_class, f"{name}.toml")
        system = system_for(name)
        system.set_inputs(p, t, mach, throttle, 1.0, 0.0, bleed, offtake)
        system.trim()
        system.outputs()
        running, running_calls = per_step(system, 10.0, args.repeats)
        system.set_inputs(p, t, mach, throttle, 0.0, 0.0, bleed, offtake)
        for _ in range(round(10.0 / H)):
            system.step(H)
        system.outputs()
        windmill, windmill_calls = per_step(system, 20.0, args.repeats)
        y = system.state
        ratio = windmill / running
        status |= ratio > 1.3
        print(f"{name:<10}{running:>11.1f}{windmill:>12.1f}{ratio:>7.2f}{running_calls:>8.2f}/{windmill_calls:<7.2f}"
              f"  {y[system.engine.hp_speed_index]:.4f}, {y[system.engine.speed_index]:.4f}"
              f"{'' if ratio <= 1.3 else '  windmilling dearer than the target 1.3'}")
    return status


if __name__ == "__main__":
    raise SystemExit(main())
