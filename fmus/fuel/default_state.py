"""The fuel state of a load at a steady attitude: what the Airframe's fuel inputs start
from (``[fuel.default_state]`` of the data file, generated from here)."""

from __future__ import annotations

from ..common.mass_properties import MassProperties
from .density import density
from .fuel_plane import up_direction
from .mass_model import TankMassModel
from .system import fill_in_order, system_properties
from .tanks import DATA_FILE, FuelData, default_specific_force, load_fuel_data

FIELDS = ("mass", "cg_x", "cg_y", "cg_z", "ixx", "iyy", "izz", "ixy", "ixz", "iyz")


def fuel_state(total: float | None = None, pitch: float | None = None,
               data: FuelData | None = None) -> MassProperties:
    """Exact mass properties of ``total`` kg (default load) filled against the burn
    sequence, at the reference temperature, in steady level flight at ``pitch``."""
    data = load_fuel_data(DATA_FILE) if data is None else data
    total = data.default_mass if total is None else total
    pitch = data.default_pitch if pitch is None else pitch
    rho = density(data.fuel_type, data.reference_temperature)
    masses = fill_in_order(data.tanks, data.stages(), total, rho)
    up = tuple(float(v) for v in up_direction(default_specific_force(pitch)))
    tanks = list(data.tanks.values())
    parts = TankMassModel(tanks).properties([masses[t.name] for t in tanks], rho, up)
    return system_properties(parts)


def state_toml(state: MassProperties) -> str:
    """The ``[fuel.default_state]`` block of the data file."""
    # rounding residue of a symmetric load (|y| ~ 1e-16 m, products ~ 1e-17 of the moments)
    # is written as the exact zero the symmetry gives
    scales = [1.0] + [1.0] * 3 + [max(state[4:7])] * 6
    values = [0.0 if abs(v) < 1e-12 * max(s, 1.0) else float(v)
              for v, s in zip(state, scales)]
    lines = ["[fuel.default_state]"]
    lines += [f"{name} = {value!r}" for name, value in zip(FIELDS, values)]
    return "\n".join(lines) + "\n"
