"""Normal modes, orthogonality, modal damping and truncation (Diston Vol. 2, 6.2.1, 6.2.4).

Undamped, unforced: ``M q'' + E q = 0`` (6.2); with ``q = v e^{j w t}`` (6.3, 6.4) the
generalised symmetric eigenproblem ``(E - w^2 M) v = 0`` (the book's 6.5-6.7, 6.45) is solved
by ``scipy.linalg.eigh``; its eigenvectors, the columns of V (6.8, 6.46), are
mass-normalised, so ``V^T M V = I`` and ``V^T E V = diag(w^2)`` (6.47): the modal
coordinates ``dq = V u`` (6.9) decouple into ``m_i u_i'' + e_i u_i = 0`` (6.48). Modal
damping is re-introduced per mode (6.49) as a fraction of critical,
``d_i = zeta 2 sqrt(m_i e_i)`` (6.50-6.52), 1 % by default.

The first ``rigid_count`` modes (the root body's freedoms) have zero frequency: they are
the rigid-body modes, checked to be so (a mechanism, a second zero mode, is an error).
Truncation keeps the lowest elastic modes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .components import Structure
from .inertia import coupling_matrices, generalised_inertia, stiffness

DEFAULT_DAMPING_RATIO = 0.01   #: 1 % of critical (6.52)
RIGID_TOLERANCE = 1.0e-11      #: |w^2| below this fraction of the largest is a zero frequency


class ModesError(ValueError):
    """The structure's modes cannot be formed as asked (names the parameter or the cause)."""


@dataclass(frozen=True)
class NormalModes:
    """All N modes, ascending: eigenvalues w^2 (rad2/s2), shapes V (N x N, columns)."""

    omega2: np.ndarray
    shapes: np.ndarray
    rigid_count: int
    modal_mass: np.ndarray        #: diag(V^T M V) (6.47), 1 for mass-normalised shapes
    modal_stiffness: np.ndarray   #: diag(V^T E V) (6.47)
    damping_ratio: float

    @property
    def omega(self) -> np.ndarray:
        """Undamped natural frequencies, rad/s (rigid-body modes exactly 0)."""
        w = np.sqrt(np.clip(self.omega2, 0.0, None))
        w[:self.rigid_count] = 0.0
        return w

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega / (2.0 * math.pi)

    @property
    def elastic_count(self) -> int:
        return len(self.omega2) - self.rigid_count

    @property
    def modal_damping(self) -> np.ndarray:
        """d_i = zeta d_i,crit, d_i,crit = 2 sqrt(m_i e_i) (6.51, 6.52); 0 for rigid modes."""
        d = self.damping_ratio * 2.0 * np.sqrt(np.clip(self.modal_mass * self.modal_stiffness,
                                                       0.0, None))
        d[:self.rigid_count] = 0.0
        return d

    def retained(self, count: int) -> tuple[np.ndarray, np.ndarray]:
        """(w, V_r): the ``count`` lowest elastic modes (truncation)."""
        if not 0 <= count <= self.elastic_count:
            raise ModesError(f"retained_modes = {count}: the structure has "
                             f"{self.elastic_count} elastic modes (its elastic DOFs); "
                             f"retain 0 .. {self.elastic_count}")
        chosen = slice(self.rigid_count, self.rigid_count + count)
        return self.omega[chosen], self.shapes[:, chosen]


def normal_modes(mass: np.ndarray, stiff: np.ndarray, rigid_count: int,
                 damping_ratio: float = DEFAULT_DAMPING_RATIO) -> NormalModes:
    """Solve (E - w^2 M) v = 0 (6.45) with mass-normalised shapes (6.46, 6.47)."""
    if not 0.0 <= damping_ratio < 1.0:
        raise ModesError(f"damping_ratio {damping_ratio} must lie in [0, 1)")
    omega2, shapes = scipy.linalg.eigh(stiff, mass)
    largest = max(abs(omega2[-1]), 1.0e-300)
    zero = np.abs(omega2) <= RIGID_TOLERANCE * largest
    if int(zero.sum()) != rigid_count or (rigid_count and not zero[:rigid_count].all()):
        raise ModesError(f"{int(zero.sum())} zero-frequency modes where the root's "
                         f"{rigid_count} rigid-body freedoms allow {rigid_count}: "
                         "a mechanism or an inconsistent structure")
    omega2 = omega2.copy()
    omega2[:rigid_count] = 0.0
    modal_mass = np.einsum("ij,ik,kj->j", shapes, mass, shapes)
    modal_stiffness = np.einsum("ij,ik,kj->j", shapes, stiff, shapes)
    return NormalModes(omega2, shapes, rigid_count, modal_mass, modal_stiffness, damping_ratio)


