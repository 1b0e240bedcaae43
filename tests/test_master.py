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


def two_mass(built, divisor=1, multiple=1) -> System:
    system = System("two_mass")
    system.components["m1"] = Component("m1", built("Oscillator"), parameters={"stiffness": K1, "x0": 1.0},
                                        step_multiple=multiple)
    system.components["m2"] = Component("m2", built("BaseExcitedMass"), parameters={"stiffness": KC},
                                        step_divisor=divisor)
    system.connections = [Connection("m1", "x", "m2", "base_x"), Connection("m1", "v", "m2", "base_v"),
                          Connection("m2", "base_force", "m1", "force")]
    return system


def exact(t: float) -> np.ndarray:
    stiffness = np.array([[K1 + KC, -KC], [-KC, KC]])
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-stiffness, np.zeros((2, 2))]])
    return scipy.linalg.expm(a * t) @ np.array([1.0, 0.0, 0.0, 0.0])


def run_error(built, step, divisor=1, multiple=1, **options) -> tuple[float, dict]:
    master = Master(two_mass(built, divisor, multiple), MasterOptions(step_size=step, **options))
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
    # plain fixed-point iteration starts from the end-of-step inputs extrapolated from the
    # last two steps, an O(H^2) error (measured: 1177 iterations, 5.9 per step); from the
    # held inputs, an O(H) error, it needs more
    _, plain_report = run_error(built, 0.01, algorithm="iterative")
    assert plain_report["iterations"] <= 1200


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
    if extrapolation == 0:
        # held inputs from a source at rest (v = 0) have a relative error of 1/2 in the
        # first step: it shrinks to the default smallest step, step_size / 1000, after the
        # rejections 0.2^k needs to get there from 0.01 (5); the run then grows away from it
        assert report["smallest_step"] == 0.01 / 1000.0 and report["rejected_steps"] == 5
    assert report["coupling_error"]["max_scaled"] < 1.0 or report["smallest_step"] <= 1e-5


def test_adaptive_steps_follow_the_tolerance(built):
    loose, loose_report = run_error(built, 0.01, adaptive=True, extrapolation=1, rtol=1e-2, atol=1e-4)
    tight, tight_report = run_error(built, 0.01, adaptive=True, extrapolation=1, rtol=1e-4, atol=1e-6)
    assert tight < loose / 5
    assert tight_report["accepted_steps"] > 2 * loose_report["accepted_steps"]
    assert tight_report["smallest_step"] < tight_report["largest_step"]
    assert tight_report["coupling_error"]["max_scaled"] <= 1.0 + 1e-9 or tight_report["rejected_steps"] > 0


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
@pytest.mark.parametrize("divisor", [1, 4])
@pytest.mark.parametrize("extrapolation", [0, 1])
def test_multirate_component_takes_substeps_with_held_or_extrapolated_inputs(built, extrapolation,
                                                                              divisor, algorithm):
    """m1 drives m2's base; m2 steps ``divisor`` times per macro step. Replayed by hand, bit
    for bit: Jacobi gives m2 m1's values at the step's start (held, or extrapolated from the
    last two points to each sub-step's middle); Gauss-Seidel steps m1 first and gives m2 its
    end-of-step values (held) or the interpolation between start and end."""
    from helpers import new_instance

    system = two_mass(built, divisor=divisor)
    system.connections = system.connections[:2]  # no force back: m1 is a free oscillator
    H, steps, d = 0.02, 10, divisor
    master = Master(system, MasterOptions(algorithm=algorithm, step_size=H, extrapolation=extrapolation))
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
    used = []
    for k in range(steps):
        now = np.array(history[-1])
        slope = (now - np.array(history[-2])) / H if len(history) > 1 else np.zeros(2)
        m1.slave.doStep(k * H, H)
        end = np.array(m1.get("x", "v"))
        history.append(end)
        inputs = []
        for j in range(d):
            tau = (j + 0.5) * H / d  # middle of the sub-step, from the macro step's start
            if algorithm == "jacobi":
                base = now + tau * slope if extrapolation else now
            else:
                base = now + tau / H * (end - now) if extrapolation else end
            inputs.append(base)
            m2.set(base_x=float(base[0]), base_v=float(base[1]))
            m2.slave.doStep(k * H + j * H / d, H / d)
        used.append(np.mean(inputs, axis=0))
    expected = m2.get("x")[0]
    m1.free()
    m2.free()
    assert got == expected
    # the coupling error: the mean of the sub-step inputs against the trapezoid of the
    # source over the macro step
    worst = np.max([np.abs(u - 0.5 * (np.array(history[k]) + np.array(history[k + 1])))
                    for k, u in enumerate(used)], axis=0)
    reported = report["coupling_error"]["per_connection"]
    assert [reported[label]["max"] for label in labels] == pytest.approx(worst, rel=1e-12)


