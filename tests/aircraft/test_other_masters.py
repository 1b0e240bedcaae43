"""The generated aircraft archives run unchanged in libcosim (libcosimpy) and agree with
this master on the same schedule (fmpy.ssp: not yet, see orchestrator/aircraft/README.md).

libcosim's fixed-step algorithm is Jacobi with held inputs, so this master runs Jacobi with
held inputs too; over 2 s from the trimmed start every master must keep the aircraft in
its cruise (the archives carry the trimmed start in their parameter bindings).
"""

from __future__ import annotations

import numpy as np
import pytest

from tests.ssp.helpers import run_libcosim

from orchestrator.aircraft.systems import system_path
from orchestrator.master import MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate

SIGNALS = ("airframe.altitude", "airframe.true_airspeed", "engine_1.net_thrust", "fuel.fuel_mass")
STEPS = 100      # 2 s at the archives' 20 ms


@pytest.mark.usefixtures("ssp_archives")
@pytest.mark.parametrize("engine", ("turbofan", "turbojet"))
def test_libcosim_runs_the_aircraft_archive_and_agrees_with_this_master(engine, tmp_path):
    path = system_path(engine)
    libcosim = run_libcosim(path, SIGNALS, STEPS)
    result = simulate(path, stop_time=STEPS * 0.02, progress=False, output=tmp_path / "r.h5",
                      record=list(SIGNALS), options=MasterOptions(algorithm="jacobi", step_size=0.02))
    assert result.status == "completed", result.reason
    ours = read_results(tmp_path / "r.h5")
    values = np.column_stack([ours[s][1:] for s in SIGNALS])
    # same FMUs and schedule; libcosim initialises by its own propagation, so the first
    # inputs differ at rounding level (thrust up to 0.04 N in 28 kN in the first steps)
    np.testing.assert_allclose(libcosim, values, rtol=1e-5, atol=1e-3)
    assert np.max(np.abs(libcosim[:, 0] - 11000.0)) < 1.0
    assert np.max(np.abs(libcosim[:, 1] - 230.15)) < 0.1

