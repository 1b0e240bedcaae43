"""Reference results inside every FMU: the unit's reference case, run at build time.

A unit declares its case in ``fmus/<unit>/reference/<Model>_case.toml`` (beside its
``fmu.py``). ``build_fmu`` simulates the freshly built FMU on that case with fmpy
(``fmpy.simulate_fmu`` with ``input=`` the case's inputs and ``output_interval=`` its
step) and ships the files of the FMI cross-check layout, also used by the Modelica
Reference-FMUs, under ``extra/org.fmi-standard.fmi-ls-ref/`` with the FMI-LS-REF
manifest ``fmi-ls-manifest.xml``:

- ``<Model>_in.csv``   the inputs (time column, then one column per input the case moves;
                       piecewise linear, every breakpoint on a communication point)
- ``<Model>_ref.csv``  every output at the start and after every communication step
- ``<Model>_ref.opt``  StartTime, StopTime, StepSize, RelTol (cross-check keys)
- ``<Model>.exp``      the same experiment in FMI-LS-REF's experiments format

plus ``documentation/fmi-ls-ref.txt``. The results are a regression reference for
importers (the FMU run elsewhere must reproduce them), not a validation of the physics.

The FMUs are co-simulation FMUs with fixed-step integrators of their own, so RelTol is
not a solver setting here: it is the comparison tolerance. A result matches when every
output column ``y`` satisfies ``|y - y_ref| <= RelTol * scale + 1e-12`` (SI units) at every
row, the scale being the largest ``|y_ref|`` among the outputs of the same unit
(:func:`compare`).

Case file (values of ``[inputs]`` are increments added to the input's start value, so a
case reads "the trimmed unit plus a step", whatever the start values solve to)::

    description = "..."
    stop_time = 5.0
    step_size = 0.02
    tolerance = 1e-6
    [inputs]
    elevator = [[0.0, 0.0], [1.0, 0.0], [1.02, -0.0087], [5.0, -0.0087]]
"""

from __future__ import annotations

import contextlib
import io
import math
import tomllib
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .build import _ZIP_DATE

LS_NAME = "org.fmi-standard.fmi-ls-ref"
LS_VERSION = "1.0.0-alpha.1"
LS_DESCRIPTION = "Layered Standard providing information on related files included in an FMU."
LS_FOLDER = f"extra/{LS_NAME}"
MANIFEST = f"{LS_FOLDER}/fmi-ls-manifest.xml"
DOCUMENTATION = "documentation/fmi-ls-ref.txt"
ABSOLUTE_FLOOR = 1e-12  #: in SI units: below any signal's physical resolution, above round-off of zeros
#: significant digits of the start values under the stimuli: a start value the unit
#: computes (the engines' trimmed throttle) carries last bits of the machine's
#: floating-point kernels; rounded before it is used and written, the FMU is driven by
#: exactly the written value, the same on every machine (unless a start value falls
#: within an ulp of a rounding boundary)
STIMULUS_DIGITS = 12


class ReferenceCaseError(Exception):
    """A reference case that cannot be read or run: the message names the file or the unit."""


@dataclass(frozen=True)
class ReferenceCase:
    description: str
    stop_time: float
    step_size: float
    tolerance: float
    #: input name -> ((time, increment about the start value), ...)
    inputs: dict
    start_time: float = 0.0

    @property
    def steps(self) -> int:
        return round((self.stop_time - self.start_time) / self.step_size)


def case_file(unit_file: Path, model_name: str) -> Path:
    return Path(unit_file).resolve().parent / "reference" / f"{model_name}_case.toml"


