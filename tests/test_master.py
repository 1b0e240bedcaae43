"""The master against closed-form solutions and its behaviour with bad systems.

The reference system is the split two-mass oscillator: mass 1 on a spring k1 to the wall
(Oscillator FMU), mass 2 coupled to it by a spring kc (BaseExcitedMass FMU, whose force on
mass 1 depends directly on mass 1's displacement). Closed form: x(t) = expm(A t) x(0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from orchestrator.coupling_error import CouplingError
from orchestrator.graph import algebraic_loops, gauss_seidel_order
from orchestrator.master import Master, MasterOptions, pi_step_factor, rejection_factor
from orchestrator.system import Component, Connection, System, SystemDefinitionError

K1 = KC = 10.0
T_END = 2.0


def two_mass(built, divisor=1) -> System:
    system = System("two_mass")
    system.components["m1"] = Component("m1", built("Oscillator"), parameters={"stiffness": K1, "x0": 1.0})
    system.components["m2"] = Component("m2", built("BaseExcitedMass"), parameters={"stiffness": KC},
                                        step_divisor=divisor)
    system.connections = [Connection("m1", "x", "m2", "base_x"), Connection("m1", "v", "m2", "base_v"),
                          Connection("m2", "base_force", "m1", "force")]
    return system


def exact(t: float) -> np.ndarray:
    stiffness = np.array([[K1 + KC, -KC], [-KC, KC]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, np.zeros((2, 2))]])
    return scipy.linalg.expm(a * t) @ np.array([1.0, 0.0, 0.0, 0.0])


def run_error(built, step, divisor=1, **options) -> tuple[float, dict]:
    master = Master(two_mass(built, divisor), MasterOptions(step_size=step, **options))
    try:
        master.initialize()
        while T_END - master.time > 1e-9:
            master.step(min(master.step_size, T_END - master.time))
        reference = exact(master.time)
        error = max(abs(master.value("m1.x") - reference[0]), abs(master.value("m2.x") - reference[1]))
        return error, master.report()
    finally:
        master.close()


@pytest.mark.parametrize("algorithm, extrapolation, order", [
    ("jacobi", 0, 1), ("gauss-seidel", 0, 1), ("jacobi", 1, 2), ("gauss-seidel", 1, 2),
    ("iterative", 0, 2),
])
def test_convergence_order_of_each_scheme(built, algorithm, extrapolation, order):
    coarse, _ = run_error(built, 0.02, algorithm=algorithm, extrapolation=extrapolation)
    fine, report = run_error(built, 0.01, algorithm=algorithm, extrapolation=extrapolation)
    observed = math.log2(coarse / fine)
    # held inputs are first order, extrapolated and trapezoidal-iterated ones second order
    assert observed == pytest.approx(order, abs=0.25)
    assert fine < (0.04 if order == 1 else 2e-3)
    assert report["coupling_error"]["steps"] == 200


def test_iterative_coupling_converges_by_fixed_point_and_by_newton(built):
    relaxed, relaxed_report = run_error(built, 0.01, algorithm="iterative", relaxation=0.9)
    newton, newton_report = run_error(built, 0.01, algorithm="iterative", newton=True)
    assert relaxed == pytest.approx(newton, rel=1e-4)  # the same fixed point
    assert relaxed_report["unconverged_steps"] == newton_report["unconverged_steps"] == 0
    # the coupled step of two linear FMUs is affine in the end-of-step inputs, so Newton
    # on r(u) = step(u) - u with the Jacobian J - I converges in one update: every macro
    # step takes exactly two trials (the first, then the converged one). With J (no - I),
    # or relaxation, it takes more (fixed point at 0.9: about 9 per step)
    assert newton_report["iterations"] == 2 * 200
    assert relaxed_report["iterations"] > 4 * 200


def test_pi_controller_and_rejection_factor_by_hand():
    # Hairer & Wanner IV.2: 0.9 e^(-0.7/k) e_prev^(0.4/k), limited to [0.2, 5]
    assert pi_step_factor(0.5, 0.8, 1) == pytest.approx(0.9 * 2 ** 0.7 * 0.8 ** 0.4, rel=1e-15)
    assert pi_step_factor(0.5, 0.8, 2) == pytest.approx(0.9 * 2 ** 0.35 * 0.8 ** 0.2, rel=1e-15)
    assert pi_step_factor(1e-8, 1.0, 1) == 5.0 and pi_step_factor(100.0, 1e-3, 1) == 0.2
    assert pi_step_factor(1.0, 1.0, 2) == pytest.approx(0.9, rel=1e-15)
    # rejection: 0.9 e^(-1/k), at least 0.2
    assert rejection_factor(4.0, 2) == pytest.approx(0.45, rel=1e-15)
    assert rejection_factor(2.0, 1) == pytest.approx(0.45, rel=1e-15)
    assert rejection_factor(1e3, 1) == 0.2


def test_ten_steps_of_a_hundredth_end_at_exactly_a_tenth(built):
    assert sum([0.01] * 10) != 0.1   # the naive sum would not (0.09999999999999999)
    master = Master(two_mass(built), MasterOptions(step_size=0.01))
    try:
        master.initialize()
        for _ in range(10):
            master.step()
        assert master.time == 0.1
        for _ in range(90):
            master.step()
        assert master.time == 1.0
    finally:
        master.close()


def test_coupling_error_scale_does_not_vanish_at_a_zero_crossing():
    """The error is scaled by atol + rtol max|y| so far, not by the current |y|."""
    estimate = CouplingError(["a.y -> b.u"], atol=1e-6, rtol=1e-3)
    estimate.start(np.array([3.0]))
    estimate.record(np.array([3.0]), np.array([1.0]))        # used 3, mean 2: error 1
    # across zero: sources 1 -> -1 (mean 0), input held at 1: error 1, scale 1e-6 + 3e-3
    assert estimate.scaled(np.array([1.0]), np.array([1.0]), np.array([-1.0])) == \
        pytest.approx(1.0 / (1e-6 + 3e-3), rel=1e-12)
    estimate.record(np.array([1.0]), np.array([-1.0]))
    summary = estimate.summary()
    assert summary["max_scaled"] == pytest.approx(1.0 / (1e-6 + 3e-3), rel=1e-12)
    assert summary["per_connection"]["a.y -> b.u"]["max"] == pytest.approx(1.0)
    assert summary["per_connection"]["a.y -> b.u"]["magnitude"] == 3.0
    # a declared nominal is the least magnitude from the start
    nominal = CouplingError(["c"], atol=0.0, rtol=0.1, nominal=np.array([10.0]))
    nominal.start(np.array([0.0]))
    assert nominal.scaled(np.array([0.5]), np.array([0.0]), np.array([0.0])) == pytest.approx(0.5)


@pytest.mark.parametrize("extrapolation, rtol, most_steps, largest_error", [
    # measured before the change (scale atol + rtol |y|): 6277 steps for 2.7e-3 (held)
    # and 1066 steps for 2.8e-5 (extrapolated), smallest step 1e-5 and 2e-4 s
    (0, 5e-3, 2000, 2.7e-3),          # 1883 steps now: a third
    (1, 1e-4, 800, 2.8e-5),           # 789 steps, error 2.8e-6
])
def test_adaptive_runs_take_far_fewer_steps_at_the_same_accuracy(built, extrapolation, rtol,
                                                                 most_steps, largest_error):
    error, report = run_error(built, 0.01, adaptive=True, extrapolation=extrapolation, rtol=rtol,
                              atol=1e-4 if extrapolation == 0 else 1e-6)
    assert error < largest_error                      # against the closed form
    assert report["accepted_steps"] < most_steps
    assert report["coupling_error"]["max_scaled"] < 1.0 or report["smallest_step"] <= 1e-5


def test_adaptive_steps_follow_the_tolerance(built):
    loose, loose_report = run_error(built, 0.01, adaptive=True, extrapolation=1, rtol=1e-2, atol=1e-4)
    tight, tight_report = run_error(built, 0.01, adaptive=True, extrapolation=1, rtol=1e-4, atol=1e-6)
    assert tight < loose / 5
    assert tight_report["accepted_steps"] > 2 * loose_report["accepted_steps"]
    assert tight_report["smallest_step"] < tight_report["largest_step"]
    assert tight_report["coupling_error"]["max_scaled"] <= 1.0 + 1e-9 or tight_report["rejected_steps"] > 0


@pytest.mark.parametrize("extrapolation", [0, 1])
def test_multirate_component_takes_substeps_with_held_or_extrapolated_inputs(built, extrapolation):
    """m1 drives m2's base; m2 steps 4 times per macro step. Replayed by hand, bit for bit."""
    from helpers import new_instance

    system = two_mass(built, divisor=4)
    system.connections = system.connections[:2]  # no force back: m1 is a free oscillator
    H, steps, d = 0.02, 10, 4
    master = Master(system, MasterOptions(algorithm="jacobi", step_size=H, extrapolation=extrapolation))
    master.initialize()
    for _ in range(steps):
        master.step()
    got = master.value("m2.x")
    report, labels = master.report(), master.labels
    master.close()

    m1, m2 = new_instance(built("Oscillator")), new_instance(built("BaseExcitedMass"))
    m1.initialize(stiffness=K1, x0=1.0)
    m2.initialize(stiffness=KC)
    history = [m1.get("x", "v")]
    for k in range(steps):
        now = np.array(history[-1])
        slope = (now - np.array(history[-2])) / H if len(history) > 1 else np.zeros(2)
        for j in range(d):
            tau = (j + 0.5) * H / d  # middle of the sub-step, from the macro step's start
            base = now + tau * slope if extrapolation else now
            m2.set(base_x=float(base[0]), base_v=float(base[1]))
            m2.slave.doStep(k * H + j * H / d, H / d)
        m1.slave.doStep(k * H, H)
        history.append(m1.get("x", "v"))
    expected = m2.get("x")[0]
    m1.free()
    m2.free()
    assert got == expected
    # the coupling error uses the mean of the 4 sub-step inputs against the trapezoid of
    # the source over the macro step: replayed from the same history
    worst = [0.0, 0.0]
    for k in range(steps):
        now, end = np.array(history[k]), np.array(history[k + 1])
        slope = (now - np.array(history[k - 1])) / H if k > 0 else np.zeros(2)
        inputs = [now + (j + 0.5) * H / d * slope if extrapolation else now for j in range(d)]
        error = np.abs(np.mean(inputs, axis=0) - 0.5 * (now + end))
        worst = np.maximum(worst, error)
    reported = report["coupling_error"]["per_connection"]
    assert [reported[label]["max"] for label in labels] == pytest.approx(worst, rel=1e-12)


