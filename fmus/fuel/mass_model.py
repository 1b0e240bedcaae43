"""Fuel mass properties of every tank at the current contents and specific force, exact
(fuel plane and tetrahedra) or from the precomputed tables, each tank recomputed only
when its mass, the density or the direction changed."""

from __future__ import annotations

from ..common.mass_properties import MassProperties
from .fuel_plane import fuel_mass_properties
from .tables import TableModel, direction_angles
from .tanks import Tank


class TankMassModel:
    def __init__(self, tanks: list[Tank], tables: TableModel | None = None):
        self.tanks = tanks
        self.tables = tables
        self._keys: list = [None] * len(tanks)
        self._parts: list[MassProperties] = [MassProperties(0.0)] * len(tanks)
        self.outside_table = False   #: the last direction fell outside the tables

    def properties(self, masses: list[float], density: float, up) -> list[MassProperties]:
        """Per-tank MassProperties for ``masses`` (kg) of fuel at ``density`` with the
        unit specific-force direction ``up`` (a tuple of three floats)."""
        tables = self.tables
        angles = direction_angles(up) if tables is not None else None
        use_table = angles is not None and tables.covers(*angles)
        self.outside_table = angles is not None and not use_table
        if use_table:
            tables.direction(*angles)
        parts, keys = self._parts, self._keys
        pending = []      # tanks for the tables: (index, mass, key)
        for i, (tank, mass) in enumerate(zip(self.tanks, masses)):
            key = (mass, density, up, use_table)
            if key == keys[i]:
                continue
            if mass == 0.0:
                parts[i] = MassProperties(0.0)
                keys[i] = key
                continue
            volume = min(mass / density, tank.capacity)
            if use_table:
                pending.append((i, mass, key, volume / tank.capacity))
            else:
                mp, _ = fuel_mass_properties(tank.shape, up, volume, density, tank.capacity)
                parts[i] = MassProperties(mass, *(float(v) for v in mp[1:4]),
                                          *(float(v) * mass / mp.mass for v in mp[4:]))
                keys[i] = key
        if pending:
            rows = tables.tanks([p[0] for p in pending], [p[3] for p in pending])
            for (i, mass, key, _), row in zip(pending, rows):
                x, y, z, jxx, jyy, jzz, jxy, jxz, jyz = row
                parts[i] = MassProperties(mass, x, y, z, mass * jxx, mass * jyy, mass * jzz,
                                          mass * jxy, mass * jxz, mass * jyz)
                keys[i] = key
        return parts
