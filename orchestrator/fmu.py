"""Low-level layer: one FMI 2.0 co-simulation instance through fmpy's ``FMU2Slave``.

The FMU is extracted safely to an ASCII-only folder, instantiated with logging on and
no category filter (pythonfmu note 5), and every message it logs goes to the Python
logger ``aerofmu.fmu.<instance name>`` and to the instance's ``messages`` list.
"""

from __future__ import annotations

import ctypes
import logging
import shutil
from dataclasses import dataclass
from pathlib import Path

from fmpy import read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

from .archive import extract
from .ssp.safe_xml import parse_file

_LEVELS = {0: logging.INFO, 1: logging.WARNING, 2: logging.WARNING, 3: logging.ERROR,
           4: logging.CRITICAL, 5: logging.INFO}
STATUS_NAMES = ("ok", "warning", "discard", "error", "fatal", "pending")


@dataclass(frozen=True)
class LogMessage:
    instance: str
    status: int
    category: str
    text: str

    @property
    def status_name(self) -> str:
        return STATUS_NAMES[self.status] if 0 <= self.status < len(STATUS_NAMES) else str(self.status)


_messages: dict[str, list[LogMessage]] = {}


def _on_message(environment, instance_name, status, category, message):
    name = instance_name.decode("utf-8", "replace") if instance_name else "?"
    text = message.decode("utf-8", "replace") if message else ""
    record = LogMessage(name, status, category.decode("utf-8", "replace") if category else "", text)
    _messages.setdefault(name, []).append(record)
    logging.getLogger(f"aerofmu.fmu.{name}").log(_LEVELS.get(status, logging.INFO), "%s", text)


def _callbacks() -> fmi2CallbackFunctions:
    from fmpy import calloc, free
    from fmpy.logging import addLoggerProxy

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(_on_message)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(ctypes.byref(callbacks))  # formats the printf-style message in C
    return callbacks


_CALLBACKS = _callbacks()


class FmuInstance:
    """An instantiated co-simulation FMU with name-based access to its variables."""

    def __init__(self, fmu_path: str | Path, instance_name: str, *, unzip_dir: Path | None = None):
        """``fmu_path``: an ``.fmu`` (extracted here, the folder removed by :meth:`free`) or
        an unpacked FMU folder (used as it is, e.g. one of an ``ExtractionPool``)."""
        self.path = Path(fmu_path)
        self.instance_name = instance_name
        if unzip_dir is None and self.path.is_dir():
            unzip_dir = self.path
        self._owns_dir = unzip_dir is None
        self.unzip_dir = extract(self.path, label=self.path.name) if unzip_dir is None else Path(unzip_dir)
        try:  # refuse DTDs and entities before fmpy's own parser sees the file
            parse_file(self.unzip_dir / "modelDescription.xml", f"{self.path.name}/modelDescription.xml")
            self.model_description = read_model_description(str(self.unzip_dir))
        except Exception:
            if self._owns_dir:
                shutil.rmtree(self.unzip_dir, ignore_errors=True)
            raise
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.slave = FMU2Slave(guid=self.model_description.guid, unzipDirectory=str(self.unzip_dir),
                               modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                               instanceName=instance_name)
        _messages[instance_name] = []
        self.slave.instantiate(callbacks=_CALLBACKS, loggingOn=True)
        self.freed = False

    @property
    def messages(self) -> list[LogMessage]:
        return _messages.get(self.instance_name, [])

    def vr(self, *names: str) -> list[int]:
        return [self.variables[name].valueReference for name in names]

    def set(self, **values: float) -> None:
        self.slave.setReal(self.vr(*values), list(values.values()))

    def get(self, *names: str) -> list[float]:
        return self.slave.getReal(self.vr(*names))

    def initialize(self, start_time: float = 0.0, **values: float) -> None:
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        if values:
            self.set(**values)
        self.slave.exitInitializationMode()

    def abandon(self) -> None:
        """Give the instance up without calling it (after fmi2Fatal); its folder stays,
        since the loaded library and its Python modules still live in it."""
        self.freed = True
        log = logging.getLogger(f"aerofmu.fmu.{self.instance_name}")
        log.warning("abandoned after a fatal error; its files stay in %s", self.unzip_dir)

    def free(self) -> None:
        """Free the instance (after terminate, or after a fatal status) and its folder."""
        if self.freed:
            return
        self.freed = True
        self.slave.freeInstance()
        if self._owns_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
