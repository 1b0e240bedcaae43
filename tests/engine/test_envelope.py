"""The fuel control over the flight envelope (issue 18): on a 3 x 3 grid over altitude
0-13 km and Mach 0-0.85, both engines: a throttle-0 start holds idle within 1 percent of
its steady thrust, and idle-to-maximum and maximum-to-idle slams keep T4 below its limit
+ 2 percent and the surge margins above 5 percent (``benchmarks/engine_envelope.py`` runs
a denser grid). The targets are the issue's; the limits are the data files'."""

from __future__ import annotations

import pytest

from fmus.engine.analysis import envelope_point, system_for
from fmus.engine.fuel_control import ACCELERATION, DECELERATION

ALTITUDES, MACHS = (0.0, 6500.0, 13000.0), (0.0, 0.425, 0.85)


@pytest.fixture(scope="module", params=["turbojet", "turbofan"])
def system(request):
    return system_for(request.param)


@pytest.mark.parametrize("altitude", ALTITUDES)
def test_idle_holds_and_slams_keep_t4_and_surge_margin_within_their_limits(system, altitude):
    for mach in MACHS:
        found = envelope_point(system, altitude, mach)
        where = (altitude, mach, found)
        assert found["idle"] <= 0.01, where
        assert found["t4"] <= 0.02, where
        assert found["surge"] >= 0.05, where
        # the slams went through the schedules, and the maximum is well above idle
        assert {ACCELERATION, DECELERATION} <= found["limiters"], where
        idle, maximum = found["thrust"]
        assert maximum > 3.0 * idle > 0.0, where
