"""Structure.fmu: the thin FMI adapter over the modal structure (ports: interfaces.md).

At initialisation the unit reads the structure the ``components`` parameter selects
(``fmus/data/structures``), forms its modes, keeps the lowest ``retained_modes`` elastic
ones and starts them in static equilibrium under the load inputs, whose start values are
the Airframe's trimmed cruise loads (``[structure.cruise_loads]`` of the aircraft data), so
a coupled run starts without a jolt. Each ``doStep`` holds the inputs and advances the
modes exactly (``modal_dynamics.py``): one matrix-vector product gives the next modal
state and every output.
"""

from __future__ import annotations

import math
import tomllib
from operator import attrgetter

import numpy as np

from ..common.mass_properties import MassProperties
from ..toolkit import Input, Output, Parameter, PortTable, StepError, UnitSlave
from .components import STRUCTURES, StructureDataError, structure_from_dict
from .inertia import added_inertia, coupling_matrices
from .modal_dynamics import ModalModel
from .modes import ModesError

with open(STRUCTURES.parent / "generic_transport.toml", "rb") as _file:
    _DOCUMENT = tomllib.load(_file)
_AIRCRAFT = _DOCUMENT["structure"]
_CRUISE = _AIRCRAFT["cruise_loads"]
#: the fuel system's tanks and their contents at the default load (the inputs' start)
_TANK_START = _AIRCRAFT["tank_masses"]
_TANK_INPUTS = tuple(f"tank_{name}_mass" for name in _TANK_START)
#: the payload parameters: the Airframe's, same names and start values
_PAYLOAD = ("payload_mass", "payload_cg_x", "payload_cg_y", "payload_cg_z", "payload_ixx",
            "payload_iyy", "payload_izz")
_PAYLOAD_START = {name: float(_DOCUMENT["airframe"]["mass"][name]["value"]) for name in _PAYLOAD}
#: the ``components`` parameter: the book's Figures 6.2-6.5
MODELS = {3: "three_component", 5: "wing_fuselage_5", 9: "wing_fuselage_9", 18: "aircraft_18"}
_DEFAULT_COMPONENTS = {name: n for n, name in MODELS.items()}[_AIRCRAFT["model"]]


def read_documents(folder=STRUCTURES) -> dict:
    """The parsed data files of MODELS, read once at import: the FMU's resource folder may
    be gone when a later instance in the same process builds its model."""
    documents = {}
    for name in MODELS.values():
        with open(folder / f"{name}.toml", "rb") as file:
            documents[name] = tomllib.load(file)
    return documents


_DOCUMENTS = read_documents()
MAX_MODES = 20   #: modal_coordinate_k / mode_frequency_k ports
_LOADS = (("load_wing_stbd_fz", "N", "aerodynamic force on the starboard wing, body z"),
          ("load_wing_port_fz", "N", "aerodynamic force on the port wing, body z"),
          ("load_htail_fz", "N", "aerodynamic force on the horizontal tail, body z"),
          ("load_fin_fy", "N", "aerodynamic force on the fin, body y"),
          ("load_wing_stbd_my", "N.m",
           "aerodynamic pitching moment of the starboard wing about its elastic axis"),
          ("load_wing_port_my", "N.m",
           "aerodynamic pitching moment of the port wing about its elastic axis"),
          ("thrust_1", "N", "engine 1 thrust at its mount, along body x"),
          ("thrust_2", "N", "engine 2 thrust at its mount, along body x"))
_INPUTS = tuple(name for name, _, _ in _LOADS)
_DEFLECTIONS = (
    ("wing_tip_deflection_stbd", "m", "elastic vertical deflection at the starboard tip, positive up"),
    ("wing_tip_deflection_port", "m", "elastic vertical deflection at the port tip, positive up"),
    ("wing_twist_stbd", "rad", "elastic twist at the starboard tip, positive nose up"),
    ("wing_twist_port", "rad", "elastic twist at the port tip, positive nose up"),
    ("htail_tip_deflection", "m", "elastic deflection at the horizontal tail tip, positive up"))
_OUTPUTS = tuple(name for name, _, _ in _DEFLECTIONS)
_ACCELERATION = "pilot_accel_z"
_inputs_of = attrgetter(*_INPUTS)
_tanks_of = attrgetter(*_TANK_INPUTS)
_parameters_of = attrgetter("components", "retained_modes", "damping_ratio")
_payload_of = attrgetter(*_PAYLOAD)
_models: dict = {}
_layouts: dict = {}


def modal_model(components: int, retained: int, damping_ratio: float) -> ModalModel:
    """The modal model of a parameter set (shared by the instances of a process)."""
    key = (components, retained, damping_ratio)
    if key not in _models:
        name = MODELS[components]
        try:
            structure = structure_from_dict(_DOCUMENTS[name], name)
        except StructureDataError as exc:
            raise StructureDataError(f"structure file {name}.toml: {exc}") from None
        _models[key] = ModalModel(structure, retained, damping_ratio, _INPUTS, _OUTPUTS,
                                  (_ACCELERATION,))
    return _models[key]