@pytest.mark.parametrize("extrapolation", [0, 1])
def test_a_step_multiple_component_steps_every_m_macro_steps_and_hands_on_its_line(built, extrapolation):
    """m1 (step_multiple 3) drives m2's base, Gauss-Seidel. Replayed by hand, bit for bit:
    m1 steps 3 H at every third macro step; in each macro step m2 is handed the straight
    line between m1's values at the ends of m1's step, at the step's end (held) or middle
    (extrapolated: the interpolation between the values at both ends of the macro step)."""
    from helpers import new_instance

    system = two_mass(built, multiple=3)
    system.connections = system.connections[:2]  # no force back: m1 is a free oscillator
    H, steps, m = 0.02, 10, 3
    master = Master(system, MasterOptions(algorithm="gauss-seidel", step_size=H, extrapolation=extrapolation))
    master.initialize()
    seen = []
    for _ in range(steps):
        master.step()
        seen.append(master.value("m1.x"))
    got = master.value("m2.x")
    master.close()

    m1, m2 = new_instance(built("Oscillator")), new_instance(built("BaseExcitedMass"))
    m1.initialize(stiffness=K1, x0=1.0)
    m2.initialize(stiffness=KC)
    line_x = []
    start = np.array(m1.get("x", "v"))
    for k in range(steps):
        if k % m == 0:
            m1.slave.doStep(k * H, m * H)
            first, last = start, np.array(m1.get("x", "v"))
        j = k % m + 1
        end = last if j == m else first + (j / m) * (last - first)
        base = start + 0.5 * (end - start) if extrapolation else end
        m2.set(base_x=float(base[0]), base_v=float(base[1]))
        m2.slave.doStep(k * H, H)
        line_x.append(end[0])
        start = end
    expected = m2.get("x")[0]
    m1.free()
    m2.free()
    assert seen == line_x
    assert got == expected


def test_a_step_multiple_component_keeps_the_coupling_second_order(built):
    """The full two-mass system with m1 at twice the macro step against the closed form:
    extrapolated inputs keep the coupling second order (the error falls by four when H
    halves), and within a small factor of the single-rate run at the same macro step."""
    options = dict(algorithm="gauss-seidel", extrapolation=1)
    coarse, _ = run_error(built, 0.02, multiple=2, **options)
    fine, _ = run_error(built, 0.01, multiple=2, **options)
    single, _ = run_error(built, 0.01, **options)
    assert math.log2(coarse / fine) == pytest.approx(2.0, abs=0.3)
    assert fine < 4 * single


def test_multirate_off_steps_every_component_at_the_macro_step(built):
    """MasterOptions(multirate=False): a step_multiple is ignored, bit for bit the run of
    the same system without it."""
    values = []
    for multiple, multirate in ((4, False), (1, True), (4, True)):
        master = Master(two_mass(built, multiple=multiple),
                        MasterOptions(step_size=0.01, extrapolation=1, multirate=multirate))
        master.initialize()
        for _ in range(20):
            master.step()
        values.append((master.value("m1.x"), master.value("m2.x")))
        master.close()
    assert values[0] == values[1]
    assert values[2] != values[1]


@pytest.mark.parametrize("options, message", [
    (dict(adaptive=True), "a step_multiple needs a fixed macro step"),
    (dict(algorithm="iterative"), "a step_multiple needs a fixed macro step"),
])
def test_a_step_multiple_is_refused_where_the_master_cannot_apply_it(built, options, message):
    with pytest.raises(SystemDefinitionError, match=message):
        Master(two_mass(built, multiple=2), MasterOptions(step_size=0.01, **options))
    Master(two_mass(built, multiple=2), MasterOptions(step_size=0.01, multirate=False, **options)).close()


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


