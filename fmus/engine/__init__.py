"""The gas-turbine engine unit: gas properties, components, turbojet and turbofan (book chapter 5)."""
