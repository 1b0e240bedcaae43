"""The results of a study: one Parquet table, a row per run, and each run's HDF5 beside it.

``OUT/study.parquet`` holds per run: ``case``, the inputs (one column each), the
summaries (one column each, NaN for a failed run), ``status``, ``reason``, ``attempts``,
``wall_time`` (s, the whole task on its worker), ``worker``, ``seed``, ``time`` (simulated
time reached), ``parameters`` (JSON: every parameter the run set) and ``command`` (the
``aerofmu run`` command that reproduces it bit for bit, with the worker's BLAS thread
settings before it). The table's metadata, key
``aerofmu.study``, holds the study (file, name, design, inputs, outputs), the system's
archive with its SHA-256, and the command template. ``OUT/runs/case_NNNNN.h5`` are the
runs' time series. The table is rewritten (to a partial file, then renamed) after every
finished run, so a study killed midway keeps what it ran and ``--resume`` runs the rest.
"""

from __future__ import annotations

import json
import math
import shlex
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from .spec import StudyError

TABLE = "study.parquet"
KEY = b"aerofmu.study"
OK = ("completed", "stopped")


def run_file(out: Path, case: int) -> Path:
    return Path(out) / "runs" / f"case_{case:05d}.h5"


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def command(base: list[str], parameters: dict, output: Path, environment: dict | None = None) -> str:
    """The ``aerofmu run`` command of a run: the worker's BLAS thread settings (the
    summation order of numpy's matrix products follows the thread count: Dask's nannies
    start workers with one thread, and so must the command), the study's arguments, then
    every parameter."""
    words = base + [w for name, value in parameters.items()
                    for w in ("--param", f"{name}={_text(value)}")] + ["--output", str(output)]
    if environment:
        words = ["env", *(f"{k}={v}" for k, v in environment.items())] + words
    return shlex.join(words)


class ResultsTable:
    """The rows of a study, kept in ``out`` as they arrive."""

    def __init__(self, out: Path, metadata: dict, inputs: list[str], outputs: list[str]):
        self.out = Path(out)
        self.metadata, self.inputs, self.outputs = metadata, inputs, outputs
        self.rows: dict[int, dict] = {}

    @property
    def path(self) -> Path:
        return self.out / TABLE

    def resume(self, cases) -> set[int]:
        """Keep the finished runs of an earlier table of this study; their case numbers."""
        if not self.path.is_file():
            return set()
        try:
            table = pq.read_table(self.path)
        except (pa.ArrowException, OSError) as exc:
            raise StudyError(f"{self.path}: cannot read it to resume ({exc})") from None
        earlier = json.loads((table.schema.metadata or {}).get(KEY, b"{}"))
        if earlier.get("design") != self.metadata["design"]:
            raise StudyError(f"{self.path}: the table is of another study or design "
                             f"({earlier.get('study', '?')}); use another --out")
        by_case = {c.index: c for c in cases}
        kept = set()
        for row in table.to_pylist():
            case = by_case.get(row["case"])
            if case is None or any(row[k] != v for k, v in case.values.items()):
                raise StudyError(f"{self.path}: case {row['case']} does not match this study's; "
                                 "use another --out")
            if row["status"] in OK and run_file(self.out, row["case"]).is_file():
                self.rows[row["case"]] = row
                kept.add(row["case"])
        return kept

    def add(self, row: dict) -> None:
        self.rows[row["case"]] = {**dict.fromkeys(self.outputs, math.nan), **row}
        self.write()

    def write(self) -> Path:
        self.out.mkdir(parents=True, exist_ok=True)
        rows = [self.rows[k] for k in sorted(self.rows)]
        columns = ["case", *self.inputs, *self.outputs, "status", "reason", "attempts", "wall_time",
                   "worker", "seed", "time", "parameters", "command"]
        data = {c: [r.get(c) for r in rows] for c in columns}
        for name in self.outputs:
            data[name] = [math.nan if v is None else float(v) for v in data[name]]
        types = {c: pa.float64() for c in [*self.inputs, *self.outputs, "wall_time", "time"]}
        types.update(case=pa.int64(), attempts=pa.int64(), seed=pa.int64())
        schema = pa.schema([pa.field(c, types.get(c, pa.string())) for c in columns],
                           metadata={KEY: json.dumps(self.metadata).encode()})
        table = pa.Table.from_pydict(data, schema=schema)
        partial = self.out / f".{TABLE}.partial"
        pq.write_table(table, partial)
        partial.replace(self.path)
        return self.path


def read_study_table(path: str | Path) -> tuple[list[dict], dict]:
    """The rows of a study table and its metadata."""
    path = Path(path)
    if path.is_dir():
        path = path / TABLE
    try:
        table = pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        raise StudyError(f"{path}: not a readable study table ({exc})") from None
    return table.to_pylist(), json.loads((table.schema.metadata or {}).get(KEY, b"{}"))
