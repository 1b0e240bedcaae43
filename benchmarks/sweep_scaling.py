"""Study scaling (issue 22): 16 runs of a 60 s trimmed cruise of the whole aircraft, as a
plain loop of the same tasks in this process, then as a study on a LocalCluster of 1 and
of 2 one-thread workers. Target: 2 workers at least 1.8x faster than 1 on 2 cores; the
per-run overhead of Dask (cluster start, scattering the archive, the task round trips,
the HDF5 coming back) against the plain loop is printed beside it. Wall times: the
machine's load (printed) moves them; compare the columns of one session.

    python benchmarks/sweep_scaling.py [--runs 16] [--seconds 60]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import textwrap
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from orchestrator.study import load_study, run_study  # noqa: E402
from orchestrator.study.designs import cases  # noqa: E402
from orchestrator.study.runner import jobs, prepare  # noqa: E402
from orchestrator.study.task import Blob, run_case  # noqa: E402

TARGET = 1.8


def study_file(folder: Path, runs: int, seconds: float) -> Path:
    payloads = [16000.0 + 8000.0 * k / max(1, runs - 1) for k in range(runs)]
    path = folder / "scaling.toml"
    path.write_text(textwrap.dedent(f"""\
        [study]
        name = "scaling"
        flight = "cruise"
        stop_time = {seconds}

        [inputs."airframe.payload_mass"]
        values = {payloads}

        [outputs."fuel flow (kg/s)"]
        signal = ["engine_1.fuel_flow", "engine_2.fuel_flow"]
        stat = "mean"
        """))
    return path


def plain_loop(path: Path) -> float:
    """The study's tasks one after another in this process, no Dask."""
    study = load_study(path)
    prepared = prepare(study)
    archive, data = Blob.of(prepared.archive)
    started = time.perf_counter()
    for job in jobs(study, prepared, cases(study), archive, None):
        row = run_case(job, data)
        assert row["status"] == "completed", row["reason"]
    return time.perf_counter() - started


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=16)
    parser.add_argument("--seconds", type=float, default=60.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="aerofmu_sweep_bench_") as scratch:
        folder = Path(scratch)
        path = study_file(folder, args.runs, args.seconds)
        print(f"{args.runs} runs of a {args.seconds:g} s trimmed cruise; load average "
              f"{' '.join(f'{x:.1f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
        loop = plain_loop(path)
        print(f"  plain loop, this process:     {loop:8.1f} s  ({loop / args.runs:.2f} s per run)")
        walls = {}
        for workers in (1, 2):
            started = time.perf_counter()
            result = run_study(path, workers=workers, out=folder / f"w{workers}", progress=False,
                               plots=False)
            walls[workers] = time.perf_counter() - started
            assert not result.failed, [r["reason"] for r in result.failed]
            print(f"  Dask, {workers} worker(s):           {walls[workers]:8.1f} s  "
                  f"({walls[workers] / args.runs:.2f} s per run)")
        speedup = walls[1] / walls[2]
        print(f"  speed-up 2 workers / 1:       {speedup:8.2f} x   (target >= {TARGET} x)")
        print(f"  Dask's overhead per run (1 worker against the loop): "
              f"{(walls[1] - loop) / args.runs:+.2f} s; load average now "
              f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