def test_gauss_seidel_order_follows_the_data_flow():
    system = System("chain")
    for name in ("c", "b", "a"):
        system.components[name] = Component(name, "unused.fmu")
    system.connections = [Connection("a", "y", "b", "u"), Connection("b", "y", "c", "u")]
    assert gauss_seidel_order(system) == ["a", "b", "c"]
    system.connections.append(Connection("c", "y", "a", "u"))
    # a feedback loop: it is entered at the first declared member, then follows the data
    assert gauss_seidel_order(system) == ["c", "a", "b"]


def test_algebraic_loops_are_found_from_feedthrough_and_iterated(built):
    system = System("loop")
    for name in ("p", "q"):
        system.components[name] = Component(name, built("BaseExcitedMass"),
                                             parameters={"stiffness": 0.5, "x0": 1.0 if name == "p" else 3.0})
    system.connections = [Connection("p", "base_force", "q", "base_x"),
                          Connection("q", "base_force", "p", "base_x")]
    feedthrough = {"p": {"base_force": {"base_x", "base_v"}}, "q": {"base_force": {"base_x", "base_v"}}}
    assert algebraic_loops(system, feedthrough) == [["p.base_force", "p.base_x", "q.base_force", "q.base_x"]]
    master = Master(system, MasterOptions(step_size=0.01))
    try:
        master.initialize()
        assert master.report()["algebraic_loops"]
        # consistent point of F_p = k (x_p - F_q), F_q = k (x_q - F_p) with k = 0.5
        k, xp, xq = 0.5, 1.0, 3.0
        fp = (k * xp - k * k * xq) / (1 - k * k)
        assert master.value("p.base_force") == pytest.approx(fp, rel=1e-8)
        assert master.value("q.base_force") == pytest.approx(k * (xq - fp), rel=1e-8)
    finally:
        master.close()


