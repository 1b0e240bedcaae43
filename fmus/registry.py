"""The units ``aerofmu build`` builds: FMU model name -> ``"module:Class"``.

A new unit is added here once its package exists (see README, "Adding a unit").
"""

UNITS: dict[str, str] = {
    "Airframe": "fmus.airframe.fmu:AirframeSlave",
    "Turbojet": "fmus.engine.fmu:TurbojetSlave",
    "Turbofan": "fmus.engine.fmu:TurbofanSlave",
    "FlightControl": "fmus.flight_control.fmu:FlightControlSlave",
    "FuelSystem": "fmus.fuel.fmu:FuelSystemSlave",
    "Structure": "fmus.structure.fmu:StructureSlave",
}

#: modules with a ``register(subparsers)`` adding a unit's ``aerofmu <unit> ...`` analyses
ANALYSIS_COMMANDS: tuple[str, ...] = (
    "fmus.airframe.cli",
    "fmus.engine.cli",
    "fmus.fuel.cli",
    "fmus.flight_control.cli",
    "fmus.structure.cli",
)