def test_iterative_coupling_with_a_multirate_component_is_second_order(built):
    # m2 takes 2 sub-steps per macro step, its inputs following the trapezoid of the
    # iterated end values at each sub-step's middle
    coarse, _ = run_error(built, 0.02, divisor=2, algorithm="iterative")
    fine, report = run_error(built, 0.01, divisor=2, algorithm="iterative")
    assert math.log2(coarse / fine) == pytest.approx(2.0, abs=0.25)
    assert fine < 7e-4                                   # measured 6.2e-4 (6.8e-4 single rate)
    # the inputs used (mean over the sub-steps) are the trapezoidal mean of the converged
    # sources: the estimate is at the iteration tolerance, not at the coupling error
    for connection in report["coupling_error"]["per_connection"].values():
        assert connection["max"] < 1e-8


def test_an_iteration_cut_short_is_counted_unconverged(built):
    _, report = run_error(built, 0.01, algorithm="iterative", max_iterations=1)
    assert report["unconverged_steps"] == 200 and report["iterations"] == 200


def test_coupling_error_statistics_by_hand_across_blocks():
    # three steps of two connections, flushed in blocks of two: max, RMS, magnitude, steps
    estimate = CouplingError(["a", "b"], atol=1e-3, rtol=0.1, block=2)
    estimate.start(np.array([1.0, -2.0]))
    sources = [np.array([3.0, 0.0]), np.array([-1.0, 4.0]), np.array([0.0, 1.0])]
    used = [np.array([1.5, -1.0]), np.array([1.0, 3.0]), np.array([-1.0, 2.0])]
    for u, g in zip(used, sources):
        estimate.record(u, g)
    # means of the sources (2, -1), (1, 2), (-0.5, 2.5): errors |used - mean| are
    # (0.5, 0), (0, 1), (0.5, 0.5); magnitudes so far 3 and 4 from the second step on
    summary = estimate.summary()
    assert summary["steps"] == 3
    a, b = summary["per_connection"]["a"], summary["per_connection"]["b"]
    assert (a["max"], b["max"]) == (0.5, 1.0)
    assert a["rms"] == pytest.approx(math.sqrt(0.5 / 3), rel=1e-15)
    assert b["rms"] == pytest.approx(math.sqrt(1.25 / 3), rel=1e-15)
    assert (a["magnitude"], b["magnitude"]) == (3.0, 4.0)
    assert summary["worst_connection"] == "b"
    # the largest scaled error: b's 1 at step 2 over 1e-3 + 0.1 x 4 (a's 0.5 / 0.301 is less)
    assert summary["max_scaled"] == pytest.approx(1.0 / (1e-3 + 0.4), rel=1e-12)
    empty = CouplingError([], atol=1e-6, rtol=1e-3)
    empty.start(np.zeros(0))
    assert empty.scaled(np.zeros(0), np.zeros(0), np.zeros(0)) == 0.0
    empty.record(np.zeros(0), np.zeros(0))
    assert empty.summary()["worst_connection"] is None and empty.summary()["steps"] == 1


def test_the_worst_connection_is_the_one_worst_against_its_tolerance_not_in_its_unit():
    """A moment of 1e6 N.m off by 100 N.m (1e-4 of it) and an angle of 1 rad off by
    0.5 rad: the angle is the worse coupling, though its error is the smaller number."""
    estimate = CouplingError(["moment", "angle"], atol=1e-3, rtol=0.1, block=4)
    estimate.start(np.array([1e6, 1.0]))
    estimate.record(np.array([1e6 + 100.0, 1.5]), np.array([1e6, 1.0]))
    summary = estimate.summary()
    assert summary["worst_connection"] == "angle"
    assert summary["max_scaled"] == pytest.approx(0.5 / (1e-3 + 0.1), rel=1e-12)


def _run_checkpointed(master, stop, tmp_path, read, resume_from=None, save_at=None):
    """``read(master)`` after running ``master`` to ``stop``, resumed from a checkpoint or
    saving one at the first communication point at or after ``save_at``; and that file."""
    from orchestrator import checkpoint

    try:
        master.initialize()
        if resume_from:
            checkpoint.restore(master, resume_from)
        saved = None
        while stop - master.time > 1e-12:
            if save_at is not None and saved is None and master.time >= save_at - 1e-12:
                saved = checkpoint.save(master, tmp_path / "mid.zip")
            master.step(min(master.step_size, stop - master.time))
        return read(master), saved
    finally:
        master.close()


