"""The shared RK4 integrator (fmus/common/integration.py) against closed forms."""

import math

import pytest

from fmus.common.integration import rk4


def test_one_step_on_linear_decay_is_the_fourth_order_taylor_polynomial():
    # for y' = lambda y, one classical RK4 step multiplies y by exactly
    # 1 + z + z^2/2 + z^3/6 + z^4/24 (z = lambda h): every stage weight shows in it
    for lam, h in ((-1.0, 0.3), (2.0, 0.1), (-7.0, 0.05)):
        z = lam * h
        got = rk4(lambda s: [lam * s[0], -lam * s[1]], [1.0, 2.0], h)
        assert got[0] == pytest.approx(1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24, rel=1e-14)
        assert got[1] == pytest.approx(2 * (1 - z + z * z / 2 - z ** 3 / 6 + z ** 4 / 24),
                                       rel=1e-14)


def test_time_dependent_stage_points_integrate_a_quartic_exactly():
    # y' = 5 t^4 (t carried as a state with t' = 1): on a quadrature RK4 is Simpson's rule,
    # h/6 (0 + 4 * 5 (h/2)^4 + 5 h^4) = 25/24 h^5 (not the exact h^5: Simpson is exact to
    # cubics only), which pins the stage times 0, h/2, h/2, h and the weights
    got = rk4(lambda s: [1.0, 5.0 * s[0] ** 4], [0.0, 0.0], 0.5)
    assert got[0] == 0.5
    assert got[1] == pytest.approx(25.0 / 24.0 * 0.5 ** 5, rel=1e-14)


def test_substeps_after_substep_and_first_derivative():
    calls = []
    state = rk4(lambda s: [-s[0]], [1.0], 0.1, substeps=3,
                after_substep=lambda s: calls.append(s[0]))
    factor = 1 - 0.1 + 0.01 / 2 - 0.001 / 6 + 0.0001 / 24
    assert calls == pytest.approx([factor, factor ** 2, factor ** 3], rel=1e-14)
    assert state[0] == pytest.approx(factor ** 3, rel=1e-14)
    assert state[0] == pytest.approx(math.exp(-0.3), abs=1e-6)  # RK4 error ~ 3 h^5/120
    # a given first derivative replaces k1 of the first sub-step only
    seen = rk4(lambda s: [-s[0]], [1.0], 0.1, substeps=2, first_derivative=[0.0])
    k1 = 0.0
    k2 = -(1 + 0.05 * k1)
    k3 = -(1 + 0.05 * k2)
    k4 = -(1 + 0.1 * k3)
    first = 1 + 0.1 / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert seen[0] == pytest.approx(first * factor, rel=1e-14)