def load_case(path: Path) -> ReferenceCase:
    """Read and check a case file (times, grid, tolerance); the inputs are checked against
    the unit by :func:`case_problems`."""
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ReferenceCaseError(f"reference case {path}: {exc}") from None
    problems = []
    unknown = set(data) - {"description", "start_time", "stop_time", "step_size", "tolerance", "inputs"}
    if unknown:
        problems.append(f"unknown keys {', '.join(sorted(unknown))}")
    try:
        case = ReferenceCase(description=str(data["description"]),
                             start_time=float(data.get("start_time", 0.0)),
                             stop_time=float(data["stop_time"]), step_size=float(data["step_size"]),
                             tolerance=float(data["tolerance"]),
                             inputs={name: tuple((float(t), float(v)) for t, v in rows)
                                     for name, rows in data.get("inputs", {}).items()})
    except (KeyError, TypeError, ValueError) as exc:
        raise ReferenceCaseError(f"reference case {path}: missing or malformed {exc}") from None
    if "%" in case.description or not case.description:
        problems.append("description must be given, without '%'")
    span = case.stop_time - case.start_time
    if not (span > 0 and case.step_size > 0):
        problems.append("stop_time must be after start_time and step_size positive")
    elif abs(case.steps * case.step_size - span) > 1e-9 * span:
        problems.append(f"step_size {case.step_size} does not divide {span} s")
    if not 0 < case.tolerance < 1:
        problems.append(f"tolerance {case.tolerance} must lie in (0, 1)")
    for name, rows in case.inputs.items():
        times = [t for t, _ in rows]
        if len(rows) < 2 or times[0] != case.start_time or times[-1] != case.stop_time:
            problems.append(f"input {name}: breakpoints must run from start_time to stop_time")
        if any(b <= a for a, b in zip(times, times[1:])):
            problems.append(f"input {name}: breakpoint times must increase (a step is a ramp over one step)")
        off_grid = [t for t in times if not _on_grid(t, case)]
        if off_grid:
            problems.append(f"input {name}: breakpoints {off_grid} are not communication points")
        if not all(math.isfinite(v) for _, v in rows):
            problems.append(f"input {name}: values must be finite")
    if problems:
        raise ReferenceCaseError(f"reference case {path}: " + "; ".join(problems))
    return case


def _on_grid(t: float, case: ReferenceCase) -> bool:
    k = (t - case.start_time) / case.step_size
    return abs(k - round(k)) < 1e-9


def case_problems(case: ReferenceCase, cls) -> list[str]:
    """The case's inputs against the unit's port table: real inputs, values within bounds."""
    ports = cls.ports.by_name()
    problems = []
    for name, rows in case.inputs.items():
        port = ports.get(name)
        if port is None or port.causality != "input" or port.type != "Real":
            problems.append(f"{name} is not a Real input of {cls.model_name}")
            continue
        for _, increment in rows:
            value = port.start + increment
            if (port.min is not None and value < port.min) or (port.max is not None and value > port.max):
                problems.append(f"input {name} = {value!r} leaves [{port.min}, {port.max}]")
                break
    return problems


def stimulus(value: float) -> float:
    """``value`` rounded to :data:`STIMULUS_DIGITS` significant digits."""
    return float(f"{value:.{STIMULUS_DIGITS}g}")


def input_table(case: ReferenceCase, starts: dict) -> np.ndarray | None:
    """The case's inputs as absolute values on the union of their breakpoints (fmpy's
    structured-array form), or None when the case moves no input. Each start value is
    rounded by :func:`stimulus` first; the case's increments are added as they are
    (elementwise: the same bits on every machine)."""
    if not case.inputs:
        return None
    times = sorted({t for rows in case.inputs.values() for t, _ in rows})
    columns = {name: np.interp(times, [t for t, _ in rows], [v for _, v in rows]) + stimulus(starts[name])
               for name, rows in case.inputs.items()}
    table = np.zeros(len(times), dtype=[("time", np.float64)] + [(n, np.float64) for n in columns])
    table["time"] = times
    for name, values in columns.items():
        table[name] = values
    return table


def simulate(fmu_path: Path, case: ReferenceCase, outputs: list[str], inputs: np.ndarray | None) -> np.ndarray:
    """Run the case in fmpy: communication step = output interval = the case's step."""
    import fmpy

    with contextlib.redirect_stdout(io.StringIO()):  # fmpy prints a warning per unset input
        return fmpy.simulate_fmu(str(fmu_path), start_time=case.start_time, stop_time=case.stop_time,
                                 step_size=case.step_size, output_interval=case.step_size,
                                 input=inputs, output=outputs, validate=False)


