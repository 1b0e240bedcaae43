"""The port contract (``fmus/contract.toml``) and its SSP signal-dictionary twin.

:func:`contract_problems` is what ``aerofmu build`` runs to refuse a unit whose ports
break its role's contract; :func:`signal_dictionary_xml` writes the ``.ssb`` files in
``ssp/signals/``.
"""

from __future__ import annotations

import re
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from .ports import PortTable
from .units import parse_unit

CONTRACT_FILE = Path(__file__).resolve().parent.parent / "contract.toml"
SSB_NS = "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
AEROFMU_NS = "urn:aerofmu:contract"
ANNOTATION_TYPE = "org.aerofmu.contract"
_PLACEHOLDERS = {"{name}": "[a-z0-9]+", "{k}": "[1-9][0-9]*"}


@dataclass(frozen=True)
class ContractPort:
    name: str
    causality: str
    unit: str
    description: str
    type: str = "Real"     #: a fifth element of the row names another type ("Integer")

    @property
    def pattern(self) -> re.Pattern:
        """The port names this row stands for (one, unless it has a placeholder)."""
        text = re.escape(self.name)
        for placeholder, regex in _PLACEHOLDERS.items():
            text = text.replace(re.escape(placeholder), regex)
        return re.compile(text)

    @property
    def is_pattern(self) -> bool:
        return any(p in self.name for p in _PLACEHOLDERS)


@dataclass(frozen=True)
class Role:
    name: str
    fmus: tuple[str, ...]
    description: str
    ports: tuple[ContractPort, ...]


def load_contract(path: Path = CONTRACT_FILE) -> dict[str, Role]:
    """The roles of the contract file, by name."""
    with open(path, "rb") as file:
        document = tomllib.load(file)
    return {name: Role(name, tuple(section["fmus"]), section["description"],
                       tuple(ContractPort(*row) for row in section["ports"]))
            for name, section in document["roles"].items()}


def contract_problems(ports: PortTable, role: Role) -> list[str]:
    """Every way ``ports`` breaks ``role``: missing ports, wrong causality, type or unit."""
    problems = []
    table = ports.by_name()
    for entry in role.ports:
        matches = [p for name, p in table.items() if entry.pattern.fullmatch(name)]
        if not matches:
            problems.append(f"{role.name}: missing {entry.causality} '{entry.name}' [{entry.unit}]")
        for port in matches:
            if port.causality != entry.causality:
                problems.append(f"{role.name}: '{port.name}' is {port.causality}, "
                                f"the contract says {entry.causality}")
            if port.type != entry.type:
                problems.append(f"{role.name}: '{port.name}' is {port.type}, "
                                f"the contract says {entry.type}")
            elif port.type == "Real" and parse_unit(port.unit) != parse_unit(entry.unit):
                problems.append(f"{role.name}: '{port.name}' has unit {port.unit!r}, "
                                f"the contract says {entry.unit!r}")
    return problems


def signal_dictionary_xml(role: Role) -> bytes:
    """The SSP 1.0 signal dictionary (``.ssb``) of a role, causality kept in an annotation."""
    ET.register_namespace("ssb", SSB_NS)
    ET.register_namespace("ssc", SSC_NS)
    ET.register_namespace("aerofmu", AEROFMU_NS)
    root = ET.Element(f"{{{SSB_NS}}}SignalDictionary",
                      {"version": "1.0", "id": role.name, "description": role.description,
                       "generationTool": "aerofmu ssp"})
    for entry in role.ports:
        element = ET.SubElement(root, f"{{{SSB_NS}}}DictionaryEntry",
                                {"name": entry.name, "description": entry.description})
        ET.SubElement(element, f"{{{SSC_NS}}}{entry.type}",
                      {"unit": entry.unit} if entry.type == "Real" else {})
        annotations = ET.SubElement(element, f"{{{SSB_NS}}}Annotations")
        annotation = ET.SubElement(annotations, f"{{{SSC_NS}}}Annotation", {"type": ANNOTATION_TYPE})
        attributes = {"causality": entry.causality}
        if entry.is_pattern:
            attributes["pattern"] = entry.pattern.pattern
        ET.SubElement(annotation, f"{{{AEROFMU_NS}}}Port", attributes)
    units = ET.SubElement(root, f"{{{SSB_NS}}}Units")
    for name in sorted({entry.unit for entry in role.ports}):
        unit = ET.SubElement(units, f"{{{SSC_NS}}}Unit", {"name": name})
        ET.SubElement(unit, f"{{{SSC_NS}}}BaseUnit", parse_unit(name).base_unit_attributes())
    annotations = ET.SubElement(root, f"{{{SSB_NS}}}Annotations")
    annotation = ET.SubElement(annotations, f"{{{SSC_NS}}}Annotation", {"type": ANNOTATION_TYPE})
    ET.SubElement(annotation, f"{{{AEROFMU_NS}}}Role", {"fmus": " ".join(role.fmus)})
    ET.indent(root)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def write_signal_dictionaries(directory: Path, contract: dict[str, Role] | None = None) -> list[Path]:
    """Write ``<Role>.ssb`` for every role into ``directory``; returns the paths written."""
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for role in (contract or load_contract()).values():
        path = directory / f"{role.name}.ssb"
        path.write_bytes(signal_dictionary_xml(role))
        written.append(path)
    return written
