"""Checks every FMU the project builds must pass, whatever unit it is."""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from lxml import etree

from conftest import ALL_UNITS
from helpers import (STATE_HEADER, crafted_state, error_messages, new_instance, perturbed_inputs, real_ports,
                     run, step_size)

FMI2_XSD = Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"
names = pytest.mark.parametrize("name", sorted(ALL_UNITS))


@names
def test_fmpy_validation_reports_no_problem(built, name):
    assert validate_fmu(str(built(name))) == []


@names
def test_model_description_is_valid_against_the_fmi2_schema(built, name):
    schema = etree.XMLSchema(etree.parse(str(FMI2_XSD)))
    with zipfile.ZipFile(built(name)) as archive:
        document = etree.fromstring(archive.read("modelDescription.xml"))
    assert schema.validate(document), schema.error_log


@names
def test_every_variable_has_a_description_and_every_real_a_defined_unit(built, name):
    md = fmpy.read_model_description(str(built(name)))
    defined = {unit.name for unit in md.unitDefinitions}
    for variable in md.modelVariables:
        assert variable.description, variable.name
        assert variable.variability, variable.name
        if variable.type == "Real":
            assert variable.unit in defined, variable.name
    for attribute in ("description", "author", "version", "license", "generationTool"):
        assert getattr(md, attribute), attribute
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


@names
def test_runs_in_fmpy_simulate_fmu_with_finite_outputs(built, name):
    result = fmpy.simulate_fmu(str(built(name)), stop_time=1.0)
    assert len(result) > 10 and result["time"][-1] == pytest.approx(1.0)
    for field in result.dtype.names:
        assert all(math.isfinite(v) for v in result[field]), field


@names
def test_runs_in_libcosimpy_and_agrees_with_fmpy(built, name):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    instance = new_instance(built(name))
    h = step_size(instance)
    steps = 20
    instance.initialize()
    expected = run(instance, steps)[-1]
    outputs = real_ports(instance, "output")
    instance.free()

    execution = CosimExecution.from_step_size(step_size=int(round(h * 1e9)))
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(built(name)), instance_name="cosim"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.simulate_until(target_time=int(round(steps * h * 1e9)))
    got = observer.last_real_values(slave_index=index,
                                    variable_references=[v.valueReference for v in outputs])
    assert got == pytest.approx(expected, rel=1e-12, abs=1e-12)
    del execution, CosimVariableType


@names
def test_state_round_trip_and_serialisation_restore_bit_identically(built, name):
    reference = new_instance(built(name))
    reference.initialize()
    uninterrupted = run(reference, 10)
    reference.free()

    instance = new_instance(built(name))
    instance.initialize()
    run(instance, 5)
    state = instance.slave.getFMUstate()
    serialised = instance.slave.serializeFMUstate(state)
    first = run(instance, 5, start_time=5 * step_size(instance))
    instance.slave.setFMUstate(state)
    second = run(instance, 5, start_time=5 * step_size(instance))
    instance.slave.setFMUstate(state)  # a state can be restored any number of times
    third = run(instance, 5, start_time=5 * step_size(instance))
    instance.slave.freeFMUstate(state)
    instance.free()
    assert first == uninterrupted[5:]
    assert second == first and third == first

    fresh = new_instance(built(name))
    fresh.initialize()
    restored = fresh.slave.deSerializeFMUstate(serialised)
    fresh.slave.setFMUstate(restored)
    again = run(fresh, 5, start_time=5 * step_size(fresh))
    fresh.free()
    assert again == first


@names
def test_two_instances_in_one_process_are_independent(built, name):
    solo = {}
    for label, perturb in (("a", False), ("b", True)):
        instance = new_instance(built(name))
        instance.initialize()
        inputs = perturbed_inputs(instance) if perturb else None
        solo[label] = run(instance, 8, inputs=inputs)
        instance.free()

    a, b = new_instance(built(name)), new_instance(built(name))
    a.initialize()
    b.initialize()
    inputs_b = perturbed_inputs(b)
    h = step_size(a)
    outputs = [v.valueReference for v in real_ports(a, "output")]
    together = {"a": [], "b": []}
    for k in range(8):
        b.set(**inputs_b)
        a.slave.doStep(k * h, h)
        b.slave.doStep(k * h, h)
        together["a"].append(a.slave.getReal(outputs))
        together["b"].append(b.slave.getReal(outputs))
    a.free()
    b.free()
    assert together == solo


