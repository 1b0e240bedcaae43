"""Macro step and divisors <-> OSP base step and step-size hints."""

from __future__ import annotations

import pytest

from orchestrator.ssp.steps import osp_steps, step_divisors, step_rates
from orchestrator.system import SystemDefinitionError


def test_equal_rates_need_no_hints():
    assert osp_steps(0.02, {"a": 1, "b": 1}) == (0.02, {})
    assert step_divisors(0.02, {"a": None, "b": None}, "f") == (0.02, {})


def test_round_trip_of_mixed_rates():
    base, hints = osp_steps(0.03, {"fast": 3, "medium": 2, "slow": 1})
    assert base == pytest.approx(0.005, rel=1e-15)
    assert hints == pytest.approx({"fast": 0.01, "medium": 0.015, "slow": 0.03}, rel=1e-15)
    macro, divisors = step_divisors(base, hints, "f")
    assert macro == pytest.approx(0.03, rel=1e-15)
    assert divisors == {"fast": 3, "medium": 2, "slow": 1}


def test_component_without_hint_steps_at_the_base_step():
    assert step_divisors(0.01, {"a": 0.04, "b": None}, "f") == (0.04, {"a": 1, "b": 4})


@pytest.mark.parametrize("base, hints, message", [
    (0.01, {"a": 0.015}, "not a whole multiple of the base step"),
    (0.01, {"a": 0.03, "b": 0.02}, "does not divide the longest component step"),
    (None, {"a": 0.03}, "osp:StepSizeHint given without a base step"),
])
def test_inconsistent_hints_are_refused(base, hints, message):
    with pytest.raises(SystemDefinitionError, match=message):
        step_divisors(base, hints, "f.ssd")


def test_round_trip_of_multiples_of_the_named_macro_step():
    """A component stepping every m macro steps: its hint is m macro steps; the reader
    needs the macro step (aerofmu:Master@stepSize) to tell a multiple from a divisor."""
    base, hints = osp_steps(0.02, {"fast": 1, "slow": 1, "slower": 1}, {"slow": 2, "slower": 5})
    assert base == 0.02
    assert hints == pytest.approx({"fast": 0.02, "slow": 0.04, "slower": 0.1}, rel=1e-15)
    macro, rates = step_rates(base, hints, "f", macro=0.02)
    assert macro == 0.02
    assert rates == {"fast": (1, 1), "slow": (1, 2), "slower": (1, 5)}
    # without it the longest step is the macro step, the others divisors of it
    assert step_rates(base, {"fast": 0.02, "slower": 0.1}, "f") == (0.1, {"fast": (5, 1), "slower": (1, 1)})


def test_multiples_and_divisors_of_a_named_macro_step_together():
    base, hints = osp_steps(0.02, {"fast": 2, "mid": 1, "slow": 1}, {"slow": 3})
    assert base == 0.01
    assert step_rates(base, hints, "f", macro=0.02) == (0.02, {"fast": (2, 1), "mid": (1, 1), "slow": (1, 3)})


@pytest.mark.parametrize("hints, message", [
    ({"a": 0.02, "b": 0.05}, "neither divides nor is a whole multiple of the macro step 0.02"),
    ({"a": 0.02, "b": 0.03}, "neither divides nor is a whole multiple of the macro step 0.02"),
    ({"a": 0.02, "b": 0.015}, "not a whole multiple of the base step"),
])
def test_hints_that_fit_no_multiple_of_the_named_macro_step_are_refused(hints, message):
    with pytest.raises(SystemDefinitionError, match=message):
        step_rates(0.01, hints, "f.ssd", macro=0.02)
