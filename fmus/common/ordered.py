"""Matrix products whose sums run in a fixed order: the same bits on every CPU.

numpy hands ``a @ b`` to BLAS, whose kernels (chosen by CPU: OpenBLAS ``Haswell``,
``SkylakeX`` ...) block, fuse and add in an order of their own, so the last bits of a
product depend on the machine. :func:`dot` forms the same product from elementwise
products and sums in index order (each correctly rounded, whatever SIMD width numpy
uses). For the few small products of geometry that must be reproducible
(``docs/reproducibility.md``), not for speed.
"""

from __future__ import annotations

import math

import numpy as np


def dot(a, b) -> np.ndarray:
    """``a @ b`` (1-D or 2-D operands, as numpy's), the inner sum in index order."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    left = a[None, :] if a.ndim == 1 else a
    if left.shape[1] != b.shape[0]:
        raise ValueError(f"dot: shapes {a.shape} and {b.shape} do not match")
    # left[:, k, None] * b[k]: an (M, 1) column times row k of b, or times b's k-th value
    out = left[:, 0, None] * b[0]
    for k in range(1, left.shape[1]):
        out = out + left[:, k, None] * b[k]
    if b.ndim == 1:
        out = out[:, 0]
    if a.ndim == 1:
        out = out[0]
    return out


def norm(v) -> float:
    """Euclidean length of a vector, the squares added in index order."""
    return math.sqrt(float(dot(v, v)))
