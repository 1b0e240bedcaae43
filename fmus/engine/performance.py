"""What an engine model reports at one state: stations (Table 5.3) and performance."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Station:
    name: str
    mass_flow: float
    pressure: float
    temperature: float
    enthalpy: float
    far: float = 0.0

    @property
    def energy_flow(self) -> float:
        return self.mass_flow * self.enthalpy


@dataclass(frozen=True)
class Performance:
    """What an engine delivers at one state (the FMU outputs and more)."""

    net_thrust: float
    gross_thrust: float
    ram_drag: float
    fuel_flow: float
    shaft_speed: float
    shaft_speed_lp: float
    exhaust_gas_temperature: float
    inlet_mass_flow: float
    stations: tuple[Station, ...]
    balances: tuple[tuple[str, float, float], ...]   #: (equation, inflow, outflow) pairs
    compressor_point: tuple[float, float, float]      #: (relative speed, Q1, P02/P01)

    @property
    def tsfc(self) -> float:
        return self.fuel_flow / self.net_thrust if self.net_thrust > 1.0 else 0.0

    @property
    def max_relative_residual(self) -> float:
        return max(abs(a - b) / max(abs(a), abs(b), 1e-300) for _, a, b in self.balances)
