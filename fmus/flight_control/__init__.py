"""FlightControl unit: autopilot and autothrottle designed on the airframe's linear model."""
