"""Small scalar solvers shared by the engine design calculations."""

from __future__ import annotations


def secant(f, x0: float, x1: float, scale: float, tol: float = 1e-15, iterations: int = 60) -> float:
    """Root of ``f`` by the secant method from ``x0``, ``x1``; stops at |f| <= tol * scale."""
    f0, f1 = f(x0), f(x1)
    for _ in range(iterations):
        if abs(f1) <= tol * scale or f1 == f0:
            break
        x0, x1 = x1, x1 - f1 * (x1 - x0) / (f1 - f0)
        f0, f1 = f1, f(x1)
    return x1
