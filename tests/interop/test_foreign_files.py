"""Files shaped like those other tools write: OMSimulator's SSD forms, a parameter mapping
with transformations on a nested system, a crane-like stiff pair whose explicit coupling
diverges, FMUs without a binary for this platform, and --record of parameters."""

from __future__ import annotations

import logging

import numpy as np
import pytest

from orchestrator import fmu as fmu_module
from orchestrator.cli import main
from orchestrator.master import MasterOptions
from orchestrator.results import read_results
from orchestrator.run import simulate
from orchestrator.ssp import load_system
from orchestrator.system import Component, Connection, System, SystemDefinitionError

from .body_fmu import build_body

BODY = '''<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="{source}">
  <ssd:Connectors>
    <ssd:Connector name="x" kind="output"><ssc:Real unit="m"/></ssd:Connector>
    <ssd:Connector name="x_other" kind="input"><ssc:Real unit="m"/></ssd:Connector>
    <ssd:Connector name="phase" kind="output"><ssc:Integer/></ssd:Connector>
    <ssd:Connector name="mode" kind="input"><ssc:Integer/></ssd:Connector>
  </ssd:Connectors>{bindings}
</ssd:Component>'''

#: OMSimulator's step-size annotation (oms:Annotations around oms:SimulationInformation)
OMS_STEP = '''<ssd:Annotations>
  <ssc:Annotation type="org.openmodelica">
    <oms:Annotations>
      <oms:SimulationInformation>
        <oms:FixedStepMaster description="oms-ma" stepSize="0.001000" absoluteTolerance="0.000100" relativeTolerance="0.000100"/>
      </oms:SimulationInformation>
    </oms:Annotations>
  </ssc:Annotation>
</ssd:Annotations>'''

#: a nested system "sub" holding body b, wired through sub's own connectors with the
#: startElement=""/endElement="" OMSimulator writes for them
OMS_SYSTEM = f'''<ssd:System name="model">
  <ssd:Elements>
    {BODY.format(name="a", source="Body2.fmu", bindings="")}
    <ssd:System name="sub">
      <ssd:Connectors>
        <ssd:Connector name="pull" kind="input"><ssc:Real unit="m"/></ssd:Connector>
        <ssd:Connector name="where" kind="output"><ssc:Real unit="m"/></ssd:Connector>
        <ssd:Connector name="gear" kind="input"><ssc:Integer/></ssd:Connector>
      </ssd:Connectors>
      <ssd:Elements>
        {BODY.format(name="b", source="Body3.fmu", bindings="")}
      </ssd:Elements>
      <ssd:Connections>
        <ssd:Connection startElement="" startConnector="pull" endElement="b" endConnector="x_other"/>
        <ssd:Connection startElement="b" startConnector="x" endElement="" endConnector="where"/>
        <ssd:Connection startElement="" startConnector="gear" endElement="b" endConnector="mode"/>
      </ssd:Connections>
    </ssd:System>
  </ssd:Elements>
  <ssd:Connections>
    <ssd:Connection startElement="a" startConnector="x" endElement="sub" endConnector="pull"/>
    <ssd:Connection startElement="sub" startConnector="where" endElement="a" endConnector="x_other"/>
    <ssd:Connection startElement="a" startConnector="phase" endElement="sub" endConnector="gear"/>
  </ssd:Connections>
  {OMS_STEP}
</ssd:System>'''

EXPERIMENT = '<ssd:DefaultExperiment startTime="0.000000" stopTime="0.100000"/>'


def test_omsimulator_forms_are_read(ssd_folder, caplog):
    folder = ssd_folder(OMS_SYSTEM, version="2.0", experiment=EXPERIMENT, fmus=("2.0", "3.0"))
    with caplog.at_level(logging.WARNING, logger="aerofmu.ssp"):
        system = load_system(folder)
    warnings = [r for r in caplog.records if r.name == "aerofmu.ssp"]
    assert len(warnings) == 1 and "version '2.0'" in warnings[0].getMessage()
    assert system.step_size == 0.001                       # oms:FixedStepMaster@stepSize
    flat = {(c.start_component, c.start_connector, c.end_component, c.end_connector)
            for c in system.connections}
    assert flat == {("a", "x", "sub.b", "x_other"), ("sub.b", "x", "a", "x_other"),
                    ("a", "phase", "sub.b", "mode")}      # Integer feeds the Enumeration mode
    result = simulate(system, options=MasterOptions(), progress=False)
    assert result.status == "completed" and result.report["accepted_steps"] == 100


def test_an_ssd_of_another_version_is_still_refused(ssd_folder):
    folder = ssd_folder(OMS_SYSTEM, version="3.0", fmus=("2.0", "3.0"))
    with pytest.raises(SystemDefinitionError, match="SSD version '3.0' is not 1.x"):
        load_system(folder)


