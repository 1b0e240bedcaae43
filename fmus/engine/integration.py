"""Stiff integration at the communication step: a two-stage Rosenbrock W-method (ROS2).

The engine's pressure and mass-flow states settle in milliseconds while the spools take
seconds, so an explicit method would need sub-steps of a fraction of a millisecond. ROS2
(Verwer, Spee, Blom and Hundsdorfer 1999; gamma = 1 + 1/sqrt(2)) is second order for any
approximation of the Jacobian and L-stable with the exact one:

    (I - gamma h J) k1 = f(y)
    (I - gamma h J) k2 = f(y + h k1) - 2 k1
    y+ = y + h (3 k1 + k2) / 2

The Jacobian is estimated by forward differences in scaled states and kept while the
state stays within ``refresh_distance`` (scaled, max norm) of where it was taken and the
caller's key (inputs, regime) is unchanged, so a steady engine costs two derivative
evaluations per step. ``advance`` controls the step: the difference between the
second-order result and the embedded first-order one, y + h k1, estimates the local
error; a step whose estimate exceeds ``tolerance`` (scaled states), or that leaves the
caller's domain, is halved (recursively, at most ``max_depth`` times), so sudden events
(a relight, a throttle slam) are resolved while smooth running keeps one step. Plain Python
on short lists (for 5 to 11 states faster than array calls), except the product with the
kept inverse iteration matrix (numpy: five times faster than list dot products at 11).
"""

from __future__ import annotations

import math
from operator import add, sub

import numpy as np

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)


def lu_factor(a):
    """In-place LU with partial pivoting of a list-of-lists matrix; returns (lu, pivots)."""
    n = len(a)
    piv = list(range(n))
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(a[i][k]))
        if a[p][k] == 0.0:
            raise ZeroDivisionError("singular iteration matrix")
        if p != k:
            a[k], a[p] = a[p], a[k]
            piv[k], piv[p] = piv[p], piv[k]
        row_k = a[k]
        inv = 1.0 / row_k[k]
        for i in range(k + 1, n):
            row = a[i]
            m = row[k] * inv
            if m != 0.0:
                row[k] = m
                for j in range(k + 1, n):
                    row[j] -= m * row_k[j]
            else:
                row[k] = 0.0
    return a, piv


def inverse(a):
    """The inverse of a list-of-lists matrix (LU with partial pivoting)."""
    n = len(a)
    lu, piv = lu_factor([list(row) for row in a])
    columns = [lu_solve(lu, piv, [1.0 if i == j else 0.0 for i in range(n)]) for j in range(n)]
    return [[columns[j][i] for j in range(n)] for i in range(n)]


def lu_solve(lu, piv, b):
    n = len(lu)
    x = [b[p] for p in piv]
    for i in range(1, n):
        row = lu[i]
        s = x[i]
        for j in range(i):
            s -= row[j] * x[j]
        x[i] = s
    for i in range(n - 1, -1, -1):
        row = lu[i]
        s = x[i]
        for j in range(i + 1, n):
            s -= row[j] * x[j]
        x[i] = s / row[i]
    return x


class Ros2:
    """ROS2 on ``f(u) -> du/dt`` in scaled states ``u`` (lists of floats)."""

    def __init__(self, f, refresh_distance: float = 0.02, max_age: int = 1000,
                 tolerance: float = 5e-3, max_depth: int = 8, acceptable=None):
        self.f = f
        self.refresh_distance = refresh_distance
        self.max_age = max_age
        self.tolerance = tolerance
        self.max_depth = max_depth
        self.acceptable = acceptable or (lambda u: True)
        self.jacobian_evaluations = 0
        self.reset()

    def reset(self):
        self._inv = None
        self._jac = None
        self._key = None
        self._u_j = None
        self._age = 0

    def invalidate(self):
        """Form a new Jacobian at the next step (the caller's inputs changed materially)."""
        self._jac = None

    def get_state(self):
        """The kept iteration matrix and where it was formed (JSON-ready lists), or None."""
        if self._inv is None or self._jac is None:
            return None
        return [[list(row) for row in self._inv], list(self._key), list(self._u_j), self._h,
                self._age, [list(row) for row in self._jac]]

    def set_state(self, state):
        if state is None:
            self.reset()
            return
        inv, key, u_j, h, age, jac = state
        self._inv = [list(row) for row in inv]
        self._jac = [list(row) for row in jac]
        self._key, self._u_j, self._h, self._age = list(key), list(u_j), h, age

    def jacobian(self, u, f0):
        n = len(u)
        cols = []
        for j in range(n):
            du = 1e-7 * max(1.0, abs(u[j]))
            v = list(u)
            v[j] += du
            fj = self.f(v)
            cols.append([(a - b) / du for a, b in zip(fj, f0)])
        self.jacobian_evaluations += 1
        return [[cols[j][i] for j in range(n)] for i in range(n)]

    def advance(self, u, h, key=None, f0=None, depth=0, f0_approximate=False):
        """u after a step ``h``, halved where the error estimate or the domain demands."""
        try:
            result, error = self.step(u, h, key, f0, f0_approximate)
            ok = error <= self.tolerance and self.acceptable(result)
        except (ValueError, ZeroDivisionError, OverflowError):
            ok, result = False, None
        if ok:
            return result
        if depth >= self.max_depth:
            if result is None:
                raise FloatingPointError(f"no acceptable step down to {h:.3g} s")
            return result
        middle = self.advance(u, 0.5 * h, key, f0, depth + 1, f0_approximate)
        return self.advance(middle, 0.5 * h, key, None, depth + 1)

    def _inverse_array(self):
        """The kept inverse as a numpy array (its product with a vector: 1 us against 5 us
        for 11 list dot products); rebuilt when the inverse is."""
        if self._inv_array_of is not self._inv:
            self._inv_array, self._inv_array_of = np.array(self._inv), self._inv
        return self._inv_array

    _inv_array_of = None

    def step(self, u, h, key=None, f0=None, f0_approximate=False):
        """(u after one step ``h`` from ``u``, error estimate); ``f0`` = f(u) if known (or an
        approximation of it, ``f0_approximate``: the Jacobian is then differenced from f(u))."""
        if f0 is None:
            f0 = self.f(u)
        if (self._jac is None or key != self._key or self._age >= self.max_age
                or max(map(abs, map(sub, u, self._u_j))) > self.refresh_distance):
            # the differences from f(u) itself: a given f0 may be an approximation (the
            # engine's input correction), and its error over the increment 1e-7 would be
            # the Jacobian's (issue 18: thrust jumps at every refresh while a throttle moved)
            self._jac = self.jacobian(u, self.f(u) if f0_approximate else f0)
            self._key, self._u_j, self._age, self._h = key, list(u), 0, None
        if h != self._h:
            gh = GAMMA * h
            jac = self._jac
            n = len(u)
            m = [[(1.0 if i == j else 0.0) - gh * jac[i][j] for j in range(n)] for i in range(n)]
            self._inv = inverse(m)    # kept: a solve is then one matrix-vector product
            self._h = h
        self._age += 1
        dot = self._inverse_array().dot
        k1 = dot(f0).tolist()
        f1 = self.f([a + h * b for a, b in zip(u, k1)])
        k2 = dot([a - 2.0 * b for a, b in zip(f1, k1)]).tolist()
        error = 0.5 * h * max(map(abs, map(add, k1, k2)))   # |y2 - (y + h k1)|
        return [a + 0.5 * h * (3.0 * b + c) for a, b, c in zip(u, k1, k2)], error
