"""The retained modes driven by the loads, integrated exactly per step (Diston Vol. 2, 6.2.4).

With mass-normalised shapes V_r (``modes.py``), ``dq = V_r u`` turns 6.43 into one damped
oscillator per retained elastic mode (6.48-6.52):

    u_i'' + 2 zeta w_i u_i' + w_i^2 u_i = f_i,      f = V_r^T Q,  Q = B x       (6.15, 6.16)

``Q`` are the generalised forces of the load inputs ``x``: each load is a force and/or
moment per unit input at a point of a component, ``Q = P^T [F; M]`` with ``P`` of
``inertia.point_transformation``. The rigid-body modes are not integrated: rigid motion is
the airframe's; the forcing they would take is its acceleration, and the elastic modes,
M-orthogonal to them (6.47), respond to the loads as on a free body accelerating with it
(inertia relief), so the weight, proportional to the mass, forces no elastic mode.

Over a step h with the inputs held (piecewise-constant forcing) each oscillator is
discretised exactly: ``[u, u'](t + h) = Phi [u, u'](t) + Gamma f`` with ``Phi = e^{A h}``
and ``Gamma = (integral of e^{A s} ds) b`` taken together from the exponential of the
augmented matrix [[A, b], [0, 0]] (zero-order hold): stable and exact for any h. Outputs
are displacements or rotations at points, ``y = C V_r u``; the acceleration output uses
``u'' = f - 2 zeta w u' - w^2 u``.

A loading (fuel, payload) adds to M (``added_mass``); ``remassed`` forms the modes of
another loading on the same load and output geometry, and ``carried_state`` moves a
modal state onto them as the same physical deflections and rates.

For speed every step is one matrix-vector product: ``[s_next; y; a] = K [s; x]`` with
s = (u_1..u_r, u'_1..u'_r), K formed once per step size.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .components import Structure
from .inertia import coupling_matrices, point_transformation
from .modes import DEFAULT_DAMPING_RATIO, structure_modes


def discrete_oscillator(omega: float, zeta: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(Phi 2x2, Gamma 2) of u'' + 2 zeta w u' + w^2 u = f over h, f held (exact ZOH)."""
    augmented = np.array([[0.0, 1.0, 0.0], [-omega * omega, -2.0 * zeta * omega, 1.0],
                          [0.0, 0.0, 0.0]]) * h
    e = scipy.linalg.expm(augmented)
    return e[:2, :2], e[:2, 2]


