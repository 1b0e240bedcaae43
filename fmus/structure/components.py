"""The component tree of a structural model and its data file (Diston Vol. 2, 6.2.3-6.2.5).

A structure is a tree of rigid components from the root body ("rigid body", 6.2.4). Each
component has a datum: a position and an orientation (elementary rotations, 6.34)
relative to its parent's datum, and elastic degrees of freedom at that datum (bending,
torsion, hinge rotation, ...: rotations or translations about/along its own axes) with a
stiffness each (6.39). Its mass, CG (from the datum, own axes) and inertia about the CG
(own axes) make its inertia matrix (``inertia.component_inertia``).

The root has no elastic freedom, and no position or rotations (its datum and axes are the
structure's; a file giving them is refused); ``root_freedoms`` lists its rigid-body freedoms (all six
for a free aircraft, ``["z", "pitch"]`` for the book's Figure 6.2, none for a clamped
root). Loads name the input that drives them and a point (root axes) on a component;
outputs name a point and a direction. A data file (TOML, ``fmus/data/structures/``):

    name = "..."
    root_freedoms = ["x", "y", "z", "roll", "pitch", "yaw"]
    [[component]]
    name = "W1"; label = "STBD IB WING"; parent = "rigid_body"
    position = [x, y, z]          # datum in the parent's axes, m
    rotations = [["z", 0.40]]     # parent axes -> own axes, rad, first applied first
    mass = 4000.0; cg = [x, y, z] # kg; CG from the datum in own axes, m
    inertia = [ixx, iyy, izz, ixy, ixz, iyz]  # about the CG, own axes, kg.m2 (Ixy = int x y dm)
    group = "wing"                # the kind of part, naming the modes it dominates
    elastic = [{ name = "bending", axis = "rx", stiffness = 1e8 }]  # N.m/rad (r*) or N/m (d*)
    [[load]]   input = "load_wing_stbd_fz"; component = "W1"; point = [..]; force = [0, 0, 1]
    [[output]] name = "wing_twist_stbd"; component = "W2"; point = [..]; rotation = [..]
    [[tank]]   name = "t2r"; component = "W1"; point = [..]; inertia_per_kg = [..]  # its fuel
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..common.mass_properties import MassProperties, combine
from .transformations import rotation_sequence

STRUCTURES = Path(__file__).resolve().parent.parent / "data" / "structures"
#: generalised displacement components at a datum (6.18): translations then rotations
DOF_AXES = {"dx": 0, "dy": 1, "dz": 2, "rx": 3, "ry": 4, "rz": 5}
#: the root body's rigid-body freedoms, by the same index
ROOT_FREEDOMS = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}


class StructureDataError(ValueError):
    """A structural data file that cannot describe a structure (names the element)."""


@dataclass(frozen=True)
class ElasticDof:
    name: str
    axis: str
    stiffness: float

    @property
    def index(self) -> int:
        return DOF_AXES[self.axis]


@dataclass(frozen=True)
class Component:
    name: str
    parent: str | None
    position: tuple[float, float, float]
    rotations: tuple[tuple[str, float], ...]
    mass: float
    cg: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    elastic: tuple[ElasticDof, ...] = ()
    label: str = ""
    group: str = ""   #: the kind of part ("wing", "fuselage", "htail", ...) that names modes

    @property
    def rotation(self) -> np.ndarray:
        """R from the parent's axes to this component's axes (6.34)."""
        return rotation_sequence(self.rotations)

    def inertia_tensor(self) -> np.ndarray:
        """J about the CG in own axes (6.79 form: products enter with a minus sign)."""
        ixx, iyy, izz, ixy, ixz, iyz = self.inertia
        return np.array([[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]])


@dataclass(frozen=True)
class PointLoad:
    """A unit force or moment (root axes) per unit of ``input``, at ``point`` on ``component``."""

    input: str
    component: str
    point: tuple[float, float, float]
    force: tuple[float, float, float] = (0.0, 0.0, 0.0)
    moment: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PointOutput:
    """Displacement along ``translation`` or rotation about ``rotation`` (root axes) at a point."""

    name: str
    component: str
    point: tuple[float, float, float]
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TankPoint:
    """Where the fuel of tank ``name`` sits: a rigid body at ``point`` (root axes: the tank's
    centroid) carried by ``component``, with ``inertia_per_kg`` (m2: the tank's inertia
    about its centroid, root axes, per kg of fuel filling it uniformly; 6.79 order)."""

    name: str
    component: str
    point: tuple[float, float, float]
    inertia_per_kg: tuple[float, float, float, float, float, float] = (0.0,) * 6


@dataclass(frozen=True)
class Structure:
    """Components ordered parents first (the root is ``components[0]``)."""

    name: str
    root_freedoms: tuple[str, ...]
    components: tuple[Component, ...]
    loads: tuple[PointLoad, ...] = ()
    outputs: tuple[PointOutput, ...] = ()
    tanks: tuple[TankPoint, ...] = ()
    description: str = ""
    source: str = ""
    _index: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self):
        self._index.update({c.name: k for k, c in enumerate(self.components)})

    def index(self, name: str) -> int:
        return self._index[name]

    def component(self, name: str) -> Component:
        return self.components[self._index[name]]

    @property
    def rigid_count(self) -> int:
        return len(self.root_freedoms)

    @property
    def dof_count(self) -> int:
        return self.rigid_count + sum(len(c.elastic) for c in self.components)

    def dof_names(self) -> list[str]:
        """One label per generalised coordinate: root freedoms, then each component's DOFs."""
        names = [f"{self.components[0].name}.{f}" for f in self.root_freedoms]
        for c in self.components[1:]:
            names += [f"{c.name}.{d.name}" for d in c.elastic]
        return names

    def dof_owner(self) -> list[int]:
        """The component index of each generalised coordinate (the partition of 6.44)."""
        owners = [0] * self.rigid_count
        for k, c in enumerate(self.components[1:], start=1):
            owners += [k] * len(c.elastic)
        return owners

    def ancestors(self, k: int) -> list[int]:
        """Indices from component ``k`` up to the root, inclusive."""
        path = [k]
        while self.components[path[-1]].parent is not None:
            path.append(self.index(self.components[path[-1]].parent))
        return path

    def poses(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(datum position in root axes, R from root axes to own axes) of every component."""
        poses = [(np.zeros(3), np.eye(3))]
        for c in self.components[1:]:
            origin, rot = poses[self.index(c.parent)]
            poses.append((origin + rot.T @ np.asarray(c.position), c.rotation @ rot))
        return poses

    def mass_properties(self) -> MassProperties:
        """Mass, CG and inertia of all components in root axes (6.72-6.76, 6.79)."""
        parts = []
        for c, (origin, rot) in zip(self.components, self.poses()):
            cg = origin + rot.T @ np.asarray(c.cg)
            j = rot.T @ c.inertia_tensor() @ rot
            parts.append(MassProperties(c.mass, *cg, j[0, 0], j[1, 1], j[2, 2],
                                        -j[0, 1], -j[0, 2], -j[1, 2]))
        return combine(parts)


# ---------------------------------------------------------------------------- loading
def available() -> list[str]:
    """Names of the structures shipped in ``fmus/data/structures``."""
    return sorted(p.stem for p in STRUCTURES.glob("*.toml"))


def load_structure(source: str | Path) -> Structure:
    """A structure from a data file path or the name of a shipped one (e.g. ``"aircraft_18"``)."""
    path = Path(source)
    if not path.suffix:
        path = STRUCTURES / f"{source}.toml"
    try:
        with open(path, "rb") as file:
            document = tomllib.load(file)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise StructureDataError(f"structure file {path}: {exc}") from None
    try:
        return structure_from_dict(document, str(path))
    except StructureDataError as exc:
        raise StructureDataError(f"structure file {path.name}: {exc}") from None


def structure_from_dict(document: dict, source: str = "") -> Structure:
    """Build and check a :class:`Structure` from the parsed data (raises StructureDataError)."""
    freedoms = tuple(document.get("root_freedoms", ROOT_FREEDOMS))
    unknown = [f for f in freedoms if f not in ROOT_FREEDOMS]
    if unknown or len(set(freedoms)) != len(freedoms):
        raise StructureDataError(f"root_freedoms {list(freedoms)}: each one of "
                                 f"{list(ROOT_FREEDOMS)} at most once")
    freedoms = tuple(sorted(freedoms, key=ROOT_FREEDOMS.get))
    components = [_component(entry) for entry in document.get("component", [])]
    ordered = _tree_order(components)
    names = {c.name for c in ordered}
    loads = tuple(_load(entry, names) for entry in document.get("load", []))
    outputs = tuple(_output(entry, names) for entry in document.get("output", []))
    tanks = tuple(_tank(entry, names) for entry in document.get("tank", []))
    if len({t.name for t in tanks}) != len(tanks):
        raise StructureDataError(f"tanks {[t.name for t in tanks]}: a tank is placed twice")
    return Structure(str(document.get("name", Path(source).stem)), freedoms, tuple(ordered),
                     loads, outputs, tanks, str(document.get("description", "")), source)


def _vector(entry, key, where, default=None) -> tuple[float, float, float]:
    value = entry.get(key, default)
    if value is None:
        raise StructureDataError(f"{where}: '{key}' is missing")
    try:
        vector = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        vector = ()
    if len(vector) != 3 or not all(math.isfinite(v) for v in vector):
        raise StructureDataError(f"{where}: '{key}' must be three finite numbers, not {value!r}")
    return vector


def _number(entry, key, where) -> float:
    try:
        value = float(entry[key])
    except KeyError:
        raise StructureDataError(f"{where}: '{key}' is missing") from None
    except (TypeError, ValueError):
        raise StructureDataError(f"{where}: '{key}' must be a number, not {entry[key]!r}") from None
    if not math.isfinite(value):
        raise StructureDataError(f"{where}: '{key}' must be finite, not {value}")
    return value


def _component(entry: dict) -> Component:
    name = str(entry.get("name", ""))
    where = f"component '{name}'"
    if not name:
        raise StructureDataError("a component has no name")
    mass = _number(entry, "mass", where)
    inertia = tuple(entry.get("inertia", ()))
    if len(inertia) == 3:
        inertia = inertia + (0.0, 0.0, 0.0)
    if len(inertia) != 6 or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                    for v in inertia):
        raise StructureDataError(f"{where}: 'inertia' must be [ixx, iyy, izz] or "
                                 "[ixx, iyy, izz, ixy, ixz, iyz], finite, kg.m2")
    rotations = []
    for item in entry.get("rotations", []):
        if (len(item) != 2 or item[0] not in ("x", "y", "z")
                or not isinstance(item[1], (int, float)) or not math.isfinite(item[1])):
            raise StructureDataError(f"{where}: rotation {item!r} must be [axis, angle in rad]")
        rotations.append((item[0], float(item[1])))
    elastic = []
    for dof in entry.get("elastic", []):
        axis = dof.get("axis")
        dof_name = str(dof.get("name", axis))
        if axis not in DOF_AXES:
            raise StructureDataError(f"{where}: elastic DOF '{dof_name}' has axis {axis!r}, "
                                     f"not one of {list(DOF_AXES)}")
        stiffness = _number(dof, "stiffness", f"{where}, elastic DOF '{dof_name}'")
        if not stiffness > 0.0:
            raise StructureDataError(f"{where}: elastic DOF '{dof_name}' has stiffness "
                                     f"{stiffness:.6g}; a stiffness must be positive")
        elastic.append(ElasticDof(dof_name, axis, stiffness))
    axes = [d.axis for d in elastic]
    if len(set(axes)) != len(axes):
        raise StructureDataError(f"{where}: two elastic DOFs share an axis")
    parent = entry.get("parent") or None
    component = Component(name, parent, _vector(entry, "position", where, (0.0, 0.0, 0.0)),
                          tuple(rotations), mass, _vector(entry, "cg", where, (0.0, 0.0, 0.0)),
                          tuple(float(v) for v in inertia), tuple(elastic),
                          str(entry.get("label", name)), str(entry.get("group", name)))
    if parent is not None and not elastic:
        raise StructureDataError(f"{where}: a component needs at least one elastic DOF "
                                 "(else it belongs to its parent)")
    _check_positive_definite(component)
    return component


def _check_positive_definite(c: Component) -> None:
    """Mass positive; inertia about the CG positive definite, its principal moments obeying
    the triangle inequalities (a real body); then the 6x6 inertia matrix is too."""
    moments = np.linalg.eigvalsh(c.inertia_tensor())
    physical = (c.mass > 0.0 and moments[0] > 0.0
                and moments[2] <= (moments[0] + moments[1]) * (1.0 + 1e-9))
    if not physical:
        raise StructureDataError(
            f"component '{c.name}': mass data not positive definite (mass {c.mass:.6g} kg, "
            f"inertia {list(c.inertia)} kg.m2 about the CG, principal moments "
            f"{[float(f'{m:.6g}') for m in moments]}); a mass must be positive and the "
            "principal moments positive and obeying the triangle inequalities")


def _tree_order(components: list[Component]) -> list[Component]:
    """Parents before children, the root first; one root, no unknown parent, no cycle."""
    by_name = {}
    for c in components:
        if c.name in by_name:
            raise StructureDataError(f"component '{c.name}' is defined twice")
        by_name[c.name] = c
    roots = [c for c in components if c.parent is None]
    if len(roots) != 1:
        raise StructureDataError(f"a structure needs exactly one root component (no parent), "
                                 f"found {[c.name for c in roots]}")
    if roots[0].elastic:
        raise StructureDataError(f"component '{roots[0].name}': the root body is rigid; "
                                 "it has no elastic DOFs")
    if roots[0].rotations or any(roots[0].position):
        # its datum and axes are the structure's reference axes (poses, couplings)
        raise StructureDataError(f"component '{roots[0].name}': the root body's datum and axes "
                                 "are the structure's axes; give it no position or rotations "
                                 "(place its CG and inertia in those axes)")
    for c in components:
        if c.parent is not None and c.parent not in by_name:
            raise StructureDataError(f"component '{c.name}': parent '{c.parent}' is not defined")
    ordered, placed = [roots[0]], {roots[0].name}
    while len(ordered) < len(components):   # file order kept where parents come first
        ready = [c for c in components if c.name not in placed and c.parent in placed]
        if not ready:
            rest = [c.name for c in components if c.name not in placed]
            raise StructureDataError(f"components {rest} do not hang from the root (a cycle)")
        for c in components:
            if c.name not in placed and c.parent in placed:
                ordered.append(c)
                placed.add(c.name)
    return ordered


def _load(entry: dict, names: set[str]) -> PointLoad:
    where = f"load of input '{entry.get('input', '')}'"
    component = entry.get("component")
    if component not in names:
        raise StructureDataError(f"{where}: component {component!r} is not defined")
    return PointLoad(str(entry.get("input", "")), component, _vector(entry, "point", where),
                     _vector(entry, "force", where, (0.0, 0.0, 0.0)),
                     _vector(entry, "moment", where, (0.0, 0.0, 0.0)))


def _output(entry: dict, names: set[str]) -> PointOutput:
    where = f"output '{entry.get('name', '')}'"
    component = entry.get("component")
    if component not in names:
        raise StructureDataError(f"{where}: component {component!r} is not defined")
    return PointOutput(str(entry.get("name", "")), component, _vector(entry, "point", where),
                       _vector(entry, "translation", where, (0.0, 0.0, 0.0)),
                       _vector(entry, "rotation", where, (0.0, 0.0, 0.0)))


def _tank(entry: dict, names: set[str]) -> TankPoint:
    where = f"tank '{entry.get('name', '')}'"
    component = entry.get("component")
    if not entry.get("name"):
        raise StructureDataError("a tank has no name")
    if component not in names:
        raise StructureDataError(f"{where}: component {component!r} is not defined")
    inertia = entry.get("inertia_per_kg", (0.0,) * 6)
    if (len(inertia) != 6 or not all(isinstance(v, (int, float)) and math.isfinite(v)
                                     for v in inertia) or min(inertia[:3]) < 0.0):
        raise StructureDataError(f"{where}: 'inertia_per_kg' must be six finite numbers "
                                 "[ixx, iyy, izz, ixy, ixz, iyz] (m2), the moments not negative")
    return TankPoint(str(entry["name"]), component, _vector(entry, "point", where),
                     tuple(float(v) for v in inertia))
