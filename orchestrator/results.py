"""Streamed results of a co-simulation run: one row (time and every recorded variable)
per macro step, written to CSV or HDF5 while the run goes on, and read back.

``write()`` is called every macro step, so it only checks the row's length, appends it
to a list and reads the clock; rows are converted and written in batches, at least
every ``flush_seconds`` of wall time and on ``close()``. A run that is killed keeps
every row up to the last flush. Formats (``orchestrator/README_runs.md`` has examples):

CSV (``.csv``)
    First line ``time,<name>,...``; then ``# units: s,<unit>,...`` (empty for no unit)
    and ``# metadata: <JSON>``; then one line per row, floats in ``repr`` form so they
    read back exactly. ``pandas.read_csv(path, comment="#")`` and
    ``numpy.loadtxt(path, delimiter=",", skiprows=1)`` read it as it is.

HDF5 (``.h5``, ``.hdf5``)
    Chosen over Parquet because HDF5 appends rows to resizable chunked datasets and
    flushes them cheaply, where Parquet writes whole immutable row groups. Datasets
    ``time`` (N) and ``values`` (N x M, column j is ``names[j]``); root attributes
    ``names``, ``units`` (empty string for no unit) and ``metadata`` (a JSON string).
    The file is written in SWMR mode, so it is consistent at every instant and can be
    read while the run goes on; open it with ``h5py.File(path, "r", swmr=True)`` (a
    file whose writer was killed refuses an open without ``swmr=True``).
"""

from __future__ import annotations

import difflib
import fcntl
import json
import math
import os
import time as _time
import weakref
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

CSV_SUFFIXES = (".csv",)
HDF5_SUFFIXES = (".h5", ".hdf5")
TIME_UNIT = "s"
MAX_BUFFERED_ROWS = 65536     # flush earlier than flush_seconds when this many rows wait
_UNITS_PREFIX = "# units: "
_METADATA_PREFIX = "# metadata: "
_HDF5_CHUNK_ROWS = 1024


class ResultsError(Exception):
    """Results that cannot be written or read as asked; the message names the file."""


class ResultWriter:
    """Buffers rows and hands them to ``_write_rows`` in batches; a subclass per format
    opens the file in ``_open_file`` and writes a batch in ``_write_rows``."""

    def __init__(self, path: Path, names: Sequence[str], units: Sequence[str | None], *,
                 decimation: int = 1, flush_seconds: float = 1.0,
                 metadata: Mapping[str, Any] | None = None, claim: OutputClaim | None = None):
        self.path = path
        self.names = list(names)
        self.units = list(units)
        self.metadata = dict(metadata or {})
        self.decimation = decimation
        self.flush_seconds = flush_seconds
        self.rows_written = 0
        self.last_time: float | None = None     # time of the last row kept
        self._width = len(self.names)
        self._calls = 0
        self._times: list[float] = []
        self._rows: list = []
        self._closed = False
        self._claim = claim if claim is not None else OutputClaim(path)
        try:
            self._open_file()
        except BaseException:
            self._claim.release()
            raise
        self._next_flush = _time.perf_counter() + flush_seconds   # counted from an open file

    def write(self, time: float, values: Sequence[float], force: bool = False) -> None:
        """Record one macro step (kept if it is the first or every ``decimation``-th call,
        or ``force`` is set: the master forces the last row of a run)."""
        if len(values) != self._width:
            raise ResultsError(f"{self.path}: {len(values)} values at t={time}, expected "
                               f"{self._width} (one per name)")
        if self._closed:
            raise ResultsError(f"{self.path}: write() after close()")
        calls = self._calls
        self._calls = calls + 1
        if calls % self.decimation and not force:
            return
        self.last_time = time
        self._times.append(time)
        # a copy: the caller may reuse its buffer (ndarray.copy is 10x faster than tuple())
        self._rows.append(values.copy() if type(values) is np.ndarray else tuple(values))
        if len(self._rows) >= MAX_BUFFERED_ROWS or _time.perf_counter() >= self._next_flush:
            self.flush()

    def flush(self) -> None:
        """Write the buffered rows to disk now."""
        if self._rows:
            times, rows = self._times, self._rows
            self._times, self._rows = [], []
            try:
                time_column = np.array(times, dtype=float)
                values = np.array(rows, dtype=float).reshape(len(rows), self._width)
            except (TypeError, ValueError) as exc:
                raise ResultsError(f"{self.path}: a row between t={times[0]} and t={times[-1]} "
                                   f"holds a value that is not a number ({exc})") from None
            self._write_rows(time_column, values)
            self.rows_written += len(rows)
        self._next_flush = _time.perf_counter() + self.flush_seconds

    def close(self) -> None:
        """Flush and close the file; calling it again does nothing."""
        if self._closed:
            return
        try:
            self.flush()
        finally:
            self._closed = True
            try:
                self._file.close()
            finally:
                self._claim.release()

    def __enter__(self) -> ResultWriter:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()

    def _open_file(self) -> None:
        raise NotImplementedError

    def _write_rows(self, time: np.ndarray, values: np.ndarray) -> None:
        raise NotImplementedError