# ---------------------------------------------------------------- files
def csv_bytes(table: np.ndarray) -> bytes:
    """Cross-check CSV: a header of plain names, then rows of floats by repr (exact round trip)."""
    names = table.dtype.names
    lines = [",".join(names)]
    lines += [",".join(repr(float(row[n])) for n in names) for row in table]
    return ("\n".join(lines) + "\n").encode("ascii")


def read_csv(data: bytes | str) -> tuple[list[str], np.ndarray]:
    """Header names (quotes stripped) and the rows as a 2-D float array."""
    text = data.decode("utf-8") if isinstance(data, bytes) else data
    lines = [line for line in text.splitlines() if line.strip()]
    if not lines:
        raise ReferenceCaseError("empty CSV")
    names = [n.strip().strip('"') for n in lines[0].split(",")]
    try:
        rows = np.array([[float(x) for x in line.split(",")] for line in lines[1:]], dtype=float)
    except ValueError as exc:
        raise ReferenceCaseError(f"CSV value: {exc}") from None
    if rows.ndim != 2 or rows.shape[1] != len(names):
        raise ReferenceCaseError("CSV rows do not all have one value per header column")
    return names, rows


def opt_bytes(case: ReferenceCase) -> bytes:
    return (f"StartTime,{case.start_time!r}\nStopTime,{case.stop_time!r}\n"
            f"StepSize,{case.step_size!r}\nRelTol,{case.tolerance!r}\n").encode("ascii")


def read_opt(data: bytes | str) -> dict[str, float]:
    """The cross-check options file (the keys fmpy.util.read_ref_opt_file requires)."""
    text = data.decode("ascii") if isinstance(data, bytes) else data
    options = {}
    for line in text.splitlines():
        key, _, value = line.partition(",")
        if key.strip():
            options[key.strip()] = float(value)
    missing = {"StartTime", "StopTime", "StepSize", "RelTol"} - set(options)
    if missing:
        raise ReferenceCaseError(f"_ref.opt lacks {', '.join(sorted(missing))}")
    return options


def manifest_xml(model: str, has_inputs: bool) -> bytes:
    related = [("application/x-ma-ls-experiments", f"{model}.exp", "experiment/smoke-test",
                "the reference experiment: stimuli, reference results, times and tolerance"),
               ("text/csv", f"{model}_ref.csv", "result",
                "reference results: every output at the start and after every communication step"),
               ("text/plain", f"{model}_ref.opt", "configuration",
                "StartTime, StopTime, StepSize and the comparison tolerance RelTol (FMI cross-check keys)")]
    if has_inputs:
        related.insert(1, ("text/csv", f"{model}_in.csv", "other",
                           "input stimuli of the reference experiment (piecewise linear)"))
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<fmiReferences xmlns:fmi-ls="http://fmi-standard.org/fmi-ls-manifest"',
             f'    fmi-ls:fmi-ls-name="{LS_NAME}"', f'    fmi-ls:fmi-ls-version="{LS_VERSION}"',
             f'    fmi-ls:fmi-ls-description="{LS_DESCRIPTION}">']
    lines += [f"    <Related type={quoteattr(t)} source={quoteattr(s)} role={quoteattr(r)} "
              f"description={quoteattr(d)}/>" for t, s, r, d in related]
    lines.append("</fmiReferences>")
    return ("\n".join(lines) + "\n").encode("utf-8")


def experiments_xml(model: str, case: ReferenceCase, has_inputs: bool) -> bytes:
    stimuli = f'        <Stimuli source="{model}_in.csv"/>\n' if has_inputs else ""
    return ('<?xml version="1.0" encoding="UTF-8"?>\n'
            f'<Experiments name="{model} reference">\n'
            f'    <Experiment name="reference" description={quoteattr(case.description)}\n'
            f'        startTime="{case.start_time!r}" stopTime="{case.stop_time!r}" '
            f'stepSize="{case.step_size!r}" tolerance="{case.tolerance!r}">\n'
            f"{stimuli}"
            f'        <References source="{model}_ref.csv"/>\n'
            "    </Experiment>\n</Experiments>\n").encode("utf-8")


