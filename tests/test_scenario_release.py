"""An override that ends gives its input back: an unconnected input returns to its start
value (orchestrator/README_runs.md, Overrides)."""

from __future__ import annotations

from orchestrator.master import MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate
from orchestrator.system import Component, System


def test_an_unconnected_input_returns_to_its_start_value_after_a_pulse(built, tmp_path):
    scenario = tmp_path / "pulse.toml"
    scenario.write_text('[[override]]\ntarget = "a.force"\nkind = "pulse"\ntime = 0.1\n'
                        'duration = 0.1\nvalue = 5.0\n')
    system = System("one")
    system.components["a"] = Component("a", built("Oscillator"))
    result = simulate(system, stop_time=0.4, options=MasterOptions(step_size=0.01),
                      scenario=scenario, output=tmp_path / "r.h5", record=["a.force"],
                      progress=False)
    assert result.status == "completed"
    r = read_results(tmp_path / "r.h5")
    force = dict(zip(r.time.round(6), r["a.force"]))
    assert force[0.05] == 0.0 and force[0.15] == 5.0
    assert force[0.25] == 0.0 and force[0.4] == 0.0     # the pulse's window is over