class CsvResultWriter(ResultWriter):
    def _open_file(self):
        for label, items in (("name", self.names), ("unit", self.units)):
            bad = [item for item in items if item and any(c in item for c in ',\n\r"')]
            if bad:
                raise ResultsError(f"{self.path}: {label} {bad[0]!r} holds a comma, quote or "
                                   f"line break, which a CSV header cannot hold")
        self._file = _open_for_writing(self.path, "w", encoding="utf-8", newline="\n")
        header = ",".join(["time", *self.names])
        unit_line = ",".join([TIME_UNIT, *(unit or "" for unit in self.units)])
        self._file.write(f"{header}\n{_UNITS_PREFIX}{unit_line}\n"
                         f"{_METADATA_PREFIX}{json.dumps(self.metadata)}\n")
        self._file.flush()

    def _write_rows(self, time, values):
        rows = np.column_stack((time, values)).tolist()
        self._file.write("".join(",".join(map(repr, row)) + "\n" for row in rows))
        self._file.flush()


class Hdf5ResultWriter(ResultWriter):
    def _open_file(self):
        import h5py

        _open_for_writing(self.path, "wb").close()   # a clear error for a path we cannot write
        self._file = h5py.File(self.path, "w", libver="latest")
        self._time = self._file.create_dataset(
            "time", shape=(0,), maxshape=(None,), dtype="f8", chunks=(_HDF5_CHUNK_ROWS,),
            fillvalue=math.nan)
        self._values = self._file.create_dataset(
            "values", shape=(0, self._width), maxshape=(None, self._width), dtype="f8",
            chunks=(_HDF5_CHUNK_ROWS, self._width), fillvalue=math.nan)
        self._file.attrs["names"] = self.names
        self._file.attrs["units"] = [unit or "" for unit in self.units]
        self._file.attrs["metadata"] = json.dumps(self.metadata)
        self._file.swmr_mode = True
        self._file.flush()

    def _write_rows(self, time, values):
        # values first, time last: a reader takes the rows whose time is written
        start = self._time.shape[0]
        stop = start + len(time)
        self._values.resize((stop, self._width))
        self._values[start:stop] = values
        self._values.flush()
        self._time.resize((stop,))
        self._time[start:stop] = time
        self._time.flush()