def test_bad_systems_are_refused_before_any_fmu_is_instantiated(built, tmp_path):
    system = two_mass(built)
    system.connections.append(Connection("m1", "v", "m1", "force"))
    with pytest.raises(SystemDefinitionError, match="end of two connections"):
        Master(system)
    system = two_mass(built)
    system.components["m2"].source = tmp_path / "missing.fmu"
    with pytest.raises(SystemDefinitionError, match="m2: .*missing.fmu"):
        Master(system)
    with pytest.raises(SystemDefinitionError, match="algorithm 'leapfrog'"):
        Master(two_mass(built), MasterOptions(algorithm="leapfrog"))
    with pytest.raises(SystemDefinitionError, match="x is not an input of m2"):
        bad = two_mass(built)
        bad.connections[0] = Connection("m1", "x", "m2", "x")
        Master(bad)


def test_mismatched_connector_types_are_refused_before_instantiation(built):
    from orchestrator.system import Connector

    system = two_mass(built)   # a Real input fed by a (declared) Integer output
    system.components["m1"].connectors["x"] = Connector("x", "output", "Integer")
    system.components["m2"].connectors["base_x"] = Connector("base_x", "input", "Real")
    with pytest.raises(SystemDefinitionError, match="type mismatch, Integer output connected to Real input"):
        Master(system)
