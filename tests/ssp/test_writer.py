"""Writing systems as SSP 1.0 archives: schema-valid, deterministic, read back unchanged."""

from __future__ import annotations

import math
import os
import zipfile
from pathlib import Path

import pytest
from lxml import etree

import fmpy.ssp
from orchestrator.ssp import SystemBuilder, load_authoring, load_system, write_ssp
from orchestrator.system import SystemDefinitionError
from .helpers import PAIR_PARAMETERS, PAIR_STEP, PAIR_STOP, pair_system

SCHEMA_DIR = Path(fmpy.ssp.__file__).parent / "schema"


def _schema(name: str) -> etree.XMLSchema:
    return etree.XMLSchema(etree.parse(str(SCHEMA_DIR / name)))


def _assert_valid(schema_file: str, data: bytes) -> None:
    schema = _schema(schema_file)
    document = etree.fromstring(data)
    assert schema.validate(document), "\n".join(str(e) for e in schema.error_log)


def test_written_archive_is_valid_ssp_1_0(pair_ssp):
    with zipfile.ZipFile(pair_ssp) as archive:
        names = archive.namelist()
        ssd = archive.read("SystemStructure.ssd")
    # two FMUs, two instances each
    assert names == ["SystemStructure.ssd", "resources/Damper.fmu", "resources/Oscillator.fmu"]
    _assert_valid("SystemStructureDescription.xsd", ssd)
    text = ssd.decode()
    for literal in ("<ssd:SystemStructureDescription", "<ssc:Real unit=\"m/s\"/>",
                    '<osp:FixedStepAlgorithm baseStepSize="0.01"/>', "<ssv:ParameterSet"):
        assert literal in text
    assert "generationDateAndTime" not in text
    # The inline parameter sets are valid ssv:ParameterSets (the SSD schema checks them laxly).
    inline = etree.fromstring(ssd).findall(".//{http://ssp-standard.org/SSP1/SystemStructureParameterValues}ParameterSet")
    assert len(inline) == 4
    for parameter_set in inline:
        _assert_valid("SystemStructureParameterValues.xsd", etree.tostring(parameter_set))


def test_parameter_files_are_valid_ssv_and_read_back(tmp_path, pair_fmus):
    path = write_ssp(pair_system(pair_fmus), tmp_path / "pair.ssp", parameter_files=True)
    with zipfile.ZipFile(path) as archive:
        assert sorted(archive.namelist()) == ["SystemStructure.ssd", "resources/Damper.fmu",
                                              "resources/Oscillator.fmu", "resources/a.ssv",
                                              "resources/b.ssv", "resources/damper_ab.ssv",
                                              "resources/damper_ba.ssv"]
        _assert_valid("SystemStructureParameterValues.xsd", archive.read("resources/b.ssv"))
        _assert_valid("SystemStructureDescription.xsd", archive.read("SystemStructure.ssd"))
    system = load_system(path)
    assert system.components["b"].parameters == PAIR_PARAMETERS["b"]


def test_round_trip_keeps_the_system(pair_ssp, pair_fmus):
    original = pair_system(pair_fmus)
    system = load_system(pair_ssp)
    assert (system.name, system.step_size, system.stop_time, system.start_time) == (
        "oscillator_pair", PAIR_STEP, PAIR_STOP, 0.0)
    assert system.description == original.description
    assert system.connections == original.connections
    for name, component in original.components.items():
        assert system.components[name].parameters == component.parameters
        assert system.components[name].connectors == component.connectors


def test_writing_is_deterministic(tmp_path, pair_fmus):
    first = write_ssp(pair_system(pair_fmus), tmp_path / "one.ssp")
    second = write_ssp(pair_system(pair_fmus), tmp_path / "two.ssp")
    assert first.read_bytes() == second.read_bytes()
    with zipfile.ZipFile(first) as archive:
        assert {info.date_time for info in archive.infolist()} == {(2020, 1, 1, 0, 0, 0)}