MAPPED = f'''<ssd:System name="top">
  <ssd:Elements>
    <ssd:System name="sub">
      <ssd:Elements>
        {BODY.format(name="b", source="Body1.fmu", bindings="")}
      </ssd:Elements>
      <ssd:ParameterBindings>
        <ssd:ParameterBinding>
          <ssd:ParameterValues>
            <ssv:ParameterSet version="1.0" name="hook">
              <ssv:Parameters>
                <ssv:Parameter name="load_mass"><ssv:Real value="1500" unit="g"/></ssv:Parameter>
                <ssv:Parameter name="gear"><ssv:Integer value="3"/></ssv:Parameter>
                <ssv:Parameter name="free"><ssv:Boolean value="true"/></ssv:Parameter>
                <ssv:Parameter name="b.label"><ssv:String value="hook load"/></ssv:Parameter>
              </ssv:Parameters>
            </ssv:ParameterSet>
          </ssd:ParameterValues>
          <ssd:ParameterMapping>
            <ssm:ParameterMapping version="1.0">
              <ssm:MappingEntry source="load_mass" target="b.mass">
                <ssc:LinearTransformation factor="2.0" offset="0.5"/>
              </ssm:MappingEntry>
              <ssm:MappingEntry source="gear" target="b.period">
                <ssc:IntegerMappingTransformation>
                  <ssc:MapEntry source="3" target="7"/>
                </ssc:IntegerMappingTransformation>
              </ssm:MappingEntry>
              <ssm:MappingEntry source="free" target="b.enabled">
                <ssc:BooleanMappingTransformation>
                  <ssc:MapEntry source="true" target="false"/>
                </ssc:BooleanMappingTransformation>
              </ssm:MappingEntry>
            </ssm:ParameterMapping>
          </ssd:ParameterMapping>
        </ssd:ParameterBinding>
      </ssd:ParameterBindings>
    </ssd:System>
  </ssd:Elements>
</ssd:System>'''

UNITS = '''<ssd:Units><ssc:Unit name="g"><ssc:BaseUnit kg="1" factor="0.001"/></ssc:Unit></ssd:Units>
<ssd:DefaultExperiment startTime="0" stopTime="0.05"/>'''


def test_a_parameter_mapping_with_transformations_on_a_nested_system(ssd_folder, tmp_path):
    system = load_system(ssd_folder(MAPPED, experiment=UNITS, fmus=("1.0",)))
    # 1500 g is 1.5 kg (unit conversion first), then 2 x 1.5 + 0.5 (the linear transformation)
    assert system.components["sub.b"].parameters == {
        "mass": 3.5, "period": 7, "enabled": False, "label": "hook load"}
    result = simulate(system, options=MasterOptions(step_size=0.01), output=tmp_path / "r.csv",
                      record=["sub.b.x", "sub.b.*mass", "sub.b.label", "sub.b.enabled"],
                      progress=False)
    assert result.status == "completed", result.reason
    results = read_results(tmp_path / "r.csv")
    assert results.names == ["sub.b.x"]
    assert results.metadata["parameters"] == {"sub.b.mass": 3.5, "sub.b.label": "hook load",
                                              "sub.b.enabled": False}   # FMI 1.0: no calculatedParameter


def test_record_matches_calculated_parameters_once_in_the_metadata(body, tmp_path):
    system = System("one")
    system.components["a"] = Component("a", body("3.0"), parameters={"stiffness": 5.0, "coupling": 4.0,
                                                                     "mass": 4.0})
    result = simulate(system, stop_time=0.05, options=MasterOptions(step_size=0.01), progress=False,
                      output=tmp_path / "r.h5", record=["a.x", "a.omega", "a.mass", "a.period"])
    assert result.status == "completed", result.reason
    results = read_results(tmp_path / "r.h5")
    assert results.names == ["a.x"] and len(results.time) == 6
    assert results.metadata["parameters"] == {"a.omega": pytest.approx(1.5, rel=1e-15),   # sqrt(9 / 4)
                                              "a.mass": 4.0, "a.period": 10}
    with pytest.raises(SystemDefinitionError, match="--record: nothing matches a.nothing"):
        simulate(system, stop_time=0.05, output=tmp_path / "s.csv", record=["a.nothing"], progress=False)