def tank_layout(components: int) -> tuple[np.ndarray, ...]:
    """The generalised inertia of 1 kg of fuel in each tank of _TANK_INPUTS (``[[tank]]`` of
    the structure file: at the tank's centroid on its component, with the tank's inertia
    per kg: the fuel frozen, filling the tank uniformly; zero for a tank the structure does
    not place). Linear in the masses, so M = M_0 + M_payload + sum m_k M_k."""
    if components not in _layouts:
        structure = modal_model(components, 0, 0.0).structure
        couplings, poses = coupling_matrices(structure), structure.poses()
        placed = {t.name: t for t in structure.tanks}
        zero = np.zeros((structure.dof_count, structure.dof_count))
        _layouts[components] = tuple(
            added_inertia(structure, placed[name].component,
                          MassProperties(1.0, *placed[name].point, *placed[name].inertia_per_kg),
                          couplings, poses) if name in placed else zero
            for name in _TANK_START)
    return _layouts[components]


def payload_inertia(structure, payload) -> np.ndarray:
    """The payload (mass, CG, inertia about it; the Airframe's parameters) on the root of
    the aircraft's models (those that place the tanks); the book's three-component
    illustration is not the aircraft and carries none."""
    if not structure.tanks:
        return np.zeros((structure.dof_count, structure.dof_count))
    mass, x, y, z, ixx, iyy, izz = payload
    return added_inertia(structure, structure.components[0].name,
                         MassProperties(mass, x, y, z, ixx, iyy, izz))


def added_mass(components: int, payload=tuple(_PAYLOAD_START.values()),
               masses=tuple(_TANK_START.values())) -> np.ndarray:
    """M_payload + sum m_k M_k: what the loading adds to the components' inertia."""
    structure = modal_model(components, 0, 0.0).structure
    return payload_inertia(structure, payload) + sum(
        m * a for m, a in zip(masses, tank_layout(components)))


def loaded_model(components: int, retained: int, damping_ratio: float,
                 payload=tuple(_PAYLOAD_START.values()),
                 masses=tuple(_TANK_START.values())) -> ModalModel:
    """The modal model with a loading (default: the start values, 20 t payload, 25 t fuel)."""
    return modal_model(components, retained, damping_ratio).remassed(
        added_mass(components, payload, masses))


def _ports() -> PortTable:
    return PortTable(
        *(Input(name, unit, float(_CRUISE[name]), f"{text} (start: the trimmed cruise load)")
          for name, unit, text in _LOADS),
        *(Input(f"tank_{name}_mass", "kg", float(mass),
                f"fuel in tank {name}, placed at the tank's centroid on the component holding it "
                "(connect to the fuel system's output of the same name; start: the default load)",
                min=0.0)
          for name, mass in _TANK_START.items()),
        Parameter("payload_mass", "kg", _PAYLOAD_START["payload_mass"],
                  "payload mass, carried by the rigid body (as the Airframe's)", min=0.0),
        *(Parameter(f"payload_cg_{a}", "m", _PAYLOAD_START[f"payload_cg_{a}"],
                    f"payload CG, body {a} (as the Airframe's)") for a in "xyz"),
        *(Parameter(f"payload_i{a}{a}", "kg.m2", _PAYLOAD_START[f"payload_i{a}{a}"],
                    f"payload moment of inertia about its CG, {a} (as the Airframe's)", min=0.0)
          for a in "xyz"),
        Parameter("mode_update_mass", "kg", float(_AIRCRAFT["mode_update_mass"]),
                  "the modes are recomputed when the tanks' contents have changed by more than "
                  "this (sum of |change| since they were formed)", min=0.0),
        Parameter("components", None, _DEFAULT_COMPONENTS,
                  "structural model: 3 = Figure 6.2, 5 and 9 = wing-fuselage Figures 6.3 and "
                  "6.4, 18 = the whole aircraft of Figure 6.5", type="Integer"),
        Parameter("retained_modes", None, MAX_MODES,
                  f"number of lowest elastic modes integrated (0 .. {MAX_MODES}, at most the "
                  "model's elastic DOFs)", type="Integer", min=0, max=MAX_MODES),
        Parameter("damping_ratio", "1", float(_AIRCRAFT["damping_ratio"]),
                  "modal damping as a fraction of critical (6.52)", min=0.0, max=0.99),
        *(Output(name, unit, text) for name, unit, text in _DEFLECTIONS),
        *(Output(f"modal_coordinate_{k}", "1",
                 f"modal coordinate of retained elastic mode {k} (mass-normalised shape; "
                 "0 when not retained)") for k in range(1, MAX_MODES + 1)),
        *(Output(f"mode_frequency_{k}", "Hz",
                 f"undamped natural frequency of retained elastic mode {k} (0 when not "
                 "retained), of the mass distribution of the last recompute",
                 initial_depends_on=("components", "retained_modes", "payload_mass") + _TANK_INPUTS)
          for k in range(1, MAX_MODES + 1)),
        Output(_ACCELERATION, "m/s2",
               "elastic part of the vertical acceleration at the pilot station (body z, down)",
               depends_on=_INPUTS),
    )


