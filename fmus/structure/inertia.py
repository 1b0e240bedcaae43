"""Generalised inertia by inertia coupling, and the stiffness (Diston Vol. 2, 6.2.3-6.2.4).

Each component's datum displacements follow from its parent's and its own elastic
deflections (6.27, 6.31, 6.32): ``q_n = T_np q_p + S_n dq_n``, with ``T_np`` of
``transformations.transformation`` and ``S_n`` selecting the axes of the elastic DOFs.
Chained from the root (6.33, 6.40) this gives, for every component, the inertia coupling
``G_n`` with ``q_n = G_n dq``, ``dq = [q_0; dq_1; ...; dq_n]`` (6.44). The kinetic energy
``1/2 sum q_n^T M_n q_n`` (6.28, 6.35) then has the generalised inertia

    M = sum_n G_n^T M_n G_n                                       (6.29, 6.36, 6.37, 6.41)

whose block (i, j) is non-zero only when i and j lie on one path from the root (Tables
6.1-6.3). ``M_n`` is the component's inertia at its datum in its own axes: mass m at the
CG offset c with inertia J_cg, moved to the datum by the same transformation,
``M_n = T(c)^T diag(m I, J_cg) T(c)`` (the form of 6.29). The strain energy has the
block-diagonal stiffness ``E = diag(0, E_1, ..., E_n)`` (6.39, 6.42): the root is
unconstrained and carries none. A body the structure carries (a tank's fuel, the payload)
adds ``P^T diag(m I, J) P`` (``added_inertia``), P the displacements at its CG.
"""

from __future__ import annotations

import numpy as np

from ..common.mass_properties import MassProperties
from .components import ROOT_FREEDOMS, Component, Structure
from .transformations import transformation


def component_inertia(c: Component) -> np.ndarray:
    """The 6x6 inertia matrix of a component at its datum, own axes (M_n of 6.35)."""
    body = np.zeros((6, 6))
    body[:3, :3] = c.mass * np.eye(3)
    body[3:, 3:] = c.inertia_tensor()
    t = transformation(c.cg)
    return t.T @ body @ t


def coupling_matrices(structure: Structure) -> list[np.ndarray]:
    """G_n (6 x N) for every component: q_n = G_n dq (6.27, 6.33, 6.40)."""
    n = structure.dof_count
    root = np.zeros((6, n))
    for column, freedom in enumerate(structure.root_freedoms):
        root[ROOT_FREEDOMS[freedom], column] = 1.0
    couplings = [root]
    column = structure.rigid_count
    for c in structure.components[1:]:
        g = transformation(c.position, c.rotation) @ couplings[structure.index(c.parent)]
        for dof in c.elastic:          # S_n: the elastic deflections at the datum
            g[dof.index, column] += 1.0
            column += 1
        couplings.append(g)
    return couplings


def generalised_inertia(structure: Structure, couplings=None) -> np.ndarray:
    """M = sum G_n^T M_n G_n (6.36, 6.37, 6.41), symmetric N x N."""
    couplings = coupling_matrices(structure) if couplings is None else couplings
    m = sum(g.T @ component_inertia(c) @ g for c, g in zip(structure.components, couplings))
    return 0.5 * (m + m.T)


def stiffness(structure: Structure) -> np.ndarray:
    """E = diag(0, E_1, ..., E_n) (6.39, 6.42): a diagonal spring per elastic DOF."""
    diagonal = [0.0] * structure.rigid_count
    for c in structure.components[1:]:
        diagonal += [dof.stiffness for dof in c.elastic]
    return np.diag(diagonal)


def point_transformation(structure: Structure, component: str, point, couplings=None,
                         poses=None) -> np.ndarray:
    """6 x N: displacements [delta; sigma] in root axes at ``point`` (root axes, undeformed)
    on ``component``, from dq. Its transpose maps a force and moment there to generalised
    forces (6.15, 6.16)."""
    couplings = coupling_matrices(structure) if couplings is None else couplings
    poses = structure.poses() if poses is None else poses
    k = structure.index(component)
    origin, rot = poses[k]
    offset = rot @ (np.asarray(point, dtype=float) - origin)
    back = np.zeros((6, 6))
    back[:3, :3] = back[3:, 3:] = rot.T
    return back @ transformation(offset) @ couplings[k]


def added_inertia(structure: Structure, component: str, body: MassProperties, couplings=None,
                  poses=None) -> np.ndarray:
    """N x N: the generalised inertia of a rigid ``body`` (mass, CG and inertia about it in
    root axes) carried by ``component``: ``P^T diag(m I, J) P`` with P the displacements
    at its CG (the form of 6.29 and 6.41: its kinetic energy in dq). A point mass (the
    fuel of a tank) has J = 0 and adds ``m P_d^T P_d``, P_d the translation rows."""
    p = point_transformation(structure, component, body.cg, couplings, poses)
    inertia = np.zeros((6, 6))
    inertia[:3, :3] = body.mass * np.eye(3)
    inertia[3:, 3:] = body.tensor()
    return p.T @ inertia @ p
