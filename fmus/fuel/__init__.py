"""FuelSystem unit: polyhedral tanks, the fuel plane, exact mass properties, burn sequence."""
