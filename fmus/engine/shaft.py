"""Spool dynamics: Newton's second law for the shaft (Eq. 5.78, 5.103).

With N the speed relative to the design speed omega_d (rad/s), I omega dw/dt = power
gives dN/dt = (eta_mech J_turbine - J_compressor) / (I omega_d^2 N). The mechanical
efficiency multiplies the turbine power (Eq. 5.93: J_turbine = J_compressor / eta_mech
in the steady state).
"""

from __future__ import annotations

#: relative speed below which the rate is evaluated at this speed (keeps 1/N finite when
#: a starved engine runs down)
MIN_SPEED = 0.05


def speed_rate(turbine_power: float, compressor_power: float, mechanical_efficiency: float,
               inertia: float, design_speed: float, speed: float) -> float:
    """dN/dt of the relative spool speed N (1/s)."""
    return ((mechanical_efficiency * turbine_power - compressor_power)
            / (inertia * design_speed * design_speed * max(speed, MIN_SPEED)))