def open_writer(path: str | Path, names: Sequence[str], units: Sequence[str | None], *,
                decimation: int = 1, flush_seconds: float = 1.0,
                metadata: Mapping[str, Any] | None = None,
                claim: OutputClaim | None = None) -> ResultWriter:
    """A writer for ``path``, in the format its suffix names (``.csv``, ``.h5``, ``.hdf5``).

    ``names`` are the recorded variables ("airframe.altitude"; time is always the first
    column), ``units`` a parallel list (str or None). Missing parent folders are created.
    The writer holds an :class:`OutputClaim` on ``path`` (``claim``, taken earlier, or its
    own) until :meth:`~ResultWriter.close`; a path another process writes is refused.
    """
    path = Path(path)
    writer_class = _writer_class(path)
    names, units = list(names), list(units)
    if not names:
        raise ResultsError(f"{path}: no names given; record at least one variable")
    if len(units) != len(names):
        raise ResultsError(f"{path}: {len(names)} names but {len(units)} units")
    duplicates = sorted(name for name, count in Counter(names).items() if count > 1)
    if duplicates:
        raise ResultsError(f"{path}: names recorded twice: {', '.join(duplicates)}")
    if "time" in names:
        raise ResultsError(f"{path}: 'time' is always the first column; it is not a name")
    if not isinstance(decimation, int) or decimation < 1:
        raise ResultsError(f"{path}: decimation must be a whole number >= 1, not {decimation!r}")
    if not flush_seconds >= 0:
        raise ResultsError(f"{path}: flush_seconds must be >= 0, not {flush_seconds!r}")
    try:
        json.dumps(metadata or {})
    except (TypeError, ValueError) as exc:
        raise ResultsError(f"{path}: metadata is not JSON-serialisable ({exc})") from None
    return writer_class(path, names, units, decimation=decimation,
                        flush_seconds=flush_seconds, metadata=metadata, claim=claim)


@dataclass
class Results:
    """A run's results: ``time``, and one column of ``values`` per name."""

    time: np.ndarray
    names: list[str]
    units: list[str | None]
    values: np.ndarray                 # len(time) x len(names)
    metadata: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[:, self.index(name)]

    def __contains__(self, name: str) -> bool:
        return name in self.names

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            close = difflib.get_close_matches(name, self.names, n=5)
            hint = f"; close matches: {', '.join(close)}" if close else ""
            raise KeyError(f"{self.path or 'results'}: no variable {name!r}{hint}") from None

    def unit(self, name: str) -> str | None:
        return self.units[self.index(name)]


def read_results(path: str | Path) -> Results:
    """Read a results file written by :func:`open_writer` (also one whose run was killed)."""
    path = Path(path)
    reader = _reader(path)
    if not path.is_file():
        raise ResultsError(f"{path}: no such results file")
    return reader(path)


def _read_csv(path: Path) -> Results:
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")
    if not text.endswith("\n"):
        lines = lines[:-1]              # a line cut short by a killed run
    header = lines[0].split(",")
    if header[0] != "time":
        raise ResultsError(f"{path}: the first line must start with 'time,'; it is {lines[0]!r}")
    names = header[1:]
    units: list[str | None] = [None] * len(names)
    metadata: dict[str, Any] = {}
    rows = []
    for number, line in enumerate(lines[1:], start=2):
        if line.startswith(_UNITS_PREFIX):
            units = [unit or None for unit in line[len(_UNITS_PREFIX):].split(",")[1:]]
        elif line.startswith(_METADATA_PREFIX):
            metadata = json.loads(line[len(_METADATA_PREFIX):])
        elif line and not line.startswith("#"):
            fields = line.split(",")
            if len(fields) != len(header):
                raise ResultsError(f"{path}, line {number}: {len(fields)} fields, "
                                   f"expected {len(header)}")
            rows.append(fields)
    table = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return Results(table[:, 0].copy(), names, units, table[:, 1:].copy(), metadata, path)


