"""Whole runs: failures mid-run keep results and the process, scenarios, checkpoints."""

from __future__ import annotations

import numpy as np
import pytest

from orchestrator.master import MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate
from orchestrator.scenario import Scenario
from orchestrator.system import Component, Connection, System, SystemDefinitionError


def oscillator_and_gain(built, foreign, crash_time=1e9) -> System:
    system = System("with_foreign")
    system.components["m1"] = Component("m1", built("Oscillator"), parameters={"x0": 1.0})
    system.components["gain"] = Component("gain", foreign("CrashingGain"),
                                          parameters={"crash_time": crash_time, "gain": 3.0})
    system.connections = [Connection("m1", "x", "gain", "u")]
    return system


def test_a_foreign_fmu_runs_with_ours(built, foreign, tmp_path):
    result = simulate(oscillator_and_gain(built, foreign), stop_time=0.5,
                      options=MasterOptions(step_size=0.01), output=tmp_path / "r.csv")
    assert result.status == "completed", result.reason
    results = read_results(tmp_path / "r.csv")
    # the gain sees x at the start of its step (Gauss-Seidel after m1): y = 3 x(t_k)
    assert results["gain.y"][-1] == pytest.approx(3.0 * results["m1.x"][-1], rel=1e-12)
    # a plain pythonfmu FMU declares no dependencies: the master must assume feedthrough
    assert result.report["algebraic_loops"] == []


def test_a_fatal_fmu_stops_the_run_with_a_report_and_results_kept(built, foreign, tmp_path):
    result = simulate(oscillator_and_gain(built, foreign, crash_time=0.3), stop_time=1.0,
                      options=MasterOptions(step_size=0.01), output=tmp_path / "r.h5")
    assert result.status == "failed"
    assert "component 'gain' failed in fmi2DoStep at t = 0.3" in result.reason
    assert "status fatal" in result.reason
    results = read_results(tmp_path / "r.h5")
    assert results.time[-1] == pytest.approx(0.3)   # every completed step was saved
    assert len(results.time) == 31
    # the process is fine: the same FMUs run again
    again = simulate(oscillator_and_gain(built, foreign), stop_time=0.05, options=MasterOptions(step_size=0.01))
    assert again.status == "completed"


def test_an_error_status_mid_run_names_the_component_time_and_message(built, tmp_path):
    system = System("failing")
    system.components["m1"] = Component("m1", built("Oscillator"),
                                        parameters={"x0": 0.0, "v0": 10.0, "fail_above": 0.5})
    result = simulate(system, stop_time=1.0, options=MasterOptions(step_size=0.01),
                      output=tmp_path / "r.csv")
    assert result.status == "failed"
    assert "component 'm1' failed in fmi2DoStep" in result.reason
    assert "exceeds fail_above (50% test)" in result.reason
    assert read_results(tmp_path / "r.csv").time[-1] == pytest.approx(0.05)  # x = sin(2 pi t)*10/(2 pi)


def test_scenario_overrides_drive_inputs_and_triggers_stop_the_run(built, tmp_path):
    system = System("driven")
    system.components["m1"] = Component("m1", built("Oscillator"),
                                        parameters={"x0": 0.0, "damping": 20.0})
    scenario = Scenario.from_dict({
        "override": [{"target": "m1.force", "kind": "step", "time": 0.1, "value": 100.0}],
        "trigger": [{"variable": "m1.x", "threshold": 1.0, "direction": "up", "action": "stop",
                     "reason": "displaced"}]})
    result = simulate(system, stop_time=5.0, options=MasterOptions(step_size=0.01),
                      scenario=scenario, output=tmp_path / "r.csv")
    assert result.status == "stopped" and "displaced" in result.reason
    results = read_results(tmp_path / "r.csv")
    force = results["m1.force"]
    assert np.all(force[results.time < 0.1 - 1e-9] == 0.0) and np.all(force[results.time > 0.1 + 1e-9] == 100.0)
    # the static deflection F/k = 100 / (4 pi^2) = 2.53 m is never reached before x = 1 stops it
    assert results["m1.x"][-1] >= 1.0 > results["m1.x"][-2]