@dataclass
class ModalModel:
    """A structure's retained modes with their input and output matrices."""

    structure: Structure
    retained: int
    damping_ratio: float = DEFAULT_DAMPING_RATIO
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()
    acceleration_outputs: tuple[str, ...] = ()
    #: N x N inertia carried by the structure beyond its components (fuel, payload)
    added_mass: np.ndarray | None = None

    def __post_init__(self):
        s = self.structure
        couplings = coupling_matrices(s)
        poses = s.poses()
        loads = np.zeros((s.dof_count, len(self.inputs)))
        for load in s.loads:
            if load.input in self.inputs:
                p = point_transformation(s, load.component, load.point, couplings, poses)
                loads[:, self.inputs.index(load.input)] += p.T @ np.concatenate(
                    [load.force, load.moment])
        self.generalised_forces = loads                   #: B: Q = B x (N x inputs)
        by_name = {o.name: o for o in s.outputs}
        self.output_rows = np.zeros((len(self.outputs), s.dof_count))
        for k, name in enumerate(self.outputs):
            if name in by_name:   # an output the structure does not define stays 0
                o = by_name[name]
                p = point_transformation(s, o.component, o.point, couplings, poses)
                self.output_rows[k] = np.concatenate([o.translation, o.rotation]) @ p
        self.acceleration_rows = np.zeros((len(self.acceleration_outputs), s.dof_count))
        for k, name in enumerate(self.acceleration_outputs):
            if name in by_name:
                o = by_name[name]
                p = point_transformation(s, o.component, o.point, couplings, poses)
                self.acceleration_rows[k] = np.concatenate([o.translation, o.rotation]) @ p
        self._form_modes()

    def _form_modes(self):
        """Modes of the mass distribution and the modal matrices that follow from them."""
        self.mass, self.stiffness, self.modes = structure_modes(self.structure, self.damping_ratio,
                                                                self.added_mass)
        self.omega, self.shapes = self.modes.retained(self.retained)
        self.modal_forces = self.shapes.T @ self.generalised_forces      #: V_r^T B (r x inputs)
        self.modal_outputs = self.output_rows @ self.shapes              #: C V_r
        self.modal_accelerations = self.acceleration_rows @ self.shapes
        self._steps: dict[float, np.ndarray] = {}

    def remassed(self, added_mass: np.ndarray) -> "ModalModel":
        """The same structure, loads and outputs with another added mass: new modes (the
        load and output geometry is kept, not recomputed)."""
        model = copy.copy(self)
        model.added_mass = added_mass
        model._form_modes()
        return model

    def carried_state(self, state, old: "ModalModel") -> np.ndarray:
        """This model's (u, u') for the physical deflections and rates of ``state`` in the
        ``old`` model: u = V_r^T M dq (V^T M V = I), dq = V_old u_old."""
        r_old = old.retained
        state = np.asarray(state)
        project = self.shapes.T @ self.mass @ old.shapes
        return np.concatenate([project @ state[:r_old], project @ state[r_old:]])

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * np.pi)

    # ------------------------------------------------------------------ states
    def modal_force(self, x) -> np.ndarray:
        return self.modal_forces @ np.asarray(x, dtype=float)

    def static_state(self, x) -> np.ndarray:
        """s = (u, u') of static equilibrium under the inputs x: u = f / w^2, u' = 0."""
        return np.concatenate([self.modal_force(x) / self.omega ** 2, np.zeros(self.retained)])

    def physical(self, state) -> np.ndarray:
        """dq = V_r u (6.9)."""
        return self.shapes @ np.asarray(state)[:self.retained]

    def output_values(self, state) -> np.ndarray:
        return self.modal_outputs @ np.asarray(state)[:self.retained]

    def modal_acceleration(self, state, x) -> np.ndarray:
        r = self.retained
        state = np.asarray(state)
        return (self.modal_force(x) - 2.0 * self.damping_ratio * self.omega * state[r:]
                - self.omega ** 2 * state[:r])

    def acceleration_values(self, state, x) -> np.ndarray:
        return self.modal_accelerations @ self.modal_acceleration(state, x)

    def acceleration_matrix(self) -> np.ndarray:
        """A with ``acceleration_values(s, x) = A [s; x]``: u'' = f - 2 zeta w u' - w^2 u
        with f = V_r^T B x, as one matrix (the FMU's feedthrough output in one product)."""
        modal = np.hstack([-np.diag(self.omega ** 2), -np.diag(2.0 * self.damping_ratio * self.omega),
                           self.modal_forces])
        return self.modal_accelerations @ modal

    def energy(self, state, x=None) -> float:
        """Kinetic plus strain energy of the modes, about the static state of inputs x."""
        r = self.retained
        state = np.asarray(state)
        offset = state[:r] - (0.0 if x is None else self.static_state(x)[:r])
        return 0.5 * float(state[r:] @ state[r:] + (self.omega * offset) @ (self.omega * offset))

    # ------------------------------------------------------------------ stepping
    def step_matrix(self, h: float) -> np.ndarray:
        """K with [s_next; y; a] = K [s; x] over a step h (cached per step size)."""
        k = self._steps.get(h)
        if k is None:
            k = self._steps[h] = self._step_matrix(h)
        return k

    def _step_matrix(self, h: float) -> np.ndarray:
        r, n_in = self.retained, len(self.inputs)
        transition = np.zeros((2 * r, 2 * r + n_in))
        for i, w in enumerate(self.omega):
            phi, gamma = discrete_oscillator(float(w), self.damping_ratio, h)
            transition[[i, r + i], i] = phi[:, 0]
            transition[[i, r + i], r + i] = phi[:, 1]
            transition[[i, r + i], 2 * r:] = np.outer(gamma, self.modal_forces[i])
        # u'' at the end of the step: f - 2 zeta w u' - w^2 u, with the inputs held
        held = np.zeros((r, 2 * r + n_in))
        held[:, 2 * r:] = self.modal_forces
        acceleration = held - (np.diag(self.omega ** 2) @ transition[:r]
                               + np.diag(2.0 * self.damping_ratio * self.omega) @ transition[r:])
        return np.vstack([transition, self.modal_outputs @ transition[:r],
                          self.modal_accelerations @ acceleration])

    def step(self, state, x, h: float) -> np.ndarray:
        """The state after a step h with the inputs x held (the reference, not the hot path)."""
        k = self.step_matrix(h)
        return k[:2 * self.retained] @ np.concatenate([state, np.asarray(x, dtype=float)])