def documentation_text(model: str, case: ReferenceCase, inputs: list[str]) -> bytes:
    moved = ", ".join(inputs) if inputs else "none (every input at its start value)"
    return (f"{model}: reference experiment (FMI-LS-REF, files in {LS_FOLDER}/)\n\n"
            f"{case.description}\n\n"
            f"Time {case.start_time:g} .. {case.stop_time:g} s, communication step {case.step_size:g} s "
            f"(output interval = step), parameters at their start values.\n"
            f"Inputs set from {model}_in.csv: {moved}; the others stay at their start values. "
            "Inputs are piecewise linear between rows; every row lies on a communication point.\n"
            f"Produced at build time by simulating this FMU with fmpy (fmpy.simulate_fmu with "
            "input= and output_interval= the step).\n"
            f"Match: every output y of {model}_ref.csv within RelTol * scale + {ABSOLUTE_FLOOR:g} "
            "(SI units) at every row, scale = the largest |y_ref| among the outputs of y's unit, "
            "RelTol from _ref.opt.\n"
            "This is a regression reference for importers, not a validation of the model.\n").encode("utf-8")


def reference_files(fmu_path: Path, cls, case: ReferenceCase) -> dict[str, bytes]:
    """Run the case on the built FMU; the FMU entries (path -> bytes) to add."""
    problems = case_problems(case, cls)
    if problems:
        raise ReferenceCaseError(f"reference case of {cls.model_name}: " + "; ".join(problems))
    ports = cls.ports.by_name()
    starts = {name: float(ports[name].start) for name in case.inputs}
    outputs = [p.name for p in cls.ports.of("output") if p.type == "Real"]
    inputs = input_table(case, starts)
    try:
        result = simulate(fmu_path, case, outputs, inputs)
    except Exception as exc:  # noqa: BLE001  (an FMU failing its own case must stop the build)
        raise ReferenceCaseError(f"{cls.model_name} failed its reference case: {exc}") from None
    if len(result) != case.steps + 1:
        raise ReferenceCaseError(f"{cls.model_name}: the reference run gave {len(result)} rows, "
                             f"not {case.steps + 1}")
    model = cls.model_name
    files = {f"{LS_FOLDER}/{model}_ref.csv": csv_bytes(result[["time"] + outputs]),
             f"{LS_FOLDER}/{model}_ref.opt": opt_bytes(case),
             f"{LS_FOLDER}/{model}.exp": experiments_xml(model, case, inputs is not None),
             MANIFEST: manifest_xml(model, inputs is not None),
             DOCUMENTATION: documentation_text(model, case, list(case.inputs))}
    if inputs is not None:
        files[f"{LS_FOLDER}/{model}_in.csv"] = csv_bytes(inputs)
    bad = [name for name in outputs if not np.all(np.isfinite(result[name]))]
    if bad:
        raise ReferenceCaseError(f"{model}: non-finite outputs in the reference run: {', '.join(bad)}")
    return files


def add_reference_results(fmu_path: Path, cls, unit_file: Path) -> bool:
    """Run the unit's case (if it declares one) and rewrite the FMU with the reference
    files, entries sorted and dated like the build's; returns whether it had a case."""
    path = case_file(unit_file, cls.model_name)
    if not path.is_file():
        return False
    files = reference_files(fmu_path, cls, load_case(path))
    with zipfile.ZipFile(fmu_path) as archive:
        entries = {info.filename: (info, archive.read(info)) for info in archive.infolist()}
    partial = Path(fmu_path).with_suffix(".fmu.partial")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(set(entries) | set(files)):
            if name in files:
                info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                archive.writestr(info, files[name])
            else:
                archive.writestr(*entries[name])
    partial.replace(fmu_path)
    return True


def shipped_files(fmu_path: Path) -> dict[str, bytes]:
    """The FMI-LS-REF folder of a built FMU: file name -> bytes."""
    with zipfile.ZipFile(fmu_path) as archive:
        return {name[len(LS_FOLDER) + 1:]: archive.read(name) for name in archive.namelist()
                if name.startswith(LS_FOLDER + "/")}


