"""The gas-turbine engine unit after chapter 5 of Diston, *Aircraft Dynamics* (Wiley 2024).

Gas properties (``gas``), one module per component (inlet, compressor, combustor, turbine,
duct, nozzle, shaft, plenum for the control-volume dynamics), the maps, the two engines
(``turbojet``, ``turbofan``), the fuel control, and the thin FMI adapter ``fmu``. Only
``fmu`` imports the toolkit; the physics runs in plain Python floats.
"""