def test_a_resumed_run_continues_bit_identically(built, tmp_path):
    def system():
        s = System("two_mass")
        s.components["m1"] = Component("m1", built("Oscillator"), parameters={"stiffness": 10.0, "x0": 1.0})
        s.components["m2"] = Component("m2", built("BaseExcitedMass"), parameters={"stiffness": 10.0})
        s.connections = [Connection("m1", "x", "m2", "base_x"), Connection("m1", "v", "m2", "base_v"),
                         Connection("m2", "base_force", "m1", "force")]
        return s

    options = dict(step_size=0.01, extrapolation=1)
    whole = simulate(system(), stop_time=1.0, options=MasterOptions(**options), output=tmp_path / "whole.csv",
                     checkpoint_at=[0.4], checkpoint_dir=tmp_path)
    assert whole.status == "completed" and len(whole.checkpoints) == 1
    resumed = simulate(system(), stop_time=1.0, options=MasterOptions(**options), output=tmp_path / "rest.csv",
                       resume=whole.checkpoints[0])
    assert resumed.status == "completed", resumed.reason
    a, b = read_results(tmp_path / "whole.csv"), read_results(tmp_path / "rest.csv")
    assert b.time[0] == pytest.approx(0.4)
    tail = a.values[a.time >= 0.4 - 1e-9]
    assert tail.shape == b.values.shape and np.array_equal(tail, b.values)


def test_adaptive_steps_refuse_fmus_that_cannot_roll_back(built, foreign):
    with pytest.raises(SystemDefinitionError, match="gain cannot"):
        simulate(oscillator_and_gain(built, foreign), stop_time=0.1,
                 options=MasterOptions(step_size=0.01, adaptive=True))


def test_decimated_results_keep_every_nth_row_and_the_last(built, tmp_path):
    system = System("one")
    system.components["m1"] = Component("m1", built("Oscillator"))
    result = simulate(system, stop_time=0.95, options=MasterOptions(step_size=0.01),
                      output=tmp_path / "r.h5", decimation=10, record=["m1.x"])
    assert result.status == "completed"
    time = read_results(tmp_path / "r.h5").time
    assert time[:3] == pytest.approx([0.0, 0.1, 0.2]) and time[-2:] == pytest.approx([0.9, 0.95])


def test_a_resumed_run_with_a_scenario_continues_bit_identically(built, tmp_path):
    def system():
        s = System("driven")
        s.components["m1"] = Component("m1", built("Oscillator"), parameters={"x0": 0.5, "damping": 1.0})
        return s

    def scenario():  # a doublet after the checkpoint, and a trigger that must remember x
        return Scenario.from_dict({
            "override": [{"target": "m1.force", "kind": "doublet", "time": 0.15, "duration": 0.06,
                          "amplitude": 30.0}],
            "trigger": [{"variable": "m1.x", "threshold": 0.0, "direction": "down",
                         "action": "stop", "reason": "x crossed zero"}]})

    whole = simulate(system(), stop_time=1.0, options=MasterOptions(step_size=0.01), scenario=scenario(),
                     output=tmp_path / "whole.csv", checkpoint_at=[0.1], checkpoint_dir=tmp_path)
    assert whole.status == "stopped" and whole.time > 0.1
    resumed = simulate(system(), stop_time=1.0, options=MasterOptions(step_size=0.01), scenario=scenario(),
                       output=tmp_path / "rest.csv", resume=whole.checkpoints[0])
    assert resumed.status == "stopped" and resumed.time == whole.time
    a, b = read_results(tmp_path / "whole.csv"), read_results(tmp_path / "rest.csv")
    assert np.array_equal(a.values[a.time >= 0.1 - 1e-9], b.values)


def test_fmu_messages_reach_python_logging_under_the_instance_name(built, caplog):
    import logging

    system = System("failing")
    system.components["m1"] = Component("m1", built("Oscillator"), parameters={"v0": 30.0, "fail_above": 0.1})
    with caplog.at_level(logging.WARNING, logger="aerofmu.fmu"):
        result = simulate(system, stop_time=0.2, options=MasterOptions(step_size=0.01))
    assert result.status == "failed"
    records = [r for r in caplog.records if r.name == "aerofmu.fmu.m1"]
    assert records and records[0].levelno == logging.ERROR
    assert "exceeds fail_above (50% test)" in records[0].getMessage()