def test_unit_conversion_is_left_to_ssp_and_the_rest_written_as_transformation(tmp_path, engine_fmu):
    # K -> K with 0.5x + 10: written as is; reading gives it back.
    system = (SystemBuilder("egt", step_size=0.1)
              .add("hot", engine_fmu).add("cold", engine_fmu)
              .connect("hot.exhaust_gas_temperature", "cold.ambient_temperature", factor=0.5, offset=10.0)
              .build())
    path = write_ssp(system, tmp_path / "egt.ssp", embed_fmus=False)
    text = zipfile.ZipFile(path).read("SystemStructure.ssd").decode()
    assert '<ssc:LinearTransformation factor="0.5" offset="10.0"/>' in text
    relative = Path(os.path.relpath(engine_fmu, tmp_path)).as_posix()
    assert f'source="{relative}"' in text   # referenced relative to the archive's folder
    (connection,) = load_system(path).connections
    assert (connection.factor, connection.offset) == (0.5, 10.0)


def test_different_step_rates_are_written_as_osp_hints(tmp_path, oscillator_fmu):
    system = (SystemBuilder("rates", step_size=0.01).add("fast", oscillator_fmu, step_divisor=4)
              .add("medium", oscillator_fmu, step_divisor=2).add("slow", oscillator_fmu).build())
    path = write_ssp(system, tmp_path / "rates.ssp", embed_fmus=False)
    text = zipfile.ZipFile(path).read("SystemStructure.ssd").decode()
    assert 'baseStepSize="0.0025"' in text and '<osp:StepSizeHint value="0.005"/>' in text
    read = load_system(path)
    assert read.step_size == 0.01
    assert {n: c.step_divisor for n, c in read.components.items()} == {"fast": 4, "medium": 2, "slow": 1}


def test_step_multiples_are_written_as_osp_hints_with_the_macro_step(tmp_path, oscillator_fmu):
    """A component that steps every m macro steps: libcosim's reading (base step 0.01, the
    hint a multiple of it) is the same schedule; aerofmu's annotation names the macro step
    so that this reader makes it a multiple again, not the others divisors."""
    system = (SystemBuilder("rates", step_size=0.01).add("slow", oscillator_fmu, step_multiple=5)
              .add("fast", oscillator_fmu).build())
    path = write_ssp(system, tmp_path / "rates.ssp", embed_fmus=False)
    ssd = zipfile.ZipFile(path).read("SystemStructure.ssd")
    _assert_valid("SystemStructureDescription.xsd", ssd)
    text = ssd.decode()
    assert 'baseStepSize="0.01"' in text and '<osp:StepSizeHint value="0.05"/>' in text
    assert '<aerofmu:Master stepSize="0.01"/>' in text
    read = load_system(path)
    assert read.step_size == 0.01
    assert {n: (c.step_divisor, c.step_multiple) for n, c in read.components.items()} == \
        {"slow": (1, 5), "fast": (1, 1)}