def crane(body, step: float) -> System:
    """A 1 t trolley on a rail spring and a 100 kg load on a 100 MN/m cable, coupled both
    ways through their positions: the load's own period is 2 pi sqrt(100 / 1e8) = 6.3 ms,
    shorter than a 10 ms step, and the explicit coupling amplifies the motion until it
    overflows to inf and NaN (after about 7 s)."""
    system = System("crane", step_size=step)
    system.components["trolley"] = Component("trolley", body("2.0"), parameters={
        "mass": 1000.0, "stiffness": 1.0e4, "coupling": 1.0e8, "x0": 0.01})
    system.components["load"] = Component("load", body("2.0"), parameters={
        "mass": 100.0, "stiffness": 0.0, "coupling": 1.0e8})
    system.connections = [Connection("trolley", "x", "load", "x_other"),
                          Connection("load", "x", "trolley", "x_other")]
    return system


def test_a_non_finite_output_fails_the_run_naming_component_variable_and_time(body, tmp_path):
    result = simulate(crane(body, 0.01), stop_time=20.0, options=MasterOptions(algorithm="jacobi"),
                      output=tmp_path / "crane.csv", progress=False)
    assert result.status == "failed"
    assert result.reason.startswith(("component 'trolley' output ", "component 'load' output "))
    assert "(non-finite; --allow-nonfinite to run on)" in result.reason
    assert f"at t = {result.time:.6g} s" in result.reason and result.time < 20.0
    results = read_results(tmp_path / "crane.csv")      # kept, up to and with the failing row
    assert results.time[-1] == pytest.approx(result.time)
    assert np.all(np.isfinite(results.values[:-1])) and not np.all(np.isfinite(results.values[-1]))
    # the same pair at a step well inside the load's period stays finite
    fine = simulate(crane(body, 0.0005), stop_time=0.2, options=MasterOptions(algorithm="jacobi"),
                    progress=False)
    assert fine.status == "completed", fine.reason


def test_allow_nonfinite_runs_on(body, tmp_path):
    result = simulate(crane(body, 0.01), stop_time=20.0, options=MasterOptions(algorithm="jacobi"),
                      output=tmp_path / "crane.csv", progress=False, allow_nonfinite=True)
    assert result.status == "completed" and result.time == pytest.approx(20.0)
    results = read_results(tmp_path / "crane.csv")
    assert all(np.isnan(results[name][-1]) for name in ("trolley.x", "trolley.v", "load.x", "load.v"))


def test_the_command_line_exits_1_on_a_non_finite_output(body, tmp_path, capsys, ssd_folder):
    system = f'''<ssd:System name="crane">
      <ssd:Elements>
        {BODY.format(name="trolley", source="Body2.fmu", bindings=_binding(1000.0, 1.0e4, 0.01))}
        {BODY.format(name="load", source="Body2.fmu", bindings=_binding(100.0, 0.0, 0.0))}
      </ssd:Elements>
      <ssd:Connections>
        <ssd:Connection startElement="trolley" startConnector="x" endElement="load" endConnector="x_other"/>
        <ssd:Connection startElement="load" startConnector="x" endElement="trolley" endConnector="x_other"/>
      </ssd:Connections>
    </ssd:System>'''
    folder = ssd_folder(system, experiment='<ssd:DefaultExperiment startTime="0" stopTime="20"/>')
    out = tmp_path / "crane.csv"
    assert main(["run", str(folder), "--step", "0.01", "--algorithm", "jacobi", "--no-progress",
                 "--output", str(out)]) == 1
    assert "non-finite" in capsys.readouterr().out and out.is_file()
    assert main(["run", str(folder), "--step", "0.01", "--algorithm", "jacobi", "--no-progress",
                 "--output", str(out), "--allow-nonfinite"]) == 0


def _binding(mass, stiffness, x0):
    rows = "".join(f'<ssv:Parameter name="{n}"><ssv:Real value="{v}"/></ssv:Parameter>'
                   for n, v in (("mass", mass), ("stiffness", stiffness), ("coupling", 1.0e8), ("x0", x0)))
    return (f'<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
            f'<ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>{rows}</ssv:Parameters></ssv:ParameterSet>'
            f'</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')


@pytest.mark.parametrize("version, platforms", [("2.0", ["win64", "darwin64"]),
                                                ("3.0", ["x86_64-windows"]), ("1.0", [])])
def test_an_fmu_without_a_binary_for_this_platform_is_refused_before_instantiation(
        tmp_path, monkeypatch, version, platforms):
    fmu = build_body(version, tmp_path, platforms=platforms)
    system = System("elsewhere")
    system.components["a"] = Component("a", fmu)

    def instantiated(*_args, **_kwargs):
        raise AssertionError("an FMU was instantiated")
    monkeypatch.setattr(fmu_module.FmuInstance, "__init__", instantiated)
    expected = ", ".join(sorted(platforms)) or "none"
    with pytest.raises(SystemDefinitionError, match=rf"component 'a' \({fmu.name}\): no binary for this "
                       rf"platform \(binaries/.*/Body.so is missing\); the FMU has binaries for: {expected}$"):
        simulate(system, stop_time=0.1, progress=False)
