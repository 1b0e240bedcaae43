"""FMI 1.0 and FMI 3.0 co-simulation model descriptions, read into FMI 2.0 terms.

The master works in FMI 2.0's vocabulary (types Real, Integer, Boolean, String,
Enumeration; causalities parameter, calculatedParameter, input, output, local). Here
the other two versions are mapped onto it:

* FMI 1.0 (Co-Simulation 1.0, section 2 and Model Exchange 1.0, section 2.4): the
  model identifier is an attribute of ``fmiModelDescription``; co-simulation is
  announced by ``<Implementation>``; ``causality="internal"|"none"`` is local, and
  ``variability="parameter"`` makes a parameter of variability fixed (as fmpy reads
  it); an enumeration's items are numbered 1, 2, ... in their order (1.0 has no
  ``value``); there is no ModelStructure and no FMU state.
* FMI 3.0 (section 2.4): the type is the element name; Float64 is Real; Int8, UInt8,
  Int16, UInt16 and Int32 are Integer (their values fit an fmi2Integer); Boolean,
  String and Enumeration keep their names; Float32, UInt32, Int64, UInt64, Binary and
  Clock keep their FMI 3.0 names and are not coupled (see :data:`COUPLED_TYPES`);
  ``instantiationToken`` plays the guid.
"""

from __future__ import annotations

from pathlib import Path

from fmus.toolkit.units import SIUnit

from ..system import SystemDefinitionError

#: The types the master couples and sets (FMI 2.0 names).
COUPLED_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")

#: FMI 3.0 variable element -> the FMI 2.0 type the master treats it as.
FMI3_TYPES = {"Float64": "Real", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
              "UInt16": "Integer", "Int32": "Integer", "Boolean": "Boolean", "String": "String",
              "Enumeration": "Enumeration"}
_FMI3_ELEMENTS = ("Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
                  "Int64", "UInt64", "Boolean", "String", "Binary", "Enumeration", "Clock")
_FMI1_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")


def normalized_type(fmi_version: str, native: str) -> str:
    """The FMI 2.0 type name the master uses for a variable of ``native`` type."""
    if fmi_version.startswith("3."):
        return FMI3_TYPES.get(native, native)
    return native


def _number(node, attribute: str, label: str) -> float | None:
    text = node.get(attribute)
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise SystemDefinitionError(f"{label}:{node.sourceline}: {attribute}={text!r} "
                                    "is not a number") from None


def _interface(**kwargs):
    from .fmu_interface import FmuInterface
    return FmuInterface(**kwargs)


def _variable(**kwargs):
    from .fmu_interface import FmuVariable
    return FmuVariable(**kwargs)


def fmi1_interface(root, path: Path, label: str):
    """An FMI 1.0 co-simulation model description."""
    if not root.get("guid"):
        raise SystemDefinitionError(f"{label}:{root.sourceline}: <fmiModelDescription> has no guid")
    identifier = root.get("modelIdentifier")
    if not identifier:
        raise SystemDefinitionError(f"{label}: <fmiModelDescription> has no modelIdentifier")
    if root.find("Implementation") is None:
        raise SystemDefinitionError(f"{label}: an FMI 1.0 model exchange FMU (no <Implementation>): "
                                    "not a co-simulation FMU")
    declared = {}
    for node in root.iterfind("TypeDefinitions/Type"):
        for kind in _FMI1_TYPES:
            child = node.find(f"{kind}Type")
            if child is not None:
                items = ({item.get("name"): i + 1 for i, item in enumerate(child.iterfind("Item"))}
                         if kind == "Enumeration" else None)
                declared[node.get("name")] = (kind, child.get("unit"), items,
                                              _number(child, "min", label), _number(child, "max", label))
    variables = {}
    for node in root.iterfind("ModelVariables/ScalarVariable"):
        kind = next((k for k in _FMI1_TYPES if node.find(k) is not None), None)
        if kind is None:
            raise SystemDefinitionError(f"{label}:{node.sourceline}: variable {node.get('name')!r} "
                                        "has no type element")
        type_node = node.find(kind)
        base = declared.get(type_node.get("declaredType"), (kind, None, None, None, None))
        causality = node.get("causality", "internal")
        variability = node.get("variability", "continuous")
        causality = {"internal": "local", "none": "local"}.get(causality, causality)
        if variability == "parameter":
            causality, variability = "parameter", "fixed"
        low, high = _number(type_node, "min", label), _number(type_node, "max", label)
        variables[node.get("name")] = _variable(
            name=node.get("name"), type=kind, causality=causality, variability=variability,
            initial=None, unit=type_node.get("unit") or base[1] or None,
            enumeration=base[2] if kind == "Enumeration" else None,
            min=low if low is not None else base[3], max=high if high is not None else base[4])
    return _interface(path=path, model_name=root.get("modelName", path.stem), variables=variables,
                      units={}, label=label, guid=root.get("guid"), fmi_version="1.0",
                      model_identifier=identifier)


def fmi3_interface(root, path: Path, label: str):
    """An FMI 3.0 co-simulation model description."""
    if not root.get("instantiationToken"):
        raise SystemDefinitionError(f"{label}:{root.sourceline}: <fmiModelDescription> has no "
                                    "instantiationToken")
    co_simulation = root.find("CoSimulation")
    if co_simulation is None or not co_simulation.get("modelIdentifier"):
        raise SystemDefinitionError(f"{label}: no <CoSimulation modelIdentifier=...>: "
                                    "not a co-simulation FMU")
    units = {}
    for unit in root.iterfind("UnitDefinitions/Unit"):
        base = unit.find("BaseUnit")
        units[unit.get("name")] = SIUnit.from_base_unit_attributes(dict(base.attrib) if base is not None else {})
    declared = {}
    for node in root.find("TypeDefinitions") if root.find("TypeDefinitions") is not None else ():
        if not isinstance(node.tag, str) or not node.tag.endswith("Type"):
            continue
        native = node.tag[:-4]
        items = ({item.get("name"): int(_number(item, "value", label)) for item in node.iterfind("Item")}
                 if native == "Enumeration" else None)
        declared[node.get("name")] = (native, node.get("unit"), items,
                                      _number(node, "min", label), _number(node, "max", label))
    variables = {}
    elements = root.find("ModelVariables")
    for node in elements if elements is not None else ():
        if not isinstance(node.tag, str) or node.tag not in _FMI3_ELEMENTS:
            continue
        native = node.tag
        kind = normalized_type("3.0", native)
        base = declared.get(node.get("declaredType"), (native, None, None, None, None))
        causality = node.get("causality", "local")
        variability = node.get("variability")
        if variability is None:
            variability = ("fixed" if causality in ("parameter", "calculatedParameter", "structuralParameter")
                           else "continuous" if native.startswith("Float") else "discrete")
        low, high = _number(node, "min", label), _number(node, "max", label)
        variables[node.get("name")] = _variable(
            name=node.get("name"), type=kind, causality=causality, variability=variability,
            initial=node.get("initial"), unit=node.get("unit") or base[1] or None,
            enumeration=base[2] if native == "Enumeration" else None,
            min=low if low is not None else base[3], max=high if high is not None else base[4])
    return _interface(path=path, model_name=root.get("modelName", path.stem), variables=variables,
                      units=units, label=label, guid=root.get("instantiationToken"),
                      fmi_version="3.0", model_identifier=co_simulation.get("modelIdentifier"),
                      can_get_set_state=co_simulation.get("canGetAndSetFMUState") in ("true", "1"),
                      can_serialize_state=co_simulation.get("canSerializeFMUState") in ("true", "1"))
