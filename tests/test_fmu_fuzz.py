"""Every FMU driven with random values, step sizes and call orders through fmpy.

Each call's status is checked against a model of what FMI 2.0 requires, written here from
the standard (section 4.2.4: which calls each state allows, what may be set in which
state; section 2.1.7: variables' bounds) and the modelDescription alone: a call the state
does not allow, a bad value, an unknown reference or bad doStep arguments (also a wrong
communication point with a huge step), another FMU's component or state, or a serialised
state whose content is not valid under a good checksum must answer fmi2Error and change
nothing; a saved state restores in every state but fatal (also before initialisation); an
allowed doStep may answer OK (then every output is finite), discard or error (a failed
unit), never fatal. Bounded: a few dozen sequences per FMU, a few seconds each.
"""

from __future__ import annotations

import itertools
import math
from ctypes import byref
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Boolean, fmi2FMUstate
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ALL_UNITS
from helpers import crafted_state, step_size
from orchestrator.archive import extract
from orchestrator.fmu import FmuInstance

OK, DISCARD, ERROR = 0, 2, 3
READABLE = {"initialization", "step complete", "step failed", "terminated", "error"}
SETTABLE = {"instantiated", "initialization", "step complete"}
NOT_FATAL = READABLE | {"instantiated"}
ALLOWED = {  # FMI 2.0, section 4.2.4, co-simulation (no asynchronous steps)
    "setup": {"instantiated"}, "enter": {"instantiated"}, "exit": {"initialization"},
    "terminate": {"step complete", "step failed"}, "reset": NOT_FATAL, "get": READABLE,
    "set": SETTABLE, "step": {"step complete"}, "save": NOT_FATAL, "restore": NOT_FATAL,
    "crafted": NOT_FATAL, "foreign": NOT_FATAL,
}


def may_set(variable, state: str) -> bool:
    """FMI 2.0, section 4.2.4: which variables fmi2SetXXX may set in which state."""
    if variable.variability == "constant":
        return False
    if variable.causality == "input":
        return state in SETTABLE
    if state == "instantiated":
        return variable.initial in ("exact", "approx")
    if state == "initialization":
        return variable.initial == "exact"
    if state == "step complete":
        return variable.causality == "parameter" and variable.variability == "tunable"
    return False


def within_bounds(variable, value: float) -> bool:
    low = float(variable.min) if variable.min is not None else -math.inf
    high = float(variable.max) if variable.max is not None else math.inf
    return math.isfinite(value) and low <= value <= high


class Model:
    """What the FMU must answer, tracked from the calls and their outcomes."""

    def __init__(self):
        self.state, self.time, self.experiment, self.saved = "instantiated", 0.0, False, None


def status_of(call, *args) -> int:
    try:
        call(*args)
        return OK
    except FMICallException as failure:
        return failure.status


_names = itertools.count()


@pytest.fixture(scope="module")
def unzipped(built, tmp_path_factory):
    """name -> the FMU extracted once (each example makes a new instance from it)."""
    cache: dict[str, Path] = {}

    def get(name: str) -> Path:
        if name not in cache:
            cache[name] = extract(built(name), tmp_path_factory.mktemp(name))
        return cache[name]

    return get


@pytest.fixture(scope="module")
def other_fmu(built, tmp_path_factory):
    """An initialised instance of another FMU and a state of it, both in this process."""
    made = {}

    def get(name: str):
        other = "StubEngine" if name == "Oscillator" else "Oscillator"
        if other not in made:
            instance = FmuInstance(built(other), f"other{next(_names)}",
                                   unzip_dir=extract(built(other), tmp_path_factory.mktemp(other)))
            instance.initialize()
            made[other] = (instance, instance.slave.getFMUstate())
        return made[other]

    yield get
    for instance, state in made.values():
        instance.slave.freeFMUstate(state)
        instance.free()


huge = st.sampled_from([1e308, -1e308, 1e300, -1e300, 1e30, -1e30, 5e-324])
non_finite = st.sampled_from([math.nan, math.inf, -math.inf])


def operations(instance):
    variables = instance.model_description.modelVariables
    h = step_size(instance)
    references = st.one_of(st.sampled_from([v.valueReference for v in variables]),
                           st.just(len(variables) + 3), st.just(2 ** 31 - 1))

    def near_start(vr):
        start = float(variables[vr].start) if vr < len(variables) and variables[vr].start is not None \
            and variables[vr].type == "Real" else 0.0
        return st.floats(start - 0.1 * (abs(start) + 1), start + 0.1 * (abs(start) + 1))

    set_value = references.flatmap(lambda vr: st.tuples(
        st.just("set"), st.just(vr), st.one_of(near_start(vr), huge, non_finite, st.floats())))
    step = st.tuples(st.just("step"),
                     st.sampled_from([0.0, 0.0, 0.0, 0.0, h, -h, math.nan]),   # offset from the FMU's time
                     st.sampled_from([h, h, h, h / 3, 0.0, -h, math.nan, math.inf, 1.0e6, 1.0e9]))
    simple = st.sampled_from([("setup",), ("enter",), ("exit",), ("terminate",), ("reset",),
                              ("save",), ("restore",)])
    hostile = st.sampled_from([("crafted",), ("foreign",)])
    get = st.tuples(st.just("get"), references)
    weighted = st.one_of(step, step, set_value, set_value, get, simple, hostile)
    # most sequences start by initialising; some stay in instantiated or initialisation mode
    life_cycle = [("setup",), ("enter",), ("exit",)]
    start = st.sampled_from([0, 1, 2, 3, 3, 3, 3, 3]).map(lambda k: life_cycle[:k])
    return st.tuples(start, st.lists(weighted, min_size=5, max_size=30)).map(lambda p: p[0] + p[1])