def status_of(call, *args) -> int:
    """The FMI status of an fmpy call (fmpy raises for anything above fmi2Warning)."""
    try:
        call(*args)
        return 0
    except FMICallException as failure:
        return failure.status


def last_error(instance) -> str:
    return [m.text for m in instance.messages if m.status >= 3][-1]


def first_bounded_input(instance):
    ports = real_ports(instance, "input")
    return next((v for v in ports if v.max is not None or v.min is not None), ports[0])


@names
def test_bad_values_answer_error_at_once_naming_the_variable_and_are_not_stored(built, name):
    instance = new_instance(built(name))
    instance.initialize()
    port = first_bounded_input(instance)
    before = run(instance, 1)[-1]
    bad_values = [float("nan"), float("inf"), -float("inf")]
    bad_values += [float(port.max) * 2 + 1] if port.max is not None else []
    bad_values += [float(port.min) - abs(float(port.min)) - 1] if port.min is not None else []
    for bad in bad_values:
        # another, valid value in the same call is not stored either: a call is all or nothing
        other = [v for v in real_ports(instance, "input") if v is not port][:1]
        refs = [v.valueReference for v in other] + [port.valueReference]
        values = [float(v.start) for v in other] + [bad]
        assert status_of(instance.slave.setReal, refs, values) == 3  # fmi2Error, at the call
        assert port.name in last_error(instance) and "refused value" in last_error(instance)
        assert instance.get(port.name) == [float(port.start)]
    outputs = [v.name for v in real_ports(instance, "output")]
    assert instance.get(*outputs) == before  # the refusals changed nothing
    run(instance, 2, start_time=step_size(instance))  # and the instance steps on
    instance.slave.terminate()
    instance.free()


@names
def test_unknown_references_wrong_types_and_fixed_parameters_answer_error(built, name):
    instance = new_instance(built(name))
    instance.initialize()
    count = len(instance.model_description.modelVariables)
    assert status_of(instance.slave.setReal, [count + 7], [1.0]) == 3
    assert f"no variable has value reference {count + 7}" in last_error(instance)
    assert status_of(instance.slave.getReal, [count + 7]) == 3
    assert status_of(instance.slave.getReal, [2 ** 32 - 1]) == 3
    real = real_ports(instance, "output")[0]
    assert status_of(instance.slave.getInteger, [real.valueReference]) == 3
    assert f"'{real.name}'" in last_error(instance) and "is a Real" in last_error(instance)
    assert status_of(instance.slave.setReal, [real.valueReference], [0.0]) == 3  # an output
    assert "cannot be set" in last_error(instance)
    fixed = [v for v in instance.model_description.modelVariables
             if v.causality == "parameter" and v.variability == "fixed"]
    for parameter in fixed[:1]:
        setter = {"Real": instance.slave.setReal, "Integer": instance.slave.setInteger,
                  "Boolean": instance.slave.setBoolean}[parameter.type]
        start = {"Real": float, "Integer": int, "Boolean": lambda v: v in ("true", True)}[parameter.type]
        assert status_of(setter, [parameter.valueReference], [start(parameter.start)]) == 3
        assert f"parameter '{parameter.name}' (fixed, initial exact) cannot be set in state 'step complete'" \
            in last_error(instance)
    run(instance, 1)  # none of it touched the instance
    instance.slave.terminate()
    instance.free()


@names
def test_calls_in_a_state_that_does_not_allow_them_answer_error(built, name):
    instance = new_instance(built(name))
    slave, h = instance.slave, step_size(instance)
    output = [real_ports(instance, "output")[0].valueReference]
    assert status_of(slave.doStep, 0.0, h) == 3                         # instantiated
    assert "fmi2DoStep is not allowed in state 'instantiated'" in last_error(instance)
    assert status_of(slave.getReal, output) == 3
    assert status_of(slave.exitInitializationMode) == 3                 # without enter
    assert status_of(slave.terminate) == 3
    assert status_of(slave.setupExperiment, None, 0.0) == 0
    assert status_of(slave.setupExperiment, None, 0.0) == 3             # a second time
    assert "already called" in last_error(instance)
    assert status_of(slave.enterInitializationMode) == 0
    assert status_of(slave.enterInitializationMode) == 3
    assert status_of(slave.doStep, 0.0, h) == 3
    assert status_of(slave.exitInitializationMode) == 0
    assert status_of(slave.setupExperiment, None, 0.0) == 3
    assert status_of(slave.doStep, 0.0, h) == 0
    assert status_of(slave.terminate) == 0
    for call, args in ((slave.doStep, (h, h)), (slave.terminate, ()), (slave.exitInitializationMode, ()),
                       (slave.setReal, ([real_ports(instance, "input")[0].valueReference], [0.0]))):
        assert status_of(call, *args) == 3                              # terminated
        assert "not allowed in state 'terminated'" in last_error(instance)
    assert len(slave.getReal(output)) == 1                              # still readable
    instance.free()


