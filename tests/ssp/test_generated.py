"""The ``ssp/*.ssp`` archives are build products (``aerofmu ssp``; not checked in): the
build is deterministic and what it writes matches its sources.

The session fixture ``ssp_archives`` builds them into ``ssp/`` (when missing or older than
their sources); here a second build into a temporary folder must give the same bytes,
member by member, and each archive's content must be its sources': the system of its
source file, each embedded FMU the unit as the toolkit builds it now (modelDescription and
bundled code and data), the parameter sets the ones in ``ssp/params/``.
"""

from __future__ import annotations

import io
import shutil
import zipfile

import pytest

from orchestrator.products import ARCHIVES, KEY_FILE, build_all, is_current, source_key
from orchestrator.ssp import load_system
from .helpers import REPO

SSP_DIR = REPO / "ssp"


def _members(path):
    with zipfile.ZipFile(path) as archive:
        return {info.filename: archive.read(info) for info in archive.infolist()}


def test_building_twice_gives_identical_bytes(ssp_archives, tmp_path):
    written = build_all(tmp_path, sources=SSP_DIR)
    assert sorted(p.name for p in written if p.suffix == ".ssp") == sorted(ARCHIVES)
    for path in written:
        relative = path.relative_to(tmp_path)
        first = ssp_archives / relative
        if path.suffix != ".ssp":
            assert path.read_bytes() == first.read_bytes(), f"ssp/{relative} differs between builds"
            continue
        again, before = _members(path), _members(first)
        assert list(again) == list(before), f"ssp/{relative}: other members"
        for name in before:
            assert again[name] == before[name], f"ssp/{relative}!/{name} differs between builds"
    assert (tmp_path / KEY_FILE).read_text().strip() == source_key()


@pytest.mark.parametrize("archive", [a for a in ARCHIVES if a.startswith("generic_transport")])
def test_each_embedded_fmu_is_the_unit_as_built_from_its_sources(ssp_archives, built, archive):
    members = _members(ssp_archives / archive)
    fmus = {name: data for name, data in members.items() if name.endswith(".fmu")}
    assert {name.rsplit("/", 1)[-1] for name in fmus} == {
        "Airframe.fmu", f"{'Turbojet' if 'turbojet' in archive else 'Turbofan'}.fmu",
        "FuelSystem.fmu", "Structure.fmu", "FlightControl.fmu"}
    for name, data in fmus.items():
        model = name.rsplit("/", 1)[-1][:-4]
        with zipfile.ZipFile(io.BytesIO(data)) as inner:
            embedded = {n: inner.read(n) for n in inner.namelist()}
        fresh = _members(built(model))
        assert embedded["modelDescription.xml"] == fresh["modelDescription.xml"], name
        code = {n for n in fresh if n.startswith("resources/aerofmu_")
                and n != "resources/aerofmu_python.cfg"}   # the tests' build records the venv
        assert code and code <= set(embedded), name
        for entry in code:
            assert embedded[entry] == fresh[entry], f"{archive}!/{name}!/{entry}"


def test_the_parameter_sets_are_the_systems_defaults(ssp_archives):
    from orchestrator.aircraft.systems import CRUISE_START, DEFAULT_LOADING
    from orchestrator.ssp.parameters import load_parameter_values

    params = ssp_archives / "params"
    assert load_parameter_values(params / "default_loading.ssv") == pytest.approx(DEFAULT_LOADING)
    assert load_parameter_values(params / "cruise_start.ssv") == pytest.approx(CRUISE_START)


def test_a_changed_source_makes_the_archives_stale(ssp_archives, tmp_path):
    from orchestrator import products

    assert is_current(ssp_archives)
    skip = shutil.ignore_patterns("__pycache__", "generated", "*.pyc")
    for top in products.SOURCES:
        shutil.copytree(REPO / top, tmp_path / top, ignore=skip)
    key = source_key(tmp_path)
    assert key == source_key()
    for changed in ("fmus/fuel/tables.py", "orchestrator/ssp/writer.py", "ssp/src/oscillator_pair.toml"):
        original = (tmp_path / changed).read_bytes()
        (tmp_path / changed).write_bytes(original + b"\n")
        assert source_key(tmp_path) != key, changed
        (tmp_path / changed).write_bytes(original)
    (tmp_path / "fmus" / "fuel" / "README.md").write_text("prose only")
    assert source_key(tmp_path) == key


def test_embedded_fmus_do_not_depend_on_the_machine_that_wrote_them(ssp_archives):
    # no recorded interpreter paths: the same bytes are generated in any checkout or venv
    with zipfile.ZipFile(ssp_archives / "oscillator_pair.ssp") as archive:
        fmu = io.BytesIO(archive.read("resources/Oscillator.fmu"))
    with zipfile.ZipFile(fmu) as inner:
        assert "resources/aerofmu_python.cfg" not in inner.namelist()


def test_the_archives_are_self_contained(ssp_archives):
    system = load_system(ssp_archives / "oscillator_pair.ssp")
    assert system.components["a"].source.name == "Oscillator.fmu"
    assert system.components["a"].source.is_file()          # extracted from the archive
    assert system.components["damper_ab"].source.name == "Damper.fmu"
    assert [c.label for c in system.connections] == [
        "a.v -> damper_ab.velocity", "damper_ab.force -> b.force",
        "b.v -> damper_ba.velocity", "damper_ba.force -> a.force"]