def apply(instance, model: Model, operation, other=None) -> None:
    """Make one call; assert its status is what FMI 2.0 requires; advance the model.
    ``other``: (instance, state) of another FMU loaded in this process."""
    slave = instance.slave
    kind = operation[0]
    variables = instance.model_description.modelVariables
    allowed = model.state in ALLOWED[kind]
    if kind == "set":
        _, vr, value = operation
        known = vr < len(variables)
        expected = OK if (allowed and known and variables[vr].type == "Real" and
                          may_set(variables[vr], model.state) and within_bounds(variables[vr], value)) else ERROR
        # (that a refused value is not stored: test_fmu_compliance)
        assert status_of(slave.setReal, [vr], [value]) == expected, (operation, model.state)
        return
    if kind == "get":
        vr = operation[1]
        expected = OK if allowed and vr < len(variables) and variables[vr].type == "Real" else ERROR
        status = status_of(slave.getReal, [vr])
        if expected == OK and model.state in ("initialization", "step complete"):
            # outputs are computed from the values set so far (in step complete: those that
            # depend on inputs), which may be no valid condition: an error then (the unit
            # then refuses to step, which the model accepts as a failed step)
            assert status in (OK, ERROR), (operation, model.state)
        else:
            assert status == expected, (operation, model.state)
        return
    if kind == "step":
        _, offset, h = operation
        t = model.time + offset
        valid = allowed and math.isfinite(t) and math.isfinite(h) and h > 0 and offset == 0.0
        status = status_of(slave.doStep, t, h)
        if not valid:
            assert status == ERROR, (operation, model.state)
            return
        assert status in (OK, DISCARD, ERROR), operation
        if status == OK:
            model.time = t + h
            outputs = [v.valueReference for v in variables if v.causality == "output" and v.type == "Real"]
            assert all(math.isfinite(v) for v in slave.getReal(outputs)), "OK with outputs not finite"
        else:
            model.state = "step failed" if status == DISCARD else "error"
        return
    if kind == "foreign":   # refused in every state, changing nothing on either side
        foreign, state = other
        overwritten = fmi2FMUstate(state.value)
        assert status_of(slave.fmi2SetFMUstate, slave.component, state) == ERROR
        assert status_of(slave.fmi2FreeFMUstate, slave.component, byref(overwritten)) == ERROR
        assert status_of(slave.fmi2DoStep, foreign.slave.component, 0.0, 1.0, fmi2Boolean(1)) == ERROR
        assert overwritten.value == state.value
        return
    if kind == "crafted":
        if allowed and model.saved is not None:
            # the first port holds a list (no port's type), under a recomputed checksum
            bad = crafted_state(bytes(slave.serializeFMUstate(model.saved[0])),
                                lambda state: state["ports"].__setitem__(next(iter(state["ports"])), [0]))
            assert status_of(slave.deSerializeFMUstate, bad) == ERROR
        return
    if not allowed:
        if kind == "save":
            with pytest.raises(FMICallException):
                slave.getFMUstate()
        elif kind == "restore":
            if model.saved is not None:
                assert status_of(slave.setFMUstate, model.saved[0]) == ERROR
        else:
            call = {"setup": lambda: slave.setupExperiment(startTime=0.0), "enter": slave.enterInitializationMode,
                    "exit": slave.exitInitializationMode, "terminate": slave.terminate, "reset": slave.reset}[kind]
            assert status_of(call) == ERROR, (operation, model.state)
        return
    if kind == "setup":
        expected = ERROR if model.experiment else OK
        assert status_of(slave.setupExperiment, None, 0.0) == expected
        model.experiment, model.time = True, 0.0
    elif kind == "enter":
        assert status_of(slave.enterInitializationMode) == OK
        model.state = "initialization"
    elif kind == "exit":
        status = status_of(slave.exitInitializationMode)
        assert status in (OK, ERROR)   # the unit's setup may refuse random parameter values
        model.state = "step complete" if status == OK else "error"
    elif kind == "terminate":
        assert status_of(slave.terminate) == OK
        model.state = "terminated"
    elif kind == "reset":
        assert status_of(slave.reset) == OK
        model.state, model.time, model.experiment = "instantiated", 0.0, False
    elif kind == "save":
        if model.saved is not None:
            slave.freeFMUstate(model.saved[0])
        state = slave.getFMUstate()
        # a state survives serialisation (also in state error: the master may restore it)
        state = slave.deSerializeFMUstate(slave.serializeFMUstate(state))
        model.saved = (state, model.state, model.time, model.experiment)
    elif kind == "restore" and model.saved is not None:
        # in every state but fatal, also before initialisation (FMI 2.0, section 4.2.4)
        assert status_of(slave.setFMUstate, model.saved[0]) == OK, model.state
        _, model.state, model.time, model.experiment = model.saved


@pytest.mark.parametrize("name", sorted(ALL_UNITS))
def test_random_call_sequences_get_the_statuses_fmi2_requires(built, unzipped, other_fmu, name):
    def fresh():
        return FmuInstance(built(name), f"fuzz{next(_names)}", unzip_dir=unzipped(name))

    @settings(max_examples=30, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def run(data):
        instance = fresh()
        model = Model()
        try:
            for operation in data.draw(operations(instance)):
                apply(instance, model, operation, other_fmu(name))
        finally:
            instance.free()

    run()
