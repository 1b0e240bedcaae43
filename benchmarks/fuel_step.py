"""Benchmark (not a test): one FuelSystem.fmu communication step of 20 ms through fmpy.

Builds the FMU and times, per step, what a master does: set the inputs (fuel demands,
specific force, fuel temperature), doStep, get the outputs (fuel mass properties,
supplies, volume, density, tank masses). Two cases: inputs re-set to the same values
each step (steady cruise: only the burning tanks change), and the specific force varied
slightly each step (every tank's mass properties recomputed). The precomputed mode is
compared with the target of issue 8 (80 us); the exact mode's cost is printed too. CPU
time per step, best of several repeats, with the median.

    python benchmarks/fuel_step.py [--steps 3000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time

from fmus.toolkit.build import build_fmu
from orchestrator.fmu import FmuInstance

TARGET_US = 80.0
STEP = 0.02
INPUTS = ("fuel_demand_1", "fuel_demand_2", "accel_x", "accel_y", "accel_z", "fuel_temperature")


def time_steps(fmu, precomputed: bool, varied: bool, steps: int, repeats: int) -> list[float]:
    instance = FmuInstance(fmu, f"bench{int(precomputed)}{int(varied)}")
    slave = instance.slave
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setBoolean(instance.vr("precomputed"), [precomputed])
    slave.exitInitializationMode()
    inputs = instance.vr(*INPUTS)
    starts = instance.get(*INPUTS)
    outputs = [v.valueReference for v in instance.model_description.modelVariables
               if v.causality == "output"]
    set_real, get_real, do_step = slave.setReal, slave.getReal, slave.doStep
    t = 0.0
    results = []
    for repeat in range(repeats + 1):        # the first is a warm-up
        start = time.process_time()
        for k in range(steps):
            values = list(starts)
            if varied:
                values[2] += 1e-3 * ((k % 7) - 3)
            set_real(inputs, values)
            do_step(t, STEP)
            get_real(outputs)
            t += STEP
        if repeat:
            results.append((time.process_time() - start) / steps * 1e6)
    slave.terminate()
    instance.free()
    return results


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    status = 0
    with tempfile.TemporaryDirectory() as folder:
        fmu = build_fmu("fmus.fuel.fmu:FuelSystemSlave", folder)
        print(f"FuelSystem.fmu (7 tanks), set inputs + doStep + get outputs at h = 20 ms, CPU us per step")
        print(f"{'mode':<13}{'specific force':<16}{'best':>8}{'median':>9}{'target':>8}")
        for precomputed in (True, False):
            for varied in (False, True):
                steps = args.steps if precomputed else max(20, args.steps // 100)
                times = time_steps(fmu, precomputed, varied, steps, args.repeats)
                best = min(times)
                target = f"{TARGET_US:>8.0f}" if precomputed else f"{'-':>8}"
                verdict = ""
                if precomputed:
                    verdict = "  ok" if best <= TARGET_US else "  SLOWER than target"
                    status |= best > TARGET_US
                print(f"{'precomputed' if precomputed else 'exact':<13}"
                      f"{'varied' if varied else 'steady':<16}{best:>8.1f}"
                      f"{statistics.median(times):>9.1f}{target}{verdict}")
    return int(status)


if __name__ == "__main__":
    raise SystemExit(main())
