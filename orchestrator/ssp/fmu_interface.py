"""What an FMU offers to a system structure: its variables and unit definitions.

Read from the FMU's ``modelDescription.xml`` (FMI 2.0, section 2.2; FMI 1.0 and 3.0
co-simulation descriptions are read into the same FMI 2.0 terms, see
:mod:`orchestrator.fmi_versions`) with the safe parser, straight out of the zip
without extracting the FMU. SSP 1.0 ("System
Structure Description", Connectors) requires each component connector to name an
FMU variable whose causality matches the connector's kind and whose type matches
the connector's type; :mod:`.interfaces` checks that against what is read here.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from pathlib import Path

from fmus.toolkit.units import SIUnit

from ..archive import ArchiveError, inspect, read_member
from ..system import SystemDefinitionError
from .safe_xml import parse_file, parse_xml

_MAX_DESCRIPTION_BYTES = 64 << 20
_TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")
#: The Python type a value of each FMI 2.0 type has in ``Component.parameters``.
PYTHON_TYPES = {"Real": float, "Integer": int, "Boolean": bool, "String": str, "Enumeration": int}


@dataclass(frozen=True)
class FmuVariable:
    name: str
    type: str                 # Real | Integer | Boolean | String | Enumeration
    causality: str            # FMI 2.0: parameter, calculatedParameter, input, output, local, independent
    variability: str
    initial: str | None
    unit: str | None          # Real only; from the variable or its declaredType
    enumeration: dict[str, int] | None = None  # item name -> value, Enumeration only
    min: float | None = None  # Real, Integer, Enumeration: from the variable or its declaredType
    max: float | None = None
    declared_type: str | None = None  # the FMU's SimpleType name, where it has one

    @property
    def settable_before_initialization(self) -> bool:
        """What an SSP parameter binding may set (FMI 2.0 section 3.2.3: parameters and inputs
        with a start value that may be changed, i.e. not constant and not calculated)."""
        return (self.causality in ("parameter", "input") and self.variability != "constant"
                and self.initial != "calculated")


@dataclass(frozen=True)
class FmuInterface:
    path: Path
    model_name: str
    variables: dict[str, FmuVariable]
    units: dict[str, SIUnit] = field(default_factory=dict)   # UnitDefinitions by name
    label: str = ""                                           # how messages name the description
    guid: str = ""
    fmi_version: str = "2.0"
    model_identifier: str = ""
    binaries: tuple[str, ...] = ()        # every file under binaries/ ("binaries/linux64/X.so")
    sources: bool = False                 # the FMU ships sources/
    can_get_set_state: bool = False
    can_serialize_state: bool = False
    #: variable names the model description declares more than once, with their lines
    #: (FMI forbids it; some tools write them): left out, a system using one is refused
    repeated: dict[str, tuple[int, ...]] = field(default_factory=dict)

    def ambiguity(self, name: str) -> str:
        """Why ``name`` is not among the variables when it is declared more than once
        (appended to a "no such variable" message), else ""."""
        lines = self.repeated.get(name)
        if not lines:
            return ""
        return (f" (it declares {name!r} {len(lines)} times, lines {', '.join(map(str, lines))}: "
                "a repeated name is ambiguous, so the system may not use it)")

    @property
    def platforms(self) -> list[str]:
        """The platform folders under binaries/ that hold a file."""
        return sorted({name.split("/")[1] for name in self.binaries if name.count("/") >= 2})

    def library(self) -> str:
        """The entry this machine would load the FMU from (fmpy's platform names)."""
        from fmpy import platform, platform_tuple, sharedLibraryExtension
        folder = platform_tuple if self.fmi_version.startswith("3.") else platform
        return f"binaries/{folder}/{self.model_identifier}{sharedLibraryExtension}"

    def platform_problem(self) -> str | None:
        """Why this machine cannot load the FMU's library, or None."""
        if self.library() in self.binaries:
            return None
        have = ", ".join(self.platforms) or "none"
        return (f"no binary for this platform ({self.library()} is missing); the FMU has binaries "
                f"for: {have}{' (and sources, which this master does not compile)' if self.sources else ''}")


def read_fmu_interface(path: Path) -> FmuInterface:
    """The interface of the FMU at ``path`` (an ``.fmu`` file or an unpacked folder)."""
    path = Path(path).resolve()
    try:
        stat = path.stat()
    except OSError as exc:
        raise SystemDefinitionError(f"{path}: cannot read the FMU ({exc.strerror})") from None
    return _read_cached(path, stat.st_mtime_ns, stat.st_size)


@lru_cache(maxsize=64)
def _read_cached(path: Path, _mtime: int, _size: int) -> FmuInterface:
    label = f"{path.name}/modelDescription.xml"
    if path.is_dir():
        root = parse_file(path / "modelDescription.xml", label)
        names = [p.relative_to(path).as_posix() for folder in ("binaries", "sources")
                 if (path / folder).is_dir() for p in (path / folder).rglob("*") if p.is_file()]
    else:
        try:  # every entry is checked before anything of the FMU is used
            names = [relative.as_posix() for info, relative in inspect(path, label=path.name)
                     if not info.is_dir()]
        except ArchiveError as exc:
            raise SystemDefinitionError(f"not a safe FMU archive: {exc}") from None
        root = parse_xml(_read_member(path, "modelDescription.xml"), label)
    interface = _interface(root, path, label)
    lines: dict[str, list[int]] = {}
    for node in root.iterfind("ModelVariables/*"):
        lines.setdefault(node.get("name"), []).append(node.sourceline)
    repeated = {name: tuple(found) for name, found in lines.items() if len(found) > 1}
    return replace(interface, binaries=tuple(sorted(n for n in names if n.startswith("binaries/"))),
                   sources=any(name.startswith("sources/") for name in names), repeated=repeated,
                   variables={n: v for n, v in interface.variables.items() if n not in repeated})


def unit_interface(source: str, fmu_path: Path) -> FmuInterface:
    """The interface a unit class (``"module:Class"`` or ``"file.py:Class"``) will have once
    built as ``fmu_path``: its modelDescription is generated from the port table, as the
    build does, without building the FMU."""
    from fmus.toolkit.build import BuildError, load_unit
    from fmus.toolkit.model_description import model_description_xml

    try:
        cls, _ = load_unit(source)
    except (BuildError, ImportError) as exc:
        raise SystemDefinitionError(f"unit {source!r}: {exc}") from None
    label = f"{cls.model_name} modelDescription (from {source})"
    root = parse_xml(model_description_xml(cls, "{00000000-0000-0000-0000-000000000000}"), label)
    return _interface(root, Path(fmu_path), label)


def _interface(root, path: Path, label: str) -> FmuInterface:
    version = root.get("fmiVersion") if root.tag == "fmiModelDescription" else None
    if version == "1.0":
        return fmi1_interface(root, path, label)
    if version is not None and version.startswith("3."):
        return fmi3_interface(root, path, label)
    if version != "2.0":
        raise SystemDefinitionError(f"{label}: not an FMI 1.0, 2.0 or 3.0 model description")
    if not root.get("guid"):
        raise SystemDefinitionError(f"{label}:{root.sourceline}: <fmiModelDescription> has no guid")
    co_simulation = root.find("CoSimulation")
    if co_simulation is None or not co_simulation.get("modelIdentifier"):
        raise SystemDefinitionError(f"{label}: no <CoSimulation modelIdentifier=...>: "
                                    "not a co-simulation FMU")
    units = {}
    for unit in root.iterfind("UnitDefinitions/Unit"):
        base = unit.find("BaseUnit")
        units[unit.get("name")] = SIUnit.from_base_unit_attributes(
            dict(base.attrib) if base is not None else {})
    declared = _type_definitions(root)
    variables = {}
    for node in root.iterfind("ModelVariables/ScalarVariable"):
        variable = _variable(node, declared)
        variables[variable.name] = variable
    return FmuInterface(path, root.get("modelName", path.stem), variables, units, label, root.get("guid"),
                        "2.0", co_simulation.get("modelIdentifier"),
                        can_get_set_state=co_simulation.get("canGetAndSetFMUstate") in ("true", "1"),
                        can_serialize_state=co_simulation.get("canSerializeFMUstate") in ("true", "1"))


def _read_member(archive: Path, member: str) -> bytes:
    try:
        return read_member(archive, member, _MAX_DESCRIPTION_BYTES, label=archive.name)
    except ArchiveError as exc:
        raise SystemDefinitionError(f"not a readable FMU: {exc}") from None


def _type_definitions(root) -> dict[str, tuple[str, str | None, dict[str, int] | None]]:
    """SimpleType name -> (type, unit, enumeration items)."""
    declared = {}
    for simple in root.iterfind("TypeDefinitions/SimpleType"):
        for kind in _TYPES:
            node = simple.find(kind)
            if node is not None:
                items = ({item.get("name"): int(_number(item, "value")) for item in node.iterfind("Item")}
                         if kind == "Enumeration" else None)
                declared[simple.get("name")] = (kind, node.get("unit"), items,
                                                _number(node, "min"), _number(node, "max"))
    return declared


def _number(node, attribute: str) -> float | None:
    text = node.get(attribute)
    if text is None:
        return None
    try:
        return float(text)
    except ValueError:
        raise SystemDefinitionError(f"{node.getroottree().docinfo.URL}:{node.sourceline}: "
                                    f"{attribute}={text!r} is not a number") from None


def _variable(node, declared) -> FmuVariable:
    for kind in _TYPES:
        type_node = node.find(kind)
        if type_node is not None:
            break
    else:
        raise SystemDefinitionError(f"{node.getroottree().docinfo.URL}:{node.sourceline}: "
                                    f"variable {node.get('name')!r} has no type element")
    base = declared.get(type_node.get("declaredType"), (kind, None, None, None, None))
    low, high = _number(type_node, "min"), _number(type_node, "max")
    return FmuVariable(
        name=node.get("name"), type=kind, causality=node.get("causality", "local"),
        variability=node.get("variability", "continuous" if kind == "Real" else "discrete"),
        initial=node.get("initial"), unit=type_node.get("unit") or base[1] or None,
        enumeration=base[2] if kind == "Enumeration" else None,
        min=low if low is not None else base[3], max=high if high is not None else base[4],
        declared_type=type_node.get("declaredType"))


from .fmu_versions import fmi1_interface, fmi3_interface  # noqa: E402  (they build FmuVariables)
