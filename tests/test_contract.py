"""The port contract: its SSP signal dictionaries, and every FMU playing a role matches them."""

from __future__ import annotations

import re
from pathlib import Path

import fmpy
import pytest
from lxml import etree

from conftest import ALL_UNITS, REPO
from fmus.toolkit.contract import (AEROFMU_NS, SSB_NS, SSC_NS, load_contract,
                                   signal_dictionary_xml)
from fmus.toolkit.build import load_unit
from fmus.toolkit.units import SIUnit, parse_unit

SSP_SCHEMA = Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureSignalDictionary.xsd"
SIGNALS = REPO / "ssp" / "signals"
ROLES = load_contract()
NS = {"ssb": SSB_NS, "ssc": SSC_NS, "aerofmu": AEROFMU_NS}


def read_dictionary(path: Path) -> tuple[list[dict], set[str]]:
    """Entries (name, type, unit, causality, pattern, SI unit; an Integer has no unit) and
    the FMUs that play the role."""
    root = etree.parse(str(path), etree.XMLParser(resolve_entities=False, no_network=True)).getroot()
    units = {u.get("name"): SIUnit.from_base_unit_attributes(dict(u.find("ssc:BaseUnit", NS).attrib))
             for u in root.iterfind("ssb:Units/ssc:Unit", NS)}
    entries = []
    for entry in root.iterfind("ssb:DictionaryEntry", NS):
        port = entry.find("ssb:Annotations/ssc:Annotation/aerofmu:Port", NS)
        real, integer = entry.find("ssc:Real", NS), entry.find("ssc:Integer", NS)
        assert (real is None) != (integer is None), entry.get("name")
        unit = real.get("unit") if real is not None else None
        entries.append({"name": entry.get("name"), "type": "Real" if real is not None else "Integer",
                        "unit": unit, "si": units.get(unit), "causality": port.get("causality"),
                        "pattern": port.get("pattern")})
    fmus = set(root.find("ssb:Annotations/ssc:Annotation/aerofmu:Role", NS).get("fmus").split())
    return entries, fmus


@pytest.mark.parametrize("role", sorted(ROLES))
def test_signal_dictionaries_are_valid_ssp_and_up_to_date(role):
    schema = etree.XMLSchema(etree.parse(str(SSP_SCHEMA)))
    path = SIGNALS / f"{role}.ssb"
    assert schema.validate(etree.parse(str(path))), schema.error_log
    assert path.read_bytes() == signal_dictionary_xml(ROLES[role]), "run `aerofmu ssp`"


INTERFACES = REPO / "docs" / "interfaces.md"          # the repository's copy of the contract
SHARED_INTERFACES = REPO.parent / "shared" / "interfaces.md"


def test_the_contract_matches_interfaces_md():
    text = INTERFACES.read_text()
    for role in ROLES.values():
        for entry in role.ports:
            stem = entry.name.split("{")[0].rstrip("_")
            assert stem in text, f"{role.name}.{entry.name} is not in docs/interfaces.md"


def test_docs_interfaces_md_is_the_shared_contract():
    """NEEDS ../shared/interfaces.md (the team's shared folder beside this checkout).

    In a plain clone there is no such folder and this one test is skipped, saying so; the
    contract itself is still checked against the copy in docs/ above.
    """
    if not SHARED_INTERFACES.exists():
        pytest.skip(f"needs {SHARED_INTERFACES} (the shared folder beside the checkout); "
                    "docs/interfaces.md is checked against the code without it")
    assert INTERFACES.read_text() == SHARED_INTERFACES.read_text(), \
        "docs/interfaces.md differs from ../shared/interfaces.md: copy the shared one over"


def _role_players():
    """(FMU name, role) for every unit that declares a role."""
    roles = ((name, load_unit(source)[0].role) for name, source in ALL_UNITS.items())
    return sorted((name, role) for name, role in roles if role)


def test_units_a_role_names_declare_that_role():
    for role in ROLES.values():
        for name in set(role.fmus) & set(ALL_UNITS):
            assert load_unit(ALL_UNITS[name])[0].role == role.name, name


@pytest.mark.parametrize("name, role", _role_players())
def test_every_fmu_matches_its_role_signal_dictionary(built, name, role):
    entries, _ = read_dictionary(SIGNALS / f"{role}.ssb")
    md = fmpy.read_model_description(str(built(name)))
    variables = {v.name: v for v in md.modelVariables}
    for entry in entries:
        if entry["pattern"]:
            matches = [v for n, v in variables.items() if re.fullmatch(entry["pattern"], n)]
        else:
            matches = [variables[entry["name"]]] if entry["name"] in variables else []
        assert matches, f"{name} lacks {entry['name']}"
        for variable in matches:
            assert variable.causality == entry["causality"], variable.name
            assert variable.type == entry["type"], variable.name
            if entry["type"] == "Real":
                assert parse_unit(variable.unit) == entry["si"], variable.name
