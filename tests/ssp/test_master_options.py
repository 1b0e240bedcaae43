"""A system's own master settings (algorithm, extrapolation): authored, written as
aerofmu's SSD annotation, read back, used by `aerofmu run` and simulate() where the user
sets none, overridden by the command line; bad values refused naming the element."""

from __future__ import annotations

import json
import zipfile

import pytest
from lxml import etree

from orchestrator.aircraft.flights import OPTIONS
from orchestrator.aircraft.systems import system_path
from orchestrator.cli import main
from orchestrator.run import simulate
from orchestrator.ssp import load_system, write_ssp
from orchestrator.ssp.authoring import load_authoring
from orchestrator.system import SystemDefinitionError

from .helpers import PAIR_SOURCE, pair_system
from .test_writer import _assert_valid


@pytest.fixture
def tuned_pair(pair_fmus, tmp_path):
    """The demonstration pair asking for Jacobi with linear extrapolation, as an .ssp."""
    system = pair_system(pair_fmus)
    system.master_options = {"algorithm": "jacobi", "extrapolation": 1}
    return write_ssp(system, tmp_path / "tuned.ssp")


def test_the_settings_are_written_as_an_annotation_and_read_back(tuned_pair):
    with zipfile.ZipFile(tuned_pair) as archive:
        ssd = archive.read("SystemStructure.ssd")
    _assert_valid("SystemStructureDescription.xsd", ssd)
    master, = etree.fromstring(ssd).iter("{urn:aerofmu:ssp:master:1}Master")
    assert dict(master.attrib) == {"algorithm": "jacobi", "extrapolation": "1"}
    assert master.getparent().get("type") == "org.aerofmu.master"
    assert load_system(tuned_pair).master_options == {"algorithm": "jacobi", "extrapolation": 1}


def test_a_run_uses_them_unless_the_command_line_says_otherwise(tuned_pair, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)     # the default results file goes to results/ here
    report = tmp_path / "report.json"
    assert main(["run", str(tuned_pair), "--stop-time", "0.05", "--no-progress", "--report", str(report)]) == 0
    first = json.loads(report.read_text())
    assert (first["algorithm"], first["extrapolation"]) == ("jacobi", 1)
    assert main(["run", str(tuned_pair), "--stop-time", "0.05", "--no-progress", "--report", str(report),
                 "--algorithm", "gauss-seidel", "--extrapolation", "0"]) == 0
    second = json.loads(report.read_text())
    assert (second["algorithm"], second["extrapolation"]) == ("gauss-seidel", 0)
    # and simulate() with no options
    result = simulate(load_system(tuned_pair), stop_time=0.05, progress=False)
    assert (result.report["algorithm"], result.report["extrapolation"]) == ("jacobi", 1)


def test_a_system_without_settings_runs_with_the_masters_defaults(pair_fmus):
    result = simulate(pair_system(pair_fmus), stop_time=0.05, progress=False)
    assert (result.report["algorithm"], result.report["extrapolation"]) == ("gauss-seidel", 0)


@pytest.mark.usefixtures("ssp_archives")
def test_the_aircraft_archives_carry_the_flights_own_settings():
    # a consistency check between the archive and orchestrator.aircraft.flights.OPTIONS
    for engine in ("turbofan", "turbojet"):
        options = load_system(system_path(engine)).master_options
        assert options == {"algorithm": OPTIONS.algorithm, "extrapolation": OPTIONS.extrapolation}


@pytest.mark.parametrize("experiment, message", [
    ('algorithm = "fast"', r"\[experiment\]: master option algorithm = 'fast' is not one of jacobi, "
                           "gauss-seidel, iterative"),
    ("extrapolation = 2", r"\[experiment\]: master option extrapolation = 2 is not one of 0, 1"),
    ("extrapolation = true", r"master option extrapolation = True is not one of 0, 1"),
])
def test_bad_authored_settings_are_refused_naming_the_file(tmp_path, experiment, message):
    text = PAIR_SOURCE.read_text().replace("[experiment]", f"[experiment]\n{experiment}", 1)
    source = tmp_path / PAIR_SOURCE.name
    source.write_text(text)
    with pytest.raises(SystemDefinitionError, match=message):
        load_authoring(source, fmu_dir=tmp_path)


@pytest.mark.parametrize("attributes, message", [
    ('algorithm="fast"', r"<aerofmu:Master>: master option algorithm = 'fast' is not one of"),
    ('extrapolation="linear"', r"<aerofmu:Master>: extrapolation='linear' is not 0 or 1"),
])
def test_bad_annotated_settings_are_refused_naming_the_element(ssd_folder, attributes, message):
    experiment = (f'<ssd:DefaultExperiment><ssd:Annotations><ssc:Annotation type="org.aerofmu.master">'
                  f'<aerofmu:Master xmlns:aerofmu="urn:aerofmu:ssp:master:1" {attributes}/>'
                  '</ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>')
    folder = ssd_folder('<ssd:System name="empty"/>', after_system=experiment)
    with pytest.raises(SystemDefinitionError, match=message):
        load_system(folder)