def test_the_system_carries_omsimulators_simulation_information(tmp_path, oscillator_fmu):
    # OMSimulator 3.0 needs it to import the system at all; it ignores step hints, so the
    # fixed-step master gets the base step (the fastest component's step), 0.01 / 4 here.
    system = (SystemBuilder("rates", step_size=0.01).add("fast", oscillator_fmu, step_divisor=4)
              .add("slow", oscillator_fmu).build())
    path = write_ssp(system, tmp_path / "rates.ssp", embed_fmus=False)
    ssd = zipfile.ZipFile(path).read("SystemStructure.ssd")
    _assert_valid("SystemStructureDescription.xsd", ssd)
    root = etree.fromstring(ssd)
    ssd_ns = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
    body = root.find(f"{ssd_ns}System")
    assert body[-1].tag == f"{ssd_ns}Annotations"    # the schema's place: after the connections
    (annotation,) = list(body[-1])                     # OMSimulator reads only the first one
    assert annotation.get("type") == "org.openmodelica"
    (master,) = annotation.iter("{*}FixedStepMaster")
    assert dict(master.attrib) == {"description": "oms-ma", "stepSize": "0.0025",
                                   "absoluteTolerance": "0.0001", "relativeTolerance": "0.0001"}
    # OMSimulator matches literal prefixes (pugixml knows no namespaces)
    assert b"<oms:Annotations>\n" in ssd and b"<oms:SimulationInformation>" in ssd
    # without the OSP annotation the reader finds the same schedule from it and the hints
    experiment = root.find(f"{ssd_ns}DefaultExperiment")
    experiment.remove(experiment.find(f"{ssd_ns}Annotations"))
    folder = tmp_path / "oms_only"
    folder.mkdir()
    for component in body.iter(f"{ssd_ns}Component"):   # sources relative to the new folder
        component.set("source", os.path.relpath(oscillator_fmu, folder))
    (folder / "SystemStructure.ssd").write_bytes(etree.tostring(root))
    read = load_system(folder)
    assert read.step_size == 0.01
    assert {n: c.step_divisor for n, c in read.components.items()} == {"fast": 4, "slow": 1}


def test_unconnected_inputs_are_not_declared(pair_ssp, tmp_path, oscillator_fmu, engine_fmu):
    system = (SystemBuilder("open", step_size=0.1).add("engine", engine_fmu).add("mass", oscillator_fmu)
              .connect("engine.net_thrust", "mass.force").build())
    system.components["engine"].connectors["throttle"] = system.components["mass"].connectors["force"].__class__(
        "throttle", "input", "Real", "1")
    text = zipfile.ZipFile(write_ssp(system, tmp_path / "open.ssp", embed_fmus=False)).read(
        "SystemStructure.ssd").decode()
    assert 'name="throttle"' not in text and 'name="force" kind="input"' in text


# --- builder ---

@pytest.mark.parametrize("call, message", [
    (lambda b: b.connect("a.x", "b.v"), "causality mismatch, output cannot feed output"),
    (lambda b: b.connect("a.x", "b.force"), "units 'm' and 'N' are not convertible"),
    (lambda b: b.connect("a.nothing", "b.force"), "Oscillator.fmu/modelDescription.xml has no variable 'nothing'"),
    (lambda b: b.connect("c.x", "b.force"), "no component 'c'"),
    (lambda b: b.connect("a", "b.force"), "write ports as 'component.variable'"),
    (lambda b: b.set("a", x=1.0), "a.x has causality 'output'"),
    (lambda b: b.set("a", substeps=2.5), "a.substeps is Integer; 2.5 does not fit"),
    (lambda b: b.set("a", mass=True), "a.mass is Real; True does not fit"),
    (lambda b: b.add("a", "missing.fmu"), "component 'a' added twice"),
    (lambda b: b.add("c", "missing.fmu"), "FMU file missing.fmu not found"),
    (lambda b: b.add("c.d", "missing.fmu"), "without '.'"),
])
def test_builder_refuses_mistakes(call, message, oscillator_fmu):
    builder = SystemBuilder("s").add("a", oscillator_fmu).add("b", oscillator_fmu)
    with pytest.raises(SystemDefinitionError, match=message.replace(".", r"\.").replace("(", r"\(").replace(")", r"\)")):
        call(builder)


def test_builder_connects_with_suppressed_unit_conversion(oscillator_fmu, engine_fmu):
    system = (SystemBuilder("s").add("a", oscillator_fmu).add("b", oscillator_fmu)
              .connect("a.v", "b.force", factor=2.0, suppress_unit_conversion=True).build())
    (connection,) = system.connections
    assert connection.label == "a.v -> b.force" and connection.factor == 2.0
    assert system.components["a"].connectors["v"].unit == "m/s"
    system = (SystemBuilder("s").add("hot", engine_fmu).add("cold", engine_fmu)
              .connect("hot.inlet_mass_flow", "cold.mach", suppress_unit_conversion=True).build())
    assert system.connections[0].factor == 1.0


