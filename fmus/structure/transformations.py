"""Coordinate transformations between component datums (Diston Vol. 2, section 6.2.2, 6.2.4).

Generalised displacements at a point are ``q = [delta; sigma]`` (translation, small
rotation, 6.18), measured in the axes of the frame they belong to. For a point 1 at
``r10`` in the axes of point 0:

* skew matrix ``Omega10`` (6.21), so that ``Omega10 sigma = -r10 x sigma``;
* ``delta1 = delta0 - r10 x sigma0``, ``sigma1 = sigma0`` (6.19), i.e. ``q1 = T10 q0`` with
  ``T10 = [[I, Omega10], [0, I]]`` (6.22); generalised forces transform with the transpose,
  ``Q0 = T10^T Q1`` (6.15, 6.16);
* with the axes of 1 rotated by ``R10`` from those of 0 (elementary rotations, 6.34):
  ``T10 = [[R10, R10 Omega10], [0, R10]]`` (6.31).

Rotation matrices are frame rotations: ``v1 = R10 v0`` gives a vector's components in the
rotated axes (the book's chapter 2 convention), e.g. ``R_z(psi) = [[c, s, 0], [-s, c, 0],
[0, 0, 1]]``.
"""

from __future__ import annotations

import math

import numpy as np

AXES = "xyz"


def elementary_rotation(axis: str, angle: float) -> np.ndarray:
    """The frame rotation R_x, R_y or R_z through ``angle`` (rad) about ``axis`` (6.34)."""
    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]])
    if axis == "y":
        return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
    if axis == "z":
        return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    raise ValueError(f"unknown rotation axis {axis!r} (x, y or z)")


def rotation_sequence(rotations) -> np.ndarray:
    """R of a sequence of elementary rotations ``[(axis, angle), ...]``, first applied first."""
    result = np.eye(3)
    for axis, angle in rotations:
        result = elementary_rotation(axis, angle) @ result
    return result


def skew(r) -> np.ndarray:
    """Omega of an offset r = (x, y, z) (6.21): Omega @ sigma = -r x sigma."""
    x, y, z = r
    return np.array([[0.0, z, -y], [-z, 0.0, x], [y, -x, 0.0]])


def transformation(r, rotation=None) -> np.ndarray:
    """T10 (6.22, 6.31): displacements at a datum at ``r`` in, axes rotated by ``rotation``."""
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    t = np.zeros((6, 6))
    t[:3, :3] = rot
    t[:3, 3:] = rot @ skew(r)
    t[3:, 3:] = rot
    return t
