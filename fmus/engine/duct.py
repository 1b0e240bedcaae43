"""Ducts with a pressure-loss factor (Eqs 5.43-5.49), splitter and mixer (Eqs 5.50-5.52)."""

from __future__ import annotations


def loss_factor(pressure_ratio: float, flow_function: float) -> float:
    """F_PL from a design pressure ratio P02/P01 and inlet flow function Q1 (Eqs 5.47, 5.98)."""
    return (1.0 - pressure_ratio) / (flow_function * flow_function)


def pressure_ratio(loss: float, flow_function: float) -> float:
    """P02/P01 = 1 - F_PL Q1^2 (Eq. 5.49, 5.102)."""
    return 1.0 - loss * flow_function * flow_function


def split(mass_flow: float, fractions) -> list[float]:
    """Outlet mass flows W_n = lambda_n W_1 of a splitter (Eq. 5.50); the fractions sum to 1 (5.51).

    Pressure and temperature pass unchanged to every outlet.
    """
    total = sum(fractions)
    if abs(total - 1.0) > 1e-12:
        raise ValueError(f"splitter fractions sum to {total}, not 1 (Eq. 5.51)")
    return [f * mass_flow for f in fractions]


def mix(flows, enthalpies) -> tuple[float, float]:
    """(W2, h02) of a mixer: mass and enthalpy flows add (Eq. 5.52)."""
    total = sum(flows)
    return total, sum(w * h for w, h in zip(flows, enthalpies)) / total