# --- TOML authoring ---

def test_toml_authoring(tmp_path, oscillator_fmu):
    source = tmp_path / "pair.toml"
    source.write_text(f'''
name = "pair"
description = "two oscillators"
[experiment]
stop = {PAIR_STOP}
step = {PAIR_STEP}
[components.a]
fmu = "fmus/{oscillator_fmu.name}"
parameters = {{ mass = 1.0, x0 = 1.0 }}
[components.b]
fmu = "fmus/{oscillator_fmu.name}"
step_divisor = 2
parameters = {{ mass = 2.0, x0 = 0.0, damping = 0.5 }}
[components.c]
fmu = "fmus/{oscillator_fmu.name}"
step_multiple = 3
[[connections]]
from = "a.v"
to = "b.force"
suppress_unit_conversion = true
[[connections]]
from = "b.v"
to = "a.force"
factor = -1.5
suppress_unit_conversion = true
''')
    authored = load_authoring(source, fmu_dir=oscillator_fmu.parent)
    system = authored.system
    assert authored.fmu_paths == {"a": "fmus/Oscillator.fmu", "b": "fmus/Oscillator.fmu",
                                  "c": "fmus/Oscillator.fmu"}
    assert authored.interfaces["a"].variables["force"].unit == "N"
    assert system.components["b"].parameters == PAIR_PARAMETERS["b"]
    assert system.components["b"].step_divisor == 2
    assert (system.components["c"].step_multiple, system.components["a"].step_multiple) == (3, 1)
    assert [c.factor for c in system.connections] == [1.0, -1.5]
    assert math.isclose(system.step_size, PAIR_STEP) and system.source == source


@pytest.mark.parametrize("text, message", [
    ('name = "x"\ncolour = 1', r"unknown key\(s\) colour"),
    ('[components.a]\nfmu = "X.fmu"\nparams = {}', r"\[components\.a\]: unknown key\(s\) params"),
    ('[components.a]\nparameters = {}', r"\[components\.a\]: missing 'fmu'"),
    ('[components.a]\nfmu = "Oscillator.fmu"\n[[connections]]\nfrom = "a.x"', r"\[\[connections\]\] #1: 'to'"),
    ('name = ', "Invalid"),
    ('[components.a]\nfmu = "Oscillator.fmu"\nstep_multiple = 0',
     r"\[components\.a\]: component 'a': step_multiple 0 must be a positive integer"),
    ('[components.a]\nfmu = "Oscillator.fmu"\nstep_multiple = 2\nstep_divisor = 2',
     r"\[components\.a\]: component 'a': step_divisor or step_multiple, not both"),
])
def test_toml_mistakes_name_the_place(text, message, tmp_path, oscillator_fmu):
    source = tmp_path / "bad.toml"
    source.write_text(text)
    with pytest.raises(SystemDefinitionError, match=message):
        load_authoring(source, fmu_dir=oscillator_fmu.parent)


def test_different_fmus_of_one_file_name_are_both_embedded(tmp_path, oscillator_fmu):
    other = tmp_path / "variant" / "Oscillator.fmu"
    other.parent.mkdir()
    other.write_bytes(oscillator_fmu.read_bytes())
    system = SystemBuilder("two").add("a", oscillator_fmu).add("b", other).add("c", oscillator_fmu).build()
    path = write_ssp(system, tmp_path / "two.ssp")
    assert zipfile.ZipFile(path).namelist() == ["SystemStructure.ssd", "resources/Oscillator.fmu",
                                                "resources/Oscillator_2.fmu"]
    read = load_system(path)
    assert [read.components[n].source.name for n in "abc"] == ["Oscillator.fmu", "Oscillator_2.fmu", "Oscillator.fmu"]
