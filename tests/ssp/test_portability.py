"""Connections other masters would not run as this one does (orchestrator/ssp/portability.py),
and the generated systems in ssp/: each carries OMSimulator's SimulationInformation and
has no such connection, so it runs unchanged in OMSimulator, libcosim and fmpy.ssp.

The OMSimulator behaviour these rules stand for was read in its source (v3.0.0:
``Connection::isValidUnits`` compares the SI exponents of both ends' BaseUnits; no
``LinearTransformation`` is read anywhere) and seen in runs (docs/omsimulator.md); the
run itself is tests/test_omsimulator.py, which needs OMSimulator installed.
"""

from __future__ import annotations

import logging
import math
import zipfile
from pathlib import Path
from types import SimpleNamespace

import pytest
from lxml import etree

from orchestrator.products import ARCHIVES
from orchestrator.ssp import SystemBuilder, load_system, write_ssp
from orchestrator.ssp.portability import portability_problems
from orchestrator.system import Component, Connection, Connector, System, SystemDefinitionError
from .helpers import REPO

GENERATED = [REPO / "ssp" / name for name in ARCHIVES]   #: built by the ssp_archives fixture


def _system(start_unit, end_unit, factor=1.0, offset=0.0):
    """Two components joined by one Real connection between the given units."""
    components = {
        "a": Component("a", Path("a.fmu"), {"y": Connector("y", "output", "Real", start_unit)}),
        "b": Component("b", Path("b.fmu"), {"u": Connector("u", "input", "Real", end_unit)}),
    }
    interfaces = {name: SimpleNamespace(units={}, label=f"{name}.fmu") for name in components}
    return System("s", components, [Connection("a", "y", "b", "u", factor, offset)]), interfaces


@pytest.mark.parametrize("units, transformation, problem", [
    (("m/s", "N"), (1.0, 0.0), "m/s -> N are different quantities (OMSimulator refuses"),
    (("1", "rad"), (1.0, 0.0), "1 -> rad are different quantities"),          # rad is a base unit in both
    (("kN", "N"), (1000.0, 0.0), "kN -> N need a conversion, which libcosim and fmpy.ssp do not apply"),
    (("deg", "rad"), (math.pi / 180, 0.0), "deg -> rad need a conversion"),
    (("degC", "K"), (1.0, 273.15), "degC -> K need a conversion"),
    (("N", "N"), (-3.0, 0.5), "value x -3.0 + 0.5, a linear transformation, which OMSimulator and fmpy.ssp ignore"),
])
def test_each_kind_of_connection_other_masters_would_run_differently_is_named(units, transformation, problem):
    system, interfaces = _system(*units, *transformation)
    (message,) = portability_problems(system, interfaces)
    assert message.startswith("connection a.y -> b.u: ") and problem in message


@pytest.mark.parametrize("units", [("N", "N"), ("m/s", "m.s-1"), ("kg.m2", "m2.kg")])
def test_equal_units_with_nothing_to_transform_are_portable(units):
    assert portability_problems(*_system(*units)) == []


def test_the_message_says_what_each_master_does_and_what_to_do():
    (message,) = portability_problems(*_system("m/s", "N"))
    assert message == ("connection a.y -> b.u: m/s -> N are different quantities (OMSimulator refuses "
                       "the connection; libcosim and fmpy.ssp pass the number on unconverted); put the "
                       "change of quantity in a component")


@pytest.mark.parametrize("units, written", [(("N", None), "N -> no unit"), ((None, "N"), "no unit -> N")])
def test_a_unit_on_one_end_only_is_a_different_quantity(units, written):
    (message,) = portability_problems(*_system(*units))
    assert f": {written} are different quantities" in message


def test_units_declared_only_by_an_fmu_are_understood():
    # psi: not a name the project's parser knows, declared in the FMU's UnitDefinitions
    from fmus.toolkit.units import SIUnit

    system, interfaces = _system("psi", "Pa")
    interfaces["a"].units["psi"] = SIUnit.from_base_unit_attributes(
        {"kg": "1", "m": "-1", "s": "-2", "factor": "6894.757293168361"})
    (message,) = portability_problems(system, interfaces)
    assert "psi -> Pa need a conversion" in message
    interfaces["a"].units["psi"] = SIUnit.from_base_unit_attributes({"kg": "1", "m": "-1", "s": "-2"})
    assert portability_problems(system, interfaces) == []   # declared as Pa itself: nothing to convert


