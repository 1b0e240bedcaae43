"""Toolkit overhead: setReal(10) + doStep + getReal(10) through the aerofmu toolkit versus
a bare pythonfmu slave doing the same copy. Target (issue 2): at most 1.3x the bare cost.

Both FMUs are driven through fmpy's FMU2Slave in this process, in alternating rounds, so
machine noise affects both alike; the median of the rounds is printed, in CPU time
(``benchmarks/timing.py``, the loop every benchmark shares).

    python benchmarks/toolkit_overhead.py [--calls 20000] [--rounds 7]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from benchmarks.timing import bare_fmu, step_loop_us  # noqa: E402
from fmus.toolkit.build import build_fmu  # noqa: E402
from orchestrator.fmu import FmuInstance  # noqa: E402

TARGET = 1.3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="aerofmu_bench_") as folder:
        toolkit_fmu = build_fmu(f"{HERE / 'units' / 'passthrough.py'}:PassThroughSlave", folder)
        toolkit, bare = FmuInstance(toolkit_fmu, "toolkit"), FmuInstance(bare_fmu(folder), "bare")
        for instance in (toolkit, bare):
            instance.initialize()
            step_loop_us(instance, 1000)  # warm-up
        rounds = {"toolkit": [], "bare": []}
        for _ in range(args.rounds):
            rounds["bare"].append(step_loop_us(bare, args.calls))
            rounds["toolkit"].append(step_loop_us(toolkit, args.calls))
        for instance in (toolkit, bare):
            instance.slave.terminate()
            instance.free()
    bare_us = statistics.median(rounds["bare"])
    toolkit_us = statistics.median(rounds["toolkit"])
    ratios = [t / b for t, b in zip(rounds["toolkit"], rounds["bare"])]
    print(f"setReal(10) + doStep + getReal(10), median of {args.rounds} rounds x {args.calls} calls")
    print(f"  bare pythonfmu slave : {bare_us:7.2f} us")
    print(f"  aerofmu toolkit      : {toolkit_us:7.2f} us")
    print(f"  ratio toolkit/bare   : {statistics.median(ratios):7.3f}  "
          f"(min {min(ratios):.3f}, max {max(ratios):.3f})   target <= {TARGET}")


if __name__ == "__main__":
    main()