def test_an_adaptive_run_resumed_from_a_checkpoint_continues_bit_identically(built, tmp_path):
    """The coupling error's running magnitude is part of the checkpoint: it sets the steps."""
    def run(**given):
        master = Master(two_mass(built), MasterOptions(step_size=0.01, adaptive=True,
                                                       extrapolation=1, rtol=1e-3, atol=1e-6))
        return _run_checkpointed(master, 1.0, tmp_path,
                                 lambda m: (m.value("m1.x"), m.report()["coupling_error"]), **given)

    (x_whole, error_whole), saved = run(save_at=0.5)
    (x_resumed, error_resumed), _ = run(resume_from=saved)
    assert x_resumed == x_whole
    # v reaches its largest value (4.0 m/s) between 0 and 0.5 s: only the checkpoint knows
    magnitudes = [(label, c["magnitude"]) for label, c in error_whole["per_connection"].items()]
    assert magnitudes == [(label, c["magnitude"])
                          for label, c in error_resumed["per_connection"].items()]
    assert error_resumed["max_scaled"] == error_whole["max_scaled"]


def test_a_run_with_a_step_multiple_resumed_mid_step_continues_bit_identically(built, tmp_path):
    """A checkpoint taken inside a step_multiple component's step keeps where it is in its
    step and the values at its ends; a run at one rate cannot resume it."""
    from orchestrator import checkpoint

    def run(multirate=True, **given):
        master = Master(two_mass(built, multiple=3), MasterOptions(step_size=0.01, extrapolation=1,
                                                                   multirate=multirate))
        return _run_checkpointed(master, 0.3, tmp_path,
                                 lambda m: (m.value("m1.x"), m.value("m2.x")), **given)

    whole, saved = run(save_at=0.14)      # 14 macro steps: 2 into m1's 5th step
    resumed, _ = run(resume_from=saved)
    assert resumed == whole
    with pytest.raises(checkpoint.CheckpointError, match="component m1 stepped at a multiple"):
        run(resume_from=saved, multirate=False)


@pytest.mark.parametrize("listed", [("m1", "m2"), ("m2", "m1")])
@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_a_feedthrough_output_recorded_at_a_communication_point_follows_its_settled_inputs(
        built, listed, algorithm):
    # m1 and m2 feed each other (m1's states drive m2's base; m2's base force pushes m1),
    # and m1's acceleration follows its force, which follows m2's base inputs at once: at
    # each communication point m2 must be settled before m1 reads its force, whatever the
    # order the components are listed in. Then m1's recorded acceleration is Newton's law
    # of its recorded values, (F - k1 x) / m with F = m2's recorded base force.
    system = two_mass(built)
    system.components = {name: system.components[name] for name in listed}
    master = Master(system, MasterOptions(step_size=0.01, algorithm=algorithm))
    try:
        master.initialize()
        for k in range(5):
            force, x = master.value("m2.base_force"), master.value("m1.x")
            assert master.value("m1.acceleration") == pytest.approx(force - K1 * x, rel=1e-12, abs=1e-12), k
            master.step()
    finally:
        master.close()


@pytest.mark.parametrize("extrapolation", [0, 1])
def test_components_stepping_around_a_loop_change_nothing_they_are_not_connected_to(built,
                                                                                     extrapolation):
    """The two-mass loop (m1, m2) with an unconnected pair m0 -> m3 (a free oscillator and
    the mass it drives), ordered m0, m1, m2, m3: bit for bit the loop alone. With
    extrapolated inputs m1 still reads m2's values extrapolated (m2 steps after it) and m2
    reads m1's interpolated, whatever stepped before them and is read after them."""
    def run(system):
        master = Master(system, MasterOptions(algorithm="gauss-seidel", step_size=0.02,
                                              extrapolation=extrapolation))
        master.initialize()
        for _ in range(10):
            master.step()
        values = [master.value(name) for name in ("m1.x", "m1.v", "m2.x", "m2.base_force")]
        order = [c.name for c in master.order]
        master.close()
        return values, order

    alone, _ = run(two_mass(built))
    loop = two_mass(built)
    system = System("loop_and_pair")
    system.components = {
        "m3": Component("m3", built("BaseExcitedMass"), parameters={"stiffness": 3.0}),
        **loop.components,
        "m0": Component("m0", built("Oscillator"), parameters={"stiffness": 4.0, "x0": 0.5})}
    system.connections = loop.connections + [Connection("m0", "x", "m3", "base_x"),
                                             Connection("m0", "v", "m3", "base_v")]
    with_pair, order = run(system)
    assert order == ["m0", "m1", "m2", "m3"]
    assert with_pair == alone