def _read_hdf5(path: Path) -> Results:
    import h5py

    try:
        file = h5py.File(path, "r", swmr=True)
    except OSError as exc:
        raise ResultsError(f"{path}: not a readable HDF5 file ({exc})") from None
    with file:
        # with swmr=True HDF5 skips its own check of the end of file: a truncated file would
        # read as zeros (a writer's file is never shorter than the size it records, measured)
        size, recorded = path.stat().st_size, file.id.get_filesize()
        if size < recorded:
            raise ResultsError(f"{path}: truncated or damaged HDF5 file ({size} bytes of the "
                               f"{recorded} it records)")
        missing = [key for key in ("time", "values") if key not in file]
        missing += [key for key in ("names", "units", "metadata") if key not in file.attrs]
        if missing:
            raise ResultsError(f"{path}: not a results file (no {', '.join(missing)})")
        time = file["time"][:]
        written = ~np.isnan(time)          # rows whose time is written (see _write_rows)
        rows = len(time) if written.all() else int(np.argmin(written))
        names = [str(name) for name in file.attrs["names"]]
        units = [str(unit) or None for unit in file.attrs["units"]]
        values = file["values"][:rows]
        metadata = json.loads(file.attrs["metadata"])
    if not (np.diff(time[:rows]) > 0).all():
        raise ResultsError(f"{path}: damaged results file (its times do not increase)")
    return Results(time[:rows], names, units, values.reshape(rows, len(names)), metadata, path)


def _writer_class(path: Path) -> type[ResultWriter]:
    return {**dict.fromkeys(CSV_SUFFIXES, CsvResultWriter),
            **dict.fromkeys(HDF5_SUFFIXES, Hdf5ResultWriter)}[_checked_suffix(path)]


def _reader(path: Path):
    return {**dict.fromkeys(CSV_SUFFIXES, _read_csv),
            **dict.fromkeys(HDF5_SUFFIXES, _read_hdf5)}[_checked_suffix(path)]


def _checked_suffix(path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in CSV_SUFFIXES + HDF5_SUFFIXES:
        raise ResultsError(f"{path}: unknown results format {path.suffix or '(no suffix)'!r}; "
                           f"use one of {', '.join(CSV_SUFFIXES + HDF5_SUFFIXES)}")
    return suffix


LIVE_CLAIMS: weakref.WeakSet = weakref.WeakSet()    #: released by a run ended at once (run.py)


class OutputClaim:
    """An exclusive ``flock`` on the lock file ``.<name>.lock`` beside a results file,
    taken before the file is truncated: a second run writing the same results (another
    process) is refused, so two runs never interleave their rows. The lock ends with
    :meth:`release` (the lock file removed) or with the process, also when it is killed.
    A separate file, because HDF5 readers lock the results file itself (a lock there would
    keep them from reading a live run); a lock taken on a lock file removed meanwhile is
    taken again on the new one."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.lock = self.path.with_name(f".{self.path.name}.lock")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            while True:
                descriptor = os.open(self.lock, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
                try:
                    fcntl.flock(descriptor, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    os.close(descriptor)
                    raise ResultsError(f"{self.path}: another run is writing these results; "
                                       "choose another output") from None
                try:
                    if os.stat(self.lock).st_ino == os.fstat(descriptor).st_ino:
                        break
                except FileNotFoundError:
                    pass
                os.close(descriptor)        # its holder removed it meanwhile: lock the new one
        except OSError as exc:
            raise ResultsError(f"cannot write results to {self.path}: {exc.strerror or exc}") from None
        self._descriptor: int | None = descriptor
        LIVE_CLAIMS.add(self)

    def release(self) -> None:
        """Remove the lock file and end the lock; calling it again does nothing."""
        if self._descriptor is not None:
            try:
                self.lock.unlink(missing_ok=True)
            finally:
                os.close(self._descriptor)
                self._descriptor = None

    def __enter__(self) -> OutputClaim:
        return self

    def __exit__(self, *exc_info) -> None:
        self.release()


def _open_for_writing(path: Path, mode: str, **options):
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return open(path, mode, **options)
    except OSError as exc:
        raise ResultsError(f"cannot write results to {path}: {exc.strerror or exc}") from None
