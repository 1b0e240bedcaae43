"""The benchmarks' shared timing: one clock, one loop, and the bare pythonfmu step.

Every benchmark that relates a figure to the FMI call floor measures that floor the same
way, in the same process and minutes as the figure: a bare pythonfmu slave
(``units/bare_passthrough.py``) driven through fmpy's FMU2Slave with setReal(10) + doStep +
getReal(10), CPU time (``time.process_time``: what the run costs when other jobs share the
cores), the median of alternating rounds.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
CLOCK = time.process_time
_taken: dict[int, int] = {}   # steps taken per slave: the FMU's time goes on across rounds


def step_loop_us(instance, calls: int) -> float:
    """CPU us per setReal(10) + doStep(0.01) + getReal(10) of a ten-in, ten-out FMU
    (variables ``u0..u9``, ``y0..y9``), ``calls`` times."""
    slave = instance.slave
    inputs = instance.vr(*(f"u{i}" for i in range(10)))
    outputs = instance.vr(*(f"y{i}" for i in range(10)))
    values = [float(i) for i in range(10)]
    first = _taken.get(id(instance), 0)
    start = CLOCK()
    for k in range(first, first + calls):
        slave.setReal(inputs, values)
        slave.doStep(k * 0.01, 0.01)
        slave.getReal(outputs)
    _taken[id(instance)] = first + calls
    return (CLOCK() - start) / calls * 1e6


def bare_fmu(folder: str | Path) -> Path:
    """The bare pythonfmu pass-through FMU, built into ``folder``."""
    from pythonfmu.builder import FmuBuilder
    return Path(FmuBuilder.build_FMU(HERE / "units" / "bare_passthrough.py", dest=folder))


class BareStep:
    """The bare pythonfmu step, instantiated once; :meth:`measure` times a round."""

    def __init__(self, folder: str | Path):
        from orchestrator.fmu import FmuInstance
        self.instance = FmuInstance(bare_fmu(folder), "bare")
        self.instance.initialize()
        step_loop_us(self.instance, 1000)   # warm-up

    def measure(self, calls: int = 20000, rounds: int = 5) -> float:
        return statistics.median(step_loop_us(self.instance, calls) for _ in range(rounds))

    def close(self) -> None:
        self.instance.slave.terminate()
        self.instance.free()