def test_a_declaration_contradicting_a_known_unit_names_the_fmu():
    from fmus.toolkit.units import SIUnit

    system, interfaces = _system("N", "N")
    interfaces["b"].units["N"] = SIUnit.from_base_unit_attributes({"m": "1"})
    with pytest.raises(SystemDefinitionError, match=r"^b\.fmu: unit 'N' is declared with BaseUnit"):
        portability_problems(system, interfaces)


def test_every_connection_is_checked_and_only_real_ones_between_declared_connectors():
    system, interfaces = _system("m/s", "N")
    system.components["a"].connectors["n"] = Connector("n", "output", "Integer")
    system.components["b"].connectors["k"] = Connector("k", "input", "Integer")
    system.connections[:0] = [Connection("a", "n", "b", "k"),          # Integer: no units
                              Connection("a", "y", "b", "nowhere")]    # end not declared
    system.connections.append(Connection("a", "y", "b", "u", 2.0))
    messages = portability_problems(system, interfaces)
    assert len(messages) == 2 and "different quantities" in messages[0] and "different" in messages[1]
    system.connections.insert(0, Connection("a", "nowhere", "b", "u"))   # start not declared
    assert len(portability_problems(system, interfaces)) == 2


def test_a_converted_connection_is_named_once_and_the_next_still_checked():
    system, interfaces = _system("kN", "N", 1000.0)      # the builder folds the conversion in
    system.components["a"].connectors["z"] = Connector("z", "output", "Real", "N")
    system.components["b"].connectors["w"] = Connector("w", "input", "Real", "N")
    system.connections.append(Connection("a", "z", "b", "w", -3.0))
    first, second = portability_problems(system, interfaces)
    assert "kN -> N need a conversion" in first and "linear transformation" not in first
    assert second.startswith("connection a.z -> b.w: value x -3.0 + 0.0, a linear transformation")


def test_the_writer_warns_about_each_such_connection(tmp_path, oscillator_fmu, caplog):
    system = (SystemBuilder("direct", step_size=0.01).add("a", oscillator_fmu).add("b", oscillator_fmu)
              .connect("a.v", "b.force", suppress_unit_conversion=True)
              .connect("b.x", "a.force", factor=2.0, suppress_unit_conversion=True).build())
    with caplog.at_level(logging.WARNING, logger="aerofmu.ssp"):
        write_ssp(system, tmp_path / "direct.ssp", embed_fmus=False)
    messages = [r.getMessage() for r in caplog.records if r.name == "aerofmu.ssp"]
    assert len(messages) == 2
    assert "system 'direct': connection a.v -> b.force: m/s -> N are different quantities" in messages[0]
    assert "connection b.x -> a.force: m -> N are different quantities" in messages[1]


def test_the_generated_systems_are_all_here(ssp_archives):
    assert sorted(p.name for p in ssp_archives.glob("*.ssp")) == [
        "generic_transport_turbofan.ssp", "generic_transport_turbojet.ssp", "oscillator_pair.ssp"]


@pytest.mark.usefixtures("ssp_archives")
@pytest.mark.parametrize("path", GENERATED, ids=lambda p: p.stem)
def test_every_generated_system_runs_alike_in_every_master(path):
    """OMSimulator's SimulationInformation at the OSP base step; no connection between
    different units, none needing a conversion, none transformed."""
    ssd = etree.fromstring(zipfile.ZipFile(path).read("SystemStructure.ssd"))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
          "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
    annotations = ssd.findall("ssd:System/ssd:Annotations/ssc:Annotation", ns)
    assert [a.get("type") for a in annotations] == ["org.openmodelica"]   # OMSimulator reads the first
    (master,) = annotations[0].findall("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", ns)
    (base,) = ssd.findall("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                          "osp:FixedStepAlgorithm", ns)
    assert master.get("description") == "oms-ma"
    assert float(master.get("stepSize")) == float(base.get("baseStepSize")) > 0
    assert not ssd.findall(".//ssc:LinearTransformation", ns)
    assert not [c for c in ssd.iter("{*}Connection") if c.get("suppressUnitConversion")]
    system = load_system(path)
    assert system.connections and portability_problems(system) == []
