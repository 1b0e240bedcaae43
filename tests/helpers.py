"""Helpers shared by the FMU tests: generic runs of any co-simulation FMU."""

from __future__ import annotations

import itertools
import json
import struct
import zlib

import pytest
from fmpy.fmi1 import FMICallException

from orchestrator.fmu import FmuInstance

_names = itertools.count()


def new_instance(path, prefix="inst") -> FmuInstance:
    return FmuInstance(path, f"{prefix}{next(_names)}")


def error_messages(instance) -> list[str]:
    return [m.text for m in instance.messages if m.status >= 3]


def refused_at_set(instance, **values) -> list[str]:
    """fmi2SetReal answers fmi2Error at once and keeps the values the FMU had (issue 11,
    the FMU's conformance layer); returns the error messages, which should name the port."""
    before = instance.get(*values)
    with pytest.raises(FMICallException) as failure:
        instance.set(**values)
    assert failure.value.status == 3    # fmi2Error
    assert list(instance.get(*values)) == list(before)
    return error_messages(instance)


def refused_at_initialisation(instance) -> list[str]:
    """fmi2ExitInitializationMode answers fmi2Error when the unit's setup fails (FMI 2.0:
    the FMU cannot be initialised); returns the error messages."""
    with pytest.raises(FMICallException) as failure:
        instance.slave.exitInitializationMode()
    assert failure.value.status == 3    # fmi2Error
    return error_messages(instance)


def real_ports(instance, causality):
    return [v for v in instance.model_description.modelVariables
            if v.causality == causality and v.type == "Real"]


def perturbed_inputs(instance, fraction=0.05) -> dict[str, float]:
    """Every Real input moved by ``fraction`` of its start value (or by ``fraction``), within bounds."""
    values = {}
    for v in real_ports(instance, "input"):
        start = float(v.start)
        value = start + fraction * (abs(start) or 1.0)
        if v.max is not None and value > float(v.max):
            value = start - fraction * (abs(start) or 1.0)
        if v.min is not None and value < float(v.min):
            value = float(v.min)
        values[v.name] = value
    return values


def step_size(instance) -> float:
    experiment = instance.model_description.defaultExperiment
    return float(experiment.stepSize) if experiment and experiment.stepSize else 0.02


def run(instance, steps, start_time=0.0, inputs=None):
    """Step ``steps`` times from ``start_time``; returns the outputs after each step."""
    outputs = [v.valueReference for v in real_ports(instance, "output")]
    h = step_size(instance)
    history = []
    for k in range(steps):
        if inputs:
            instance.set(**inputs)
        instance.slave.doStep(start_time + k * h, h)
        history.append(instance.slave.getReal(outputs))
    return history


#: the native layer's header in front of a serialised state (fmus/toolkit/native/loader.c)
STATE_HEADER = struct.Struct("<8sIIQ64sddii")


def crafted_state(serialised: bytes, edit, layer_state=None) -> bytes:
    """A serialised state with its JSON changed by ``edit(state)`` (and the header's layer
    state by ``layer_state``) and the header made consistent again (length, CRC-32 of all
    after its own field): bytes only the unit's own content check can refuse."""
    fields = list(STATE_HEADER.unpack_from(serialised))
    document = json.loads(serialised[STATE_HEADER.size:])
    edit(document["state"])
    body = json.dumps(document, separators=(",", ":")).encode()
    if layer_state is not None:
        fields[-2] = layer_state
    fields[3] = STATE_HEADER.size + len(body)
    data = bytearray(STATE_HEADER.pack(*fields) + body)
    struct.pack_into("<I", data, 8, zlib.crc32(bytes(data[12:])))
    return bytes(data)


def with_stale_python_record(fmu, target, missing="/nonexistent/venv/lib/python3.11/site-packages"):
    """A copy of `fmu` whose recorded interpreter (resources/aerofmu_python.cfg) names a
    packages folder that no longer exists, as after the building venv was removed."""
    import zipfile

    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as copy:
        for entry in source.infolist():
            data = source.read(entry)
            if entry.filename == "resources/aerofmu_python.cfg":
                lines = [f"path={missing}" if line.startswith("path=") else line
                         for line in data.decode().splitlines()]
                data = ("\n".join(lines) + "\n").encode()
            copy.writestr(entry, data)
    return target


def other_cpu_kernels() -> list[dict[str, str]]:
    """Environments that make numpy and OpenBLAS take other kernels than this CPU's own:
    numpy's baseline only (every dispatched SIMD target this CPU has disabled) with
    OpenBLAS's generic SSE3 core, and OpenBLAS's AVX (pre-FMA) core; the closest one
    machine comes to running on another CPU (docs/reproducibility.md)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    dispatched = " ".join(f for f in __cpu_dispatch__ if __cpu_features__.get(f))
    baseline = {"OPENBLAS_CORETYPE": "Prescott"}
    if dispatched:
        baseline["NPY_DISABLE_CPU_FEATURES"] = dispatched
    return [baseline, {"OPENBLAS_CORETYPE": "Sandybridge"}]


def run_python_under(environment: dict[str, str], code: str) -> str:
    """Run ``code`` in a fresh interpreter with ``environment`` added; its stdout."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    done = subprocess.run([sys.executable, "-c", code], env={**os.environ, **environment},
                          cwd=Path(__file__).resolve().parent.parent, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout
