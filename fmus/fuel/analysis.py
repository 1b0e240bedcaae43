"""Fuel-system analyses (book section 6.3.4): height/volume curves over pitch (Figure
6.10), the fuel schedule (aircraft CG against total mass along the burn sequence) with
its onion envelope over pitch -90 .. +90 deg (Figure 6.16), and the fuel in every tank at
a fill and attitude (Figures 6.14-6.15). All exact (fuel plane and tetrahedra)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from ..common.mass_properties import MassProperties, add
from .density import density
from .fuel_plane import cut, height_of_volume, up_direction
from .mass_model import TankMassModel
from .system import fill_in_order, system_properties
from .tanks import FuelData, Tank, default_specific_force


def height_volume(tank: Tank, pitches, points: int = 41):
    """Fuel height above the tank's lowest point (along the specific force) against the
    volume, one curve per pitch angle (rad): {pitch: (volumes, heights)}."""
    curves = {}
    for pitch in pitches:
        up = up_direction(default_specific_force(pitch))
        low = float(np.min(tank.shape.vertices @ up))
        volumes = np.linspace(0.0, tank.capacity, points)
        heights = [height_of_volume(tank.shape, up, v, tank.capacity) - low for v in volumes]
        curves[pitch] = (volumes, np.array(heights))
    return curves


class FuelModel:
    """The fuel of a load in steady level flight at a pitch angle, exact."""

    def __init__(self, data: FuelData):
        self.data = data
        self.tanks = list(data.tanks.values())
        self.rho = density(data.fuel_type, data.reference_temperature)
        self.capacity = sum(self.rho * t.capacity for t in self.tanks)

    def masses(self, total: float) -> list[float]:
        load = fill_in_order(self.data.tanks, self.data.stages(), total, self.rho)
        return [load[t.name] for t in self.tanks]

    def parts(self, total: float, pitch: float) -> list[MassProperties]:
        up = tuple(float(v) for v in up_direction(default_specific_force(pitch)))
        return TankMassModel(self.tanks).properties(self.masses(total), self.rho, up)

    def fuel(self, total: float, pitch: float) -> MassProperties:
        return system_properties(self.parts(total, pitch))


@dataclass(frozen=True)
class ScheduleRow:
    fuel_mass: float       #: kg
    total_mass: float      #: kg, zero-fuel plus fuel
    cg_x: float            #: m, aircraft CG at the reference pitch
    cg_x_min: float        #: m, the onion envelope over the pitch range
    cg_x_max: float
    pitch_of_min: float    #: rad
    pitch_of_max: float


def schedule(model: FuelModel, zero_fuel: MassProperties, points: int = 15,
             pitch: float = 0.0, pitch_range=(-0.5 * math.pi, 0.5 * math.pi),
             samples: int = 37) -> list[ScheduleRow]:
    """Aircraft CG x against total mass from full tanks to empty along the burn sequence
    (Figure 6.16), with the extremes over the pitch range: sampled, then each refined by a
    bounded scalar search about the best sample."""
    rows = []
    grid = np.linspace(*pitch_range, samples)
    step = grid[1] - grid[0]
    for fuel_mass in _schedule_masses(model, points):
        def cg_x(theta, fuel_mass=fuel_mass):
            fuel = model.fuel(fuel_mass, theta)
            return add(zero_fuel, fuel).x if fuel.mass > 0.0 else zero_fuel.x

        values = [cg_x(t) for t in grid]
        extremes = []
        for sign in (1.0, -1.0):   # minimum, then maximum
            k = int(np.argmin([sign * v for v in values]))
            lo, hi = max(pitch_range[0], grid[k] - step), min(pitch_range[1], grid[k] + step)
            found = minimize_scalar(lambda t: sign * cg_x(t), bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-7})
            best = (found.x, sign * found.fun) if sign * found.fun < sign * values[k] else (grid[k], values[k])
            extremes.append(best)
        (p_min, x_min), (p_max, x_max) = extremes
        rows.append(ScheduleRow(float(fuel_mass), zero_fuel.mass + float(fuel_mass), cg_x(pitch),
                                x_min, x_max, float(p_min), float(p_max)))
    return rows


def _schedule_masses(model: FuelModel, points: int) -> list[float]:
    """Evenly spaced fuel masses from full to empty plus the stage boundaries (where a
    stage runs dry the schedule has a corner)."""
    boundaries, total = [], 0.0
    for stage in reversed(model.data.stages()):
        total += sum(model.rho * model.data.tanks[n].capacity for n in stage)
        boundaries.append(total)
    masses = set(np.linspace(model.capacity, 0.0, points).tolist()) | set(boundaries[:-1])
    return sorted(masses, reverse=True)


def wet_parts(model: FuelModel, fill: float, pitch: float):
    """For the 3-D view (Figures 6.14-6.15): every tank ``fill`` full (fraction of its
    volume) at ``pitch``: per tank (tank, wet part (vertices, faces) or None, fuel)."""
    up = up_direction(default_specific_force(pitch))
    masses = [fill * model.rho * t.capacity for t in model.tanks]
    parts = TankMassModel(model.tanks).properties(masses, model.rho, tuple(float(v) for v in up))
    result = []
    for tank, mass, mp in zip(model.tanks, masses, parts):
        volume = mass / model.rho
        wet = None
        if volume > 0.0:
            wet = cut(tank.shape, up, height_of_volume(tank.shape, up, volume, tank.capacity))
        result.append((tank, wet, mp))
    return result