class StructureSlave(UnitSlave):
    model_name = "Structure"
    description = ("Elastic structure of the generic twin jet transport: the book's inertia "
                   "coupling of rigid components, normal modes, exact modal dynamics under the loads")
    role = "Structure"
    ports = _ports()
    bundle_data = ("data/generic_transport.toml", "data/structures")
    state_attributes = ("_state", "_masses_built")
    default_experiment_times = (0.0, 10.0, 0.02)
    #: the setup starts in static equilibrium under the start loads
    setup_inputs = _INPUTS + _TANK_INPUTS

    def check(self):
        problems = []
        if self.components not in MODELS:
            problems.append(f"components = {self.components}: one of {sorted(MODELS)}")
        if not 0 <= self.retained_modes <= MAX_MODES:
            problems.append(f"retained_modes = {self.retained_modes}: 0 .. {MAX_MODES} "
                            "(the modal_coordinate ports)")
        if not 0.0 <= self.damping_ratio < 1.0:
            problems.append(f"damping_ratio = {self.damping_ratio}: 0 .. 1 (exclusive)")
        if not self.payload_mass >= 0.0:
            problems.append(f"payload_mass {self.payload_mass:.6g} kg must not be negative")
        if not all(v >= 0.0 for v in _payload_of(self)[4:]):
            problems.append("payload_ixx, payload_iyy, payload_izz must not be negative")
        if not self.mode_update_mass >= 0.0:
            problems.append(f"mode_update_mass {self.mode_update_mass:.6g} kg must not be negative")
        if not problems:
            try:
                modal_model(*_parameters_of(self))
            except (StructureDataError, ModesError) as exc:
                problems.append(str(exc))
        return problems

    def _build(self, masses=None):
        self._built_from = (_parameters_of(self), _payload_of(self))
        base = modal_model(*self._built_from[0])
        self._layout = tank_layout(self.components)
        self._payload = payload_inertia(base.structure, self._built_from[1])
        self._remodel(base, _tanks_of(self) if masses is None else masses)
        r = self._model.retained
        self._h = None
        self._z = np.zeros(2 * r + len(_INPUTS))
        self._rates = slice(0, 2 * r)
        # the fused step's rows: u (published), u' (kept), deflections, acceleration
        self._names = ([f"modal_coordinate_{k}" for k in range(1, r + 1)]
                       + [f"_rate_{k}" for k in range(1, r + 1)]
                       + list(_OUTPUTS) + [_ACCELERATION])

    def _remodel(self, base, masses):
        """Modes of the structure with the payload and the tanks' ``masses`` (6.41, 6.45)."""
        self._model = model = base.remassed(
            self._payload + sum(m * a for m, a in zip(masses, self._layout)))
        self._masses_built = self._model_masses = tuple(masses)   # the state's, the model's
        self._h = None
        self._acceleration = model.acceleration_matrix()[0]   # pilot_accel_z = this . [s; x]
        frequencies = model.frequencies_hz.tolist()
        for k in range(1, MAX_MODES + 1):
            setattr(self, f"mode_frequency_{k}", frequencies[k - 1] if k <= model.retained else 0.0)

    def setup(self):
        self._build()
        for k in range(1, MAX_MODES + 1):
            setattr(self, f"modal_coordinate_{k}", 0.0)
        self._state = self._model.static_state(_inputs_of(self))
        self._publish_state()

    def restored(self):
        self._published_inputs = None
        if (_parameters_of(self), _payload_of(self)) != getattr(self, "_built_from", None):
            self._build(self._masses_built)   # other parameters, or an instance never initialised
        elif self._masses_built != self._model_masses:
            self._remodel(self._model, self._masses_built)

    def step(self, current_time, step_size):
        masses = _tanks_of(self)
        if math.fsum(abs(a - b) for a, b in zip(masses, self._masses_built)) > self.mode_update_mass:
            old = self._model
            self._remodel(old, masses)
            self._state = self._model.carried_state(self._state, old)
        if step_size != self._h:
            self._k = self._model.step_matrix(step_size)
            self._h = step_size
        z = self._z
        z[self._rates] = self._state
        inputs = _inputs_of(self)
        z[self._rates.stop:] = inputs
        out = self._k @ z
        values = out.tolist()
        if not math.isfinite(math.fsum(values)):
            raise StepError("the modal state is not finite (inputs beyond float range)")
        self._state = out[self._rates]
        self._published_inputs = inputs
        self.__dict__.update(zip(self._names, values))

    def update(self):
        """pilot_accel_z for inputs set since the last step (toolkit hook)."""
        inputs = _inputs_of(self)
        if inputs == self._published_inputs:
            return
        self._published_inputs = inputs
        z = self._z
        z[self._rates] = self._state
        z[self._rates.stop:] = inputs
        self.pilot_accel_z = float(self._acceleration @ z)

    def _publish_state(self):
        model, state, inputs = self._model, self._state, _inputs_of(self)
        self._published_inputs = inputs
        r = model.retained
        values = (state[:r].tolist() + state[r:].tolist() + model.output_values(state).tolist()
                  + model.acceleration_values(state, inputs).tolist())
        self.__dict__.update(zip(self._names, values))