def test_an_fmu_whose_model_description_has_a_doctype_is_refused(built, tmp_path):
    import zipfile

    from orchestrator.fmu import FmuInstance
    from orchestrator.system import SystemDefinitionError

    evil = tmp_path / "Evil.fmu"
    with zipfile.ZipFile(built("Oscillator")) as source, zipfile.ZipFile(evil, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename == "modelDescription.xml":
                data = data.replace(b"?>\n", b'?>\n<!DOCTYPE x [<!ENTITY e SYSTEM "file:///etc/passwd">]>\n', 1)
            target.writestr(item, data)
    with pytest.raises(SystemDefinitionError, match="DOCTYPE"):
        FmuInstance(evil, "evil")


def test_component_names_with_dots_from_nested_systems_work_everywhere(built, tmp_path):
    system = System("nested")
    system.components["sub.m1"] = Component("sub.m1", built("Oscillator"))
    scenario = Scenario.from_dict({"override": [{"target": "sub.m1.force", "kind": "step",
                                                 "time": 0.0, "value": 5.0}]})
    result = simulate(system, stop_time=0.1, options=MasterOptions(step_size=0.01), scenario=scenario,
                      parameters={"sub.m1.x0": 0.25}, output=tmp_path / "r.csv", record=["sub.m1.*"])
    assert result.status == "completed", result.reason
    results = read_results(tmp_path / "r.csv")
    assert results["sub.m1.x"][0] == 0.25 and results["sub.m1.force"][-1] == 5.0
    assert results.unit("sub.m1.x") == "m"
    with pytest.raises(SystemDefinitionError, match="names no variable of a component"):
        simulate(system, stop_time=0.1, parameters={"sub.m2.x0": 1.0})


def test_the_folder_of_an_fmu_abandoned_after_a_fatal_error_is_removed_when_the_process_exits(
        built, foreign, tmp_path):
    # the abandoned FMU's library stays loaded, so its folder is kept while the run's
    # process lives; at exit nothing calls it any more and the folder goes
    import os
    import subprocess
    import sys

    from conftest import REPO

    script = f"""
from orchestrator.master import MasterOptions
from orchestrator.run import simulate
from orchestrator.system import Component, Connection, System
system = System("with_foreign")
system.components["m1"] = Component("m1", {str(built("Oscillator"))!r}, parameters={{"x0": 1.0}})
system.components["gain"] = Component("gain", {str(foreign("CrashingGain"))!r},
                                      parameters={{"crash_time": 0.05, "gain": 3.0}})
system.connections = [Connection("m1", "x", "gain", "u")]
result = simulate(system, stop_time=0.2, options=MasterOptions(step_size=0.01), progress=False)
print(result.status, result.reason)
"""
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    done = subprocess.run([sys.executable, "-c", script], cwd=REPO, env={**os.environ, "TMPDIR": str(scratch)},
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("failed") and "status fatal" in done.stdout, done.stdout
    assert "until this process exits" in done.stderr, done.stderr
    assert list(scratch.iterdir()) == []


def test_the_coupling_error_line_says_what_it_compares_and_how_large_the_worst_error_is():
    from orchestrator.run import coupling_error_lines

    error = {"steps": 10, "max_scaled": 178.3, "atol": 1e-6, "rtol": 1e-3,
             "worst_connection": "airframe.my -> structure.my",
             "per_connection": {"airframe.my -> structure.my":
                                {"max": 5259.2, "rms": 558.3, "magnitude": 480769.3}}}
    lines = coupling_error_lines(error)
    assert lines == [
        "  coupling error estimate (each input as used over a step against its source's mean "
        "over the step):",
        "    worst airframe.my -> structure.my: off by up to 5.26e+03 (1.1 % of its largest "
        "|value| 4.81e+05, rms 0.12 %)",
        "    at most 178 x the tolerance an adaptive run keeps (--adaptive: 1e-06 + 0.001 x the "
        "largest |value|); a per-step estimate, not a bound on the results' error"]
    error["per_connection"]["airframe.my -> structure.my"]["magnitude"] = 0.0
    assert "its value was 0 throughout" in coupling_error_lines(error)[1]