@names
def test_do_step_refuses_bad_communication_points_and_step_sizes(built, name):
    instance = new_instance(built(name))
    instance.initialize()
    h = step_size(instance)
    nan, inf = float("nan"), float("inf")
    for t, size in ((0.0, 0.0), (0.0, -h), (nan, h), (0.0, nan), (0.0, inf), (inf, h), (h, h), (-h, h)):
        assert status_of(instance.slave.doStep, t, size) == 3, (t, size)
        assert "fmi2DoStep" in last_error(instance)
    assert "differs from the FMU's time 0" in last_error(instance)
    history = run(instance, 3)  # the refusals left it in step complete at t = 0
    assert all(math.isfinite(v) for v in history[-1])
    assert status_of(instance.slave.doStep, 0.0, h) == 3  # its time is now 3 h
    instance.slave.terminate()
    instance.free()


@names
def test_deserialising_bytes_that_are_not_this_fmus_state_answers_error(built, name):
    instance = new_instance(built(name))
    instance.initialize()
    run(instance, 2)
    good = bytes(instance.slave.serializeFMUstate(instance.slave.getFMUstate()))
    other_name = "Oscillator" if name != "Oscillator" else "StubEngine"
    other = new_instance(built(other_name))
    other.initialize()
    foreign = bytes(other.slave.serializeFMUstate(other.slave.getFMUstate()))
    other.free()
    flipped = [bytearray(good) for _ in range(4)]
    for k, position in enumerate((0, 20, 40, len(good) - 1)):  # magic, length, guid, the unit's bytes
        flipped[k][position] ^= 0x10
    random_bytes = bytes((i * 197 + 11) % 256 for i in range(len(good)))
    for bad in [b"", b"x", random_bytes, good[:-1], good[: len(good) // 2], good + b"\0", foreign,
                *map(bytes, flipped)]:
        with pytest.raises(FMICallException) as failure:
            instance.slave.deSerializeFMUstate(bad)
        assert failure.value.status == 3
        assert "fmi2DeSerializeFMUstate" in last_error(instance)
    assert "another FMU" in [m.text for m in instance.messages if "guid differs" in m.text][-1]
    state = instance.slave.deSerializeFMUstate(good)  # the real one still restores
    instance.slave.setFMUstate(state)
    run(instance, 1, start_time=2 * step_size(instance))
    instance.free()


@names
def test_messages_reach_the_host_with_percent_signs_intact(built, name):
    instance = new_instance(built(name))
    instance.slave.setupExperiment(startTime=0.0)
    # fmi2SetDebugLogging with a category name holding printf directives: the loader's
    # message quotes it, escaped for the host's printf-style logger, which formats it back
    # (orchestrator.fmu uses fmpy's logger proxy): the text arrives intact, nothing crashes
    assert status_of(instance.slave.setDebugLogging, True, ["100% %s%n"]) == 3
    assert "unknown log category '100% %s%n'" in last_error(instance)
    instance.free()


SELF_CONTAINED = r"""
import importlib.abc, importlib.machinery, sys
class HostOnly(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        top = name.split(".")[0]
        if top in ("fmus", "orchestrator"):
            raise ImportError("aerofmu is not installed here: " + name)
        if top == "pythonfmu" and path is None:
            entries = [p for p in sys.path if "site-packages" not in p]
            spec = importlib.machinery.PathFinder.find_spec(name, entries)
            if spec is None:
                raise ImportError("pythonfmu is not installed here")
            return spec
        return None
sys.meta_path.insert(0, HostOnly())
import fmpy, math
result = fmpy.simulate_fmu(sys.argv[1], stop_time=0.5)
assert all(math.isfinite(v) for f in result.dtype.names for v in result[f])
loaded = [m.__file__ for m in list(sys.modules.values()) if getattr(m, "__file__", None)]
repository = [sys.argv[2] + "/fmus/", sys.argv[2] + "/orchestrator/"]
assert not [f for f in loaded if f.startswith(tuple(repository))], "repository code was imported"
assert any("aerofmu_" in f for f in loaded)
print("ran", len(result), "steps")
"""


@names
def test_a_copied_fmu_runs_without_aerofmu_installed(built, name, tmp_path):
    copy = tmp_path / "elsewhere" / f"{name}.fmu"
    copy.parent.mkdir()
    copy.write_bytes(built(name).read_bytes())
    repo = str(Path(__file__).resolve().parent.parent)
    done = subprocess.run([sys.executable, "-c", SELF_CONTAINED, str(copy), repo],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "ran" in done.stdout


@names
def test_initial_unknowns_declare_every_input_they_depend_on(built, name):
    # ModelStructure/InitialUnknowns lists dependencies explicitly (no attribute means "all
    # knowns": false algebraic loops in OMSimulator). Sound means: an input moved during
    # initialisation changes only outputs that name it.
    instance = new_instance(built(name))
    md = instance.model_description
    declared = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    assert all(u.dependencies is not None for u in md.initialUnknowns)
    outputs = [v.name for v in real_ports(instance, "output")]
    instance.slave.setupExperiment(startTime=0.0)
    instance.slave.enterInitializationMode()
    baseline = instance.get(*outputs)
    undeclared = []
    for port, value in perturbed_inputs(instance, fraction=0.01).items():
        instance.set(**{port: value})
        try:
            moved = instance.get(*outputs)
        except FMICallException:  # this perturbation is not a valid initial condition
            moved = baseline
        # a change beyond rounding (1e-9 relative; a 1 % move of a real dependency shows
        # far above it, while a trim solved anew may differ in the last bits of outputs
        # that do not depend on the input, e.g. the airspeed rebuilt from body velocities)
        undeclared += [f"{out} depends on {port}" for out, before, after in zip(outputs, baseline, moved)
                       if abs(after - before) > 1e-9 * max(1.0, abs(before)) and port not in declared[out]]
        instance.set(**{port: float(instance.variables[port].start)})
    instance.slave.exitInitializationMode()
    instance.free()
    assert not undeclared


# ---------------------------------------------------------------------- FMU states from elsewhere
def _serialised_after(instance, steps: int) -> bytes:
    run(instance, steps)
    state = instance.slave.getFMUstate()
    serialised = bytes(instance.slave.serializeFMUstate(state))
    instance.slave.freeFMUstate(state)
    return serialised


def _restore_and_run(instance, serialised: bytes, steps: int, start_steps: int):
    instance.slave.setFMUstate(instance.slave.deSerializeFMUstate(serialised))
    return run(instance, steps, start_time=start_steps * step_size(instance))


@names
def test_a_state_restores_before_initialisation_as_fmi2_allows(built, name):
    # FMI 2.0, section 4.2.4: fmi2SetFMUstate is allowed in instantiated and initialisation
    # mode, also after fmi2Reset; Airframe, FuelSystem and Structure answered fmi2Error (an
    # AttributeError in the unit's restore). The continuation equals that of an initialised
    # instance restoring the same state.
    saving = new_instance(built(name))
    saving.initialize()
    serialised = _serialised_after(saving, 3)
    saving.free()
    expected = None
    for where in ("initialised", "instantiated", "initialisation mode", "after reset"):
        instance = new_instance(built(name))
        if where == "initialised":
            instance.initialize()
        elif where == "initialisation mode":
            instance.slave.setupExperiment(startTime=0.0)
            instance.slave.enterInitializationMode()
        elif where == "after reset":
            instance.initialize()
            run(instance, 1)
            instance.slave.reset()
        got = _restore_and_run(instance, serialised, 5, 3)
        assert error_messages(instance) == [], where
        instance.free()
        expected = expected or got
        assert got == expected, where


OTHER_SETUP = {  # a parameter each unit's physics depends on, away from its start value
    "Airframe": {"initial_altitude": 9000.0}, "FuelSystem": {"initial_fuel_mass": 20000.0},
    "Structure": {"damping_ratio": 0.02}, "FlightControl": {"target_altitude": 11100.0},
    "Turbojet": {"governor_gain": 3.5}, "Turbofan": {"governor_gain": 3.5},
    "Oscillator": {"stiffness": 30.0}, "StubEngine": {"max_static_thrust": 100000.0},
    "BaseExcitedMass": {"stiffness": 12.0, "x0": 0.1}, "Damper": {"damping": 2.0, "velocity": 1.0},
}


def test_every_unit_has_a_setup_for_the_restore_test():
    assert set(OTHER_SETUP) == set(ALL_UNITS)


@names
def test_a_state_restored_into_an_instance_set_up_otherwise_continues_as_the_saving_one(built, name):
    # the state carries the parameters and what they implied (trim, applied inputs): the
    # restoring instance must continue exactly as the saving one restoring it
    saving = new_instance(built(name))
    saving.initialize(**OTHER_SETUP[name])
    serialised = _serialised_after(saving, 5)
    expected = _restore_and_run(saving, serialised, 40, 5)
    saving.free()
    restoring = new_instance(built(name))
    restoring.initialize()
    own = run(restoring, 45)[5:]
    got = _restore_and_run(restoring, serialised, 40, 5)
    restoring.free()
    assert got == expected
    assert own != expected   # the other setup matters


def test_an_airframe_state_restored_into_a_default_airframe_flies_as_the_one_that_saved_it(built):
    # issue 17: A at 9000 m steps 5 and serialises, B (11000 m) restores it; after 250
    # steps A was at 8999.3 m and B at 9016.4 m (B kept its own trim's controls)
    a, b = new_instance(built("Airframe")), new_instance(built("Airframe"))
    a.initialize(initial_altitude=9000.0)
    b.initialize()
    serialised = _serialised_after(a, 5)
    b.slave.setFMUstate(b.slave.deSerializeFMUstate(serialised))
    h = step_size(a)
    after_a, after_b = run(a, 250, start_time=5 * h), run(b, 250, start_time=5 * h)
    assert a.get("altitude") == b.get("altitude")
    assert after_a == after_b
    assert abs(a.get("altitude")[0] - 9000.0) < 5.0
    a.free()
    b.free()


def _set_port(name, value):
    return lambda state: state["ports"].__setitem__(name, value)


@names
def test_a_state_whose_content_is_not_valid_is_refused_even_with_a_good_checksum(built, name):
    instance = new_instance(built(name))
    instance.initialize()
    serialised = _serialised_after(instance, 2)
    output = real_ports(instance, "output")[0].name
    bounded = first_bounded_input(instance)
    beyond = (float(bounded.max) + abs(float(bounded.max)) + 1.0 if bounded.max is not None
              else float(bounded.min) - abs(float(bounded.min)) - 1.0 if bounded.min is not None else math.nan)
    internal = next(iter(json.loads(serialised[STATE_HEADER.size:])["state"]["internal"]), None)
    crafted = {
        "NaN in an output": crafted_state(serialised, _set_port(output, math.nan)),
        "inf in an output": crafted_state(serialised, _set_port(output, math.inf)),
        "a string in a Real port": crafted_state(serialised, _set_port(bounded.name, "1.0")),
        "a Boolean in a Real port": crafted_state(serialised, _set_port(bounded.name, True)),
        "an input beyond its range": crafted_state(serialised, _set_port(bounded.name, beyond)),
        "a terminated phase under a step-complete header": crafted_state(
            serialised, lambda state: state.__setitem__("phase", "terminated")),
        "a stepping phase under an instantiated header": crafted_state(serialised, lambda state: None, 1),
        "a missing port": crafted_state(serialised, lambda state: state["ports"].pop(output)),
        "an unknown phase": crafted_state(serialised, lambda state: state.__setitem__("phase", "flying")),
    }
    if internal is not None:
        crafted["NaN in the unit's state"] = crafted_state(
            serialised, lambda state: state["internal"].__setitem__(internal, math.nan))
    outputs = [v.valueReference for v in real_ports(instance, "output")]
    before = instance.slave.getReal(outputs)
    for label, data in crafted.items():
        assert status_of(instance.slave.deSerializeFMUstate, data) == 3, label
        assert "the state's content is not valid" in last_error(instance), label
    # nothing was restored: the instance goes on from where it was
    assert instance.slave.getReal(outputs) == before
    assert crafted_state(serialised, lambda state: None) == serialised   # the crafting itself is exact
    again = _restore_and_run(instance, crafted_state(serialised, lambda state: None), 1, 2)
    assert all(math.isfinite(v) for v in again[0])
    instance.free()


@names
def test_the_communication_point_tolerance_is_relative_to_the_time_not_the_step(built, name):
    # FMI 2.0, section 4.2.2: a step starts at the FMU's time; 1e-9 x max(|t|, h) let
    # doStep(t = 0.5, h = 1e9) pass at FMU time 0.02
    instance = new_instance(built(name))
    instance.initialize()
    h = step_size(instance)
    run(instance, 1)
    for t, size in ((0.5, 1e9), (h + 1e-6, 1e4), (0.0, 1e12)):
        assert status_of(instance.slave.doStep, t, size) == 3, (t, size)
        assert "differs from the FMU's time" in last_error(instance), (t, size)
    # rounding of the master's clock (start + k h against a sum of steps) still passes
    instance.slave.doStep(h * (1 + 1e-12), h)
    instance.free()


def test_no_fmu_accepts_another_fmus_component_or_state(built):
    # issue 17: every aerofmu library had the same magic numbers, so the FuelSystem took a
    # Structure's state (and its time) and stepped a Structure's component. Every pair of
    # units, both loaded in this process: each library refuses the other's objects with
    # fmi2Error, naming whose they are, and neither instance changes.
    from ctypes import byref, c_size_t, create_string_buffer
    from fmpy.fmi2 import fmi2Boolean, fmi2FMUstate, fmi2Real, fmi2ValueReference

    from fmus.registry import UNITS

    instances = {name: new_instance(built(name)) for name in sorted(UNITS)}
    states, outputs = {}, {}
    for name, instance in instances.items():
        instance.initialize()
        states[name] = instance.slave.getFMUstate()
        outputs[name] = [v.valueReference for v in real_ports(instance, "output")]
    before = {name: instance.slave.getReal(outputs[name]) for name, instance in instances.items()}
    for mine, other in itertools.permutations(instances, 2):
        library, component = instances[mine].slave, instances[mine].slave.component
        foreign, theirs = instances[other].slave.component, states[other]
        vr = (fmi2ValueReference * 1)(outputs[other][0])
        value = (fmi2Real * 1)(0.0)
        size = c_size_t(0)
        serialised = create_string_buffer(bytes(instances[mine].slave.serializeFMUstate(states[mine])))
        overwritten = fmi2FMUstate(theirs.value)
        calls = {
            "fmi2SetFMUstate": lambda: library.fmi2SetFMUstate(component, theirs),
            "fmi2SerializedFMUstateSize": lambda: library.fmi2SerializedFMUstateSize(component, theirs, byref(size)),
            "fmi2SerializeFMUstate": lambda: library.fmi2SerializeFMUstate(component, theirs, serialised, 1),
            "fmi2FreeFMUstate": lambda: library.fmi2FreeFMUstate(component, byref(overwritten)),
            "fmi2GetFMUstate": lambda: library.fmi2GetFMUstate(component, byref(overwritten)),
            "fmi2DeSerializeFMUstate": lambda: library.fmi2DeSerializeFMUstate(
                component, serialised, len(serialised.raw) - 1, byref(overwritten)),
            "fmi2DoStep": lambda: library.fmi2DoStep(foreign, 0.0, 0.02, fmi2Boolean(1)),
            "fmi2GetReal": lambda: library.fmi2GetReal(foreign, vr, 1, value),
            "fmi2SetReal": lambda: library.fmi2SetReal(foreign, vr, 0, value),
            "fmi2Terminate": lambda: library.fmi2Terminate(foreign),
            "fmi2Reset": lambda: library.fmi2Reset(foreign),
            "fmi2GetFMUstate of the other's component": lambda: library.fmi2GetFMUstate(foreign, byref(overwritten)),
        }
        for label, call in calls.items():
            assert status_of(call) == 3, (mine, other, label)
            assert overwritten.value == theirs.value, (mine, other, label)
        assert "is a state of FMU" in last_error(instances[mine])
        assert "is an instance of FMU" in last_error(instances[other])
        library.fmi2FreeInstance(foreign)   # refused too: the other instance lives on
    for name, instance in instances.items():   # nothing changed: every instance steps on
        assert instance.slave.getReal(outputs[name]) == before[name], name
        instance.slave.setFMUstate(states[name])
        instance.slave.doStep(0.0, step_size(instance))
        instance.slave.freeFMUstate(states[name])
        instance.free()
