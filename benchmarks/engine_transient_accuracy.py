"""Benchmark (not a test): accuracy of the engines' stiff integration over an idle to
maximum transient, against a tight reference solution of the same equations.

For each engine at sea-level ISA static: start in the steady state at throttle 0, slam
the throttle to 1 and integrate 15 s (a) as the FMU does, with the ROS2 W-method at the
20 ms communication step (``EngineSystem.step``), and (b) with scipy ``solve_ivp``
(Radau, rtol 1e-9, atol 1e-11 on states scaled by their design values) on the same
right-hand side (engine and fuel control, ``EngineSystem._rhs``). Prints the largest
net-thrust difference over the transient relative to the final thrust beside the cap of
issue 7 (0.5 percent), and the time from idle to 95 percent thrust of both.

    python benchmarks/engine_transient_accuracy.py [--step 0.02] [--duration 15]
"""

from __future__ import annotations

import argparse

from scipy.integrate import solve_ivp

from fmus.common import isa
from fmus.engine.dynamics import EngineSystem
from fmus.engine.specification import defaults
from fmus.engine.turbofan import Turbofan
from fmus.engine.turbojet import Turbojet

CAP = 0.005


def transient(engine_class, spec, step, duration):
    params = defaults(spec)
    system = EngineSystem(engine_class(params), params)
    t, p = isa.temperature_pressure(0.0)
    system.set_inputs(p, t, 0.0, 1.0, 1.0)
    system.trim()
    final = system.outputs()[0]
    system.set_inputs(p, t, 0.0, 0.0, 1.0)
    system.trim()
    idle = system.outputs()[0]
    u0 = list(system.u)
    system.set_inputs(p, t, 0.0, 1.0, 1.0)
    n = int(round(duration / step))
    times = [step * (k + 1) for k in range(n)]
    fmu_thrust = []
    for _ in range(n):
        system.step(step)
        fmu_thrust.append(system.outputs()[0])
    # reference: the same right-hand side, lit, inputs held
    system.lit = True
    reference = solve_ivp(lambda _t, u: system._rhs(list(u)), (0.0, duration), u0, method="Radau",
                          rtol=1e-9, atol=1e-11, t_eval=times, dense_output=False)
    ref_thrust = []
    for column in reference.y.T:
        system.u = [float(v) for v in column]
        ref_thrust.append(system.outputs()[0])
    error = max(abs(a - b) for a, b in zip(fmu_thrust, ref_thrust)) / final

    def t95(series):
        target = idle + 0.95 * (final - idle)
        return next((tk for tk, f in zip(times, series) if f >= target), float("nan"))

    return error, t95(fmu_thrust), t95(ref_thrust), reference.nfev, idle, final


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step", type=float, default=0.02)
    parser.add_argument("--duration", type=float, default=15.0)
    args = parser.parse_args()
    status = 0
    print(f"idle -> maximum at sea-level ISA static, {args.duration:.0f} s, communication step "
          f"{args.step * 1000:.0f} ms; reference Radau rtol 1e-9")
    print(f"{'engine':<10}{'max |dF|/F_max':>16}{'cap':>8}{'t95 ROS2':>10}{'t95 ref':>9}"
          f"{'idle N':>10}{'max N':>10}")
    for engine_class, spec in ((Turbojet, "turbojet.toml"), (Turbofan, "turbofan.toml")):
        error, t_fmu, t_ref, _, idle, final = transient(engine_class, spec, args.step, args.duration)
        verdict = "ok" if error <= CAP else "ABOVE the cap"
        status |= error > CAP
        print(f"{engine_class.__name__:<10}{100 * error:>15.4f}%{100 * CAP:>7.1f}%{t_fmu:>9.2f}s"
              f"{t_ref:>8.2f}s{idle:>10.0f}{final:>10.0f}  {verdict}")
    return int(status)


if __name__ == "__main__":
    raise SystemExit(main())
