"""Session fixtures: every FMU (the registered units and the toolkit's test units) is
built once per test session into a temporary folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from fmus.registry import UNITS
from fmus.toolkit.build import build_fmu

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
TEST_UNITS = {
    "Oscillator": f"{TESTS / 'units' / 'oscillator.py'}:OscillatorSlave",
    "StubEngine": f"{TESTS / 'units' / 'stub_engine.py'}:StubEngineSlave",
    "BaseExcitedMass": f"{TESTS / 'units' / 'base_excited_mass.py'}:BaseExcitedMassSlave",
    "Damper": f"{TESTS / 'units' / 'damper.py'}:DamperSlave",
}
ALL_UNITS = {**UNITS, **TEST_UNITS}


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fmus")


FOREIGN = {"CrashingGain": TESTS / "foreign" / "crashing_gain.py"}


@pytest.fixture(scope="session")
def foreign(tmp_path_factory):
    """Build on first use with pythonfmu's own builder; name -> path of the FMU."""
    from pythonfmu.builder import FmuBuilder

    folder = tmp_path_factory.mktemp("foreign")
    cache: dict[str, Path] = {}

    def get(name: str) -> Path:
        if name not in cache:
            cache[name] = Path(FmuBuilder.build_FMU(FOREIGN[name], dest=folder))
        return cache[name]

    return get


@pytest.fixture(scope="session")
def built(fmu_dir):
    """Build on first use; returns a function name -> path of the built FMU."""
    cache: dict[str, Path] = {}

    def get(name: str) -> Path:
        if name not in cache:
            cache[name] = build_fmu(ALL_UNITS[name], fmu_dir)
        return cache[name]

    return get


@pytest.fixture(scope="session")
def ssp_archives() -> Path:
    """The repository's ssp/ folder with its archives (build products, not checked in):
    built there once, as ``aerofmu ssp`` does, when missing or older than their sources
    (orchestrator/products.py), so a session reuses what an earlier one built."""
    from orchestrator.products import ensure_built

    return ensure_built(REPO / "ssp")