# ---------------------------------------------------------------- comparison
def allowed_errors(ref_names: list[str], ref_rows: np.ndarray, tolerance: float,
                   units: dict[str, str | None] | None = None) -> dict[str, float]:
    """The largest error each reference column allows: ``tolerance * scale + ABSOLUTE_FLOOR``,
    the scale being the largest magnitude in the reference among the columns of its unit
    (``units``: name -> unit, from the modelDescription; without it each column is its own
    scale), so a quantity that is zero by symmetry (a product of inertia, a sideslip) is
    judged against its siblings, not against its own round-off."""
    group = (lambda name: units.get(name, name)) if units else (lambda name: name)
    scale: dict = {}
    for k, name in enumerate(ref_names[1:], start=1):
        scale[group(name)] = max(scale.get(group(name), 0.0), float(np.max(np.abs(ref_rows[:, k]))))
    return {name: tolerance * scale[group(name)] + ABSOLUTE_FLOOR for name in ref_names[1:]}


def compare(names: list[str], rows: np.ndarray, ref_names: list[str], ref_rows: np.ndarray,
            tolerance: float, units: dict[str, str | None] | None = None) -> list[str]:
    """Problems of a result against a reference (both as :func:`read_csv` gives them): the
    same times, every reference column present, each within :func:`allowed_errors`. An
    empty list is a match."""
    if rows.shape[0] != ref_rows.shape[0]:
        return [f"{rows.shape[0]} rows, the reference has {ref_rows.shape[0]}"]
    problems = []
    step = np.min(np.diff(ref_rows[:, 0])) if len(ref_rows) > 1 else 1.0
    worst = np.max(np.abs(rows[:, 0] - ref_rows[:, 0]))
    if worst > 1e-6 * step:
        problems.append(f"times differ from the reference's by up to {worst:.3g} s")
    index = {name: k for k, name in enumerate(names)}
    for (k, name), allowed in zip(enumerate(ref_names[1:], start=1),
                                  allowed_errors(ref_names, ref_rows, tolerance, units).values()):
        if name not in index:
            problems.append(f"{name}: missing from the result")
            continue
        y, y_ref = rows[:, index[name]], ref_rows[:, k]
        error = np.abs(y - y_ref)
        if not np.all(error <= allowed):  # also catches NaN
            i = int(np.nanargmax(np.where(np.isnan(error), np.inf, error)))
            problems.append(f"{name}: {float(y[i])!r} at t = {ref_rows[i, 0]:g} s, reference {float(y_ref[i])!r} "
                            f"(allowed {allowed:.3g})")
    return problems


def worst_fraction(names: list[str], rows: np.ndarray, ref_names: list[str], ref_rows: np.ndarray,
                   tolerance: float, units: dict[str, str | None] | None = None) -> float:
    """The largest error of a matching result as a fraction of what it is allowed (0 = identical)."""
    index = {name: k for k, name in enumerate(names)}
    return max(float(np.max(np.abs(rows[:, index[name]] - ref_rows[:, k]))) / allowed
               for (k, name), allowed in zip(enumerate(ref_names[1:], start=1),
                                             allowed_errors(ref_names, ref_rows, tolerance, units).values()))


def output_units(fmu_path: Path) -> dict[str, str | None]:
    """Unit of every variable of an FMU (for :func:`compare`), read from its modelDescription."""
    import fmpy

    return {v.name: v.unit for v in fmpy.read_model_description(str(fmu_path)).modelVariables}


# ---------------------------------------------------------------- beside the README
BESIDE_README = ("_in.csv", "_ref.csv", "_ref.opt")  #: the cross-check files kept in the repository


def unit_reference_folder(source: str) -> Path:
    """``fmus/<unit>/reference/`` of a registered unit (``"module:Class"``)."""
    from .build import load_unit

    cls, unit_file = load_unit(source)
    return case_file(unit_file, cls.model_name).parent


