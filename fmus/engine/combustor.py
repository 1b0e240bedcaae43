"""Combustor: fuel energy addition and the cold/hot pressure loss (Eqs 5.64-5.66, 5.91-5.92, 5.100).

Energy balance of Eq. 5.65 / 5.92: (W + Wf) h03 = W h02 + Wf e_f, with h of the
combustion products at the fuel/air ratio Wf/W (gas module, datum 200 K, Eq. 5.112) and
the energy each kilogram of fuel brings, e_f = eta_C h_f plus the enthalpy the change of
composition carries at the temperature the heating value is stated at (the gas module's
``combustor_exit_enthalpy``; about 0.4 percent of h_f, so the result does not depend on the
datum). e_f is the same for every fuel/air ratio below stoichiometric.
"""

from __future__ import annotations

from . import gas
from .numerics import secant

COLD_SHARE = 0.95  #: share of the design loss that is the cold (aerodynamic) loss (Eq. 5.66)


def fuel_energy(efficiency: float, heating_value: float) -> float:
    """e_f: energy per kg of fuel entering the gas, J/kg (eta_C h_f + formation term)."""
    far = 0.01
    return gas.combustor_exit_enthalpy(0.0, 0.0, far, efficiency, heating_value) * (1.0 + far) / far


def exit_enthalpy(air_flow: float, h_in: float, fuel_flow: float, energy_per_fuel: float) -> float:
    """h03 from the energy balance (Eq. 5.92), J/kg."""
    return (air_flow * h_in + fuel_flow * energy_per_fuel) / (air_flow + fuel_flow)


def fuel_air_ratio(t_in: float, t_out: float, energy_per_fuel: float) -> float:
    """Fuel/air ratio heating dry air from ``t_in`` to ``t_out`` (Eq. 5.92 solved for Wf/W)."""
    h_in = gas.enthalpy(t_in, 0.0)

    def residual(far):
        return (1.0 + far) * gas.enthalpy(t_out, far) - h_in - far * energy_per_fuel

    guess = (gas.enthalpy(t_out, 0.0) - h_in) / energy_per_fuel
    far = secant(residual, guess, guess * 1.01, scale=energy_per_fuel * guess + h_in)
    if not 0.0 < far <= gas.FAR_MAX:
        raise ValueError(f"fuel/air ratio {far:.4g} for {t_in:.1f} K -> {t_out:.1f} K is outside "
                         f"0 .. {gas.FAR_MAX} (turbine_inlet_temperature too high?)")
    return far


def loss_factors(pressure_ratio: float, flow_function: float,
                 temperature_ratio: float) -> tuple[float, float]:
    """(F_cold, F_hot) from the design pressure ratio, Q and T03/T02 (Eqs 5.66, 5.98).

    F_cold = 0.95 F_PL; F_hot (T03/T02 - 1) = 0.05 F_PL at the design point.
    """
    total = (1.0 - pressure_ratio) / (flow_function * flow_function)
    return COLD_SHARE * total, (1.0 - COLD_SHARE) * total / (temperature_ratio - 1.0)


def pressure_ratio(f_cold: float, f_hot: float, temperature_ratio: float,
                   flow_function: float) -> float:
    """P03/P02 = 1 - (F_cold + F_hot (tau - 1)) Q^2 (Eq. 5.100)."""
    return 1.0 - (f_cold + f_hot * (temperature_ratio - 1.0)) * flow_function * flow_function