def structure_modes(structure: Structure, damping_ratio: float = DEFAULT_DAMPING_RATIO,
                    added_mass: np.ndarray | None = None):
    """(M, E, modes) of a structure, with ``added_mass`` (N x N: fuel, payload) in M."""
    m = generalised_inertia(structure)
    if added_mass is not None:
        m = m + added_mass
    e = stiffness(structure)
    return m, e, normal_modes(m, e, structure.rigid_count, damping_ratio)


def damping_matrix(mass: np.ndarray, modes: NormalModes) -> np.ndarray:
    """The physical D of 6.43 with the modal damping of 6.49-6.52: V^T D V = diag(d_i).

    With V^T M V = I, V^-1 = V^T M, so D = M V diag(d) V^T M.
    """
    mv = mass @ modes.shapes
    return mv @ np.diag(modes.modal_damping) @ mv.T


# ---------------------------------------------------------------------------- naming
def strain_energy_shares(structure: Structure, modes: NormalModes, k: int) -> dict:
    """{(group, dof name): share} of mode k's strain energy 1/2 e_j v_j^2 (6.39)."""
    e = np.diag(stiffness(structure))
    energy = e * modes.shapes[:, k] ** 2
    total = energy.sum()
    shares: dict = {}
    names = structure.dof_names()
    owners = structure.dof_owner()
    for j in range(structure.rigid_count, len(names)):
        c = structure.components[owners[j]]
        key = (c.group, names[j].split(".", 1)[1])
        shares[key] = shares.get(key, 0.0) + (energy[j] / total if total > 0 else 0.0)
    return shares


def symmetry(structure: Structure, shape: np.ndarray, couplings=None) -> float:
    """+1 for a shape symmetric about the xz-plane, -1 antisymmetric (mirror of y -> -y).

    Each component's datum displacement (root axes) is compared with the mirror image of
    that of the component at the mirrored datum (itself on the centreline); translations
    mirror as (x, -y, z), rotations (pseudo-vectors) as (-x, y, -z).
    """
    couplings = coupling_matrices(structure) if couplings is None else couplings
    poses = structure.poses()
    fields = []
    for (origin, rot), g in zip(poses, couplings):
        u = g @ shape
        fields.append(np.concatenate([rot.T @ u[:3], rot.T @ u[3:]]))
    mirror = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    scale = max(1.0, max(float(np.abs(p[0]).max()) for p in poses))
    dot = norm = 0.0
    for k, (origin, _) in enumerate(poses):
        image = origin * np.array([1.0, -1.0, 1.0])
        partner = k if abs(origin[1]) <= 1e-6 * scale else min(   # on the centreline: itself
            range(len(poses)), key=lambda j: np.linalg.norm(poses[j][0] - image))
        if np.linalg.norm(poses[partner][0] - image) > 1e-6 * scale:
            continue
        dot += float(fields[k] @ (mirror * fields[partner]))
        norm += float(fields[k] @ fields[k])
    return dot / norm if norm > 0 else 0.0


def mode_name(structure: Structure, modes: NormalModes, k: int, couplings=None) -> str:
    """E.g. 'symmetric wing bending': symmetry and the DOF group holding most strain energy."""
    if k < modes.rigid_count:
        return "rigid body"
    shares = strain_energy_shares(structure, modes, k)
    group, dof = max(shares, key=shares.get)
    s = symmetry(structure, modes.shapes[:, k], couplings)
    side = "symmetric " if s > 0.5 else "antisymmetric " if s < -0.5 else ""
    return f"{side}{group} {dof}"