def write_beside_readme(fmu_path: Path, folder: Path) -> list[Path]:
    """Copy the cross-check files an FMU ships into the unit's reference folder."""
    written = []
    for name, data in sorted(shipped_files(fmu_path).items()):
        if name.endswith(BESIDE_README):
            (folder / name).write_bytes(data)
            written.append(folder / name)
    return written


def readme_text(cases: dict[str, ReferenceCase]) -> str:
    """``reference/README.md`` of a unit folder: what its cases are and how to use the files."""
    lines = ["# Reference results", "",
             "Generated by `python -m fmus.toolkit.reference` from the case files here; do not edit "
             "by hand. The same files travel inside each FMU under `extra/org.fmi-standard.fmi-ls-ref/` "
             "(FMI-LS-REF, with its manifest `fmi-ls-manifest.xml`, an experiments file `<Model>.exp` "
             "and `documentation/fmi-ls-ref.txt`).", "",
             "**A regression reference for importers, not a validation of the model**: the results "
             "are the FMU's own, produced at build time by simulating it with fmpy "
             "(`fmpy.simulate_fmu` with `input=` the `_in.csv` table and `output_interval=` the step). "
             "The unit's tests against independent values are what validate it.", ""]
    for model, case in cases.items():
        moved = ", ".join(f"`{n}`" for n in case.inputs) or "none"
        lines += [f"## {model}", "", case.description + ".", "",
                  f"- time {case.start_time:g} .. {case.stop_time:g} s, communication step = output interval "
                  f"= {case.step_size:g} s, parameters at their start values",
                  f"- inputs in `{model}_in.csv` (time, then the inputs the case moves: {moved}; piecewise "
                  "linear, every row on a communication point, so every importer sets the same values); the "
                  "other inputs stay at their start values",
                  f"- `{model}_ref.csv`: every output at the start and after each step; `{model}_ref.opt`: "
                  "StartTime, StopTime, StepSize, RelTol (FMI cross-check keys)",
                  f"- case: `{model}_case.toml` (increments about the inputs' start values)", ""]
    lines += ["## Using the files", "",
              "A result matches when every output `y` stays within `RelTol * scale + 1e-12` (SI units) of "
              "`y_ref` at every row, the scale being the largest `|y_ref|` among the outputs of `y`'s unit "
              "(RelTol, from `_ref.opt`, is a comparison tolerance: these co-simulation FMUs integrate with fixed steps "
              "of their own, so there is no solver tolerance to set). For example, with fmusim:", "",
              "    fmusim --interface-type cs --stop-time <StopTime> --output-interval <StepSize> \\",
              "           --input-file <Model>_in.csv --output-file out.csv <Model>.fmu", "",
              "`tests/test_reference_results.py` replays them in fmpy, the C host and fmusim; "
              "`tools/compatibility.py` in every importer it finds (`docs/compatibility.md`). After a "
              "deliberate change of the model, refresh them with `python -m fmus.toolkit.reference <Model>`.",
              ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    """``python -m fmus.toolkit.reference [Model ...]``: build the units (all registered
    ones by default) and refresh the reference files beside their READMEs."""
    import argparse
    import tempfile

    from ..registry import UNITS
    from .build import build_fmu

    parser = argparse.ArgumentParser(prog="python -m fmus.toolkit.reference", description=main.__doc__)
    parser.add_argument("units", nargs="*", help="model names (default: every registered unit)")
    names = parser.parse_args(argv).units or list(UNITS)
    unknown = [n for n in names if n not in UNITS]
    if unknown:
        parser.error(f"unknown unit(s) {', '.join(unknown)}; registered: {', '.join(UNITS)}")
    with tempfile.TemporaryDirectory(prefix="aerofmu_reference_") as out:
        for name in names:
            fmu = build_fmu(UNITS[name], out)
            for path in write_beside_readme(fmu, unit_reference_folder(UNITS[name])):
                print(path)
    for folder in sorted({unit_reference_folder(UNITS[name]) for name in UNITS}):
        cases = {path.name[:-len("_case.toml")]: load_case(path) for path in sorted(folder.glob("*_case.toml"))}
        (folder / "README.md").write_text(readme_text(cases), encoding="utf-8")
        print(folder / "README.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
