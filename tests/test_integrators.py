"""The unrolled RK4 kernels against the plain classical step they stand in for."""

from __future__ import annotations

import math
import random

import pytest

from fmus.core.integrators import rk4, rk4_kernel, rk4_step


def rhs(t: float, x):
    # nonlinear and time dependent, each component coupled to its neighbour
    return [math.sin(t) * x[i] - 0.3 * x[i - 1] ** 2 + 0.1 * i for i in range(len(x))]


@pytest.mark.parametrize("n", [1, 2, 12, 14, 26, 40])
def test_kernel_is_bit_identical_to_the_classical_step(n):
    rnd = random.Random(n)
    x = [rnd.uniform(-1.0, 1.0) for _ in range(n)]
    for h in (1e-3, 0.05, 0.7):
        assert rk4_kernel(n)(rhs, 0.4, x, h) == rk4_step(rhs, 0.4, x, h)
        k1 = rhs(0.4, x)
        assert rk4_kernel(n)(rhs, 0.4, x, h, k1) == rk4_step(rhs, 0.4, x, h, k1)


def test_several_steps_start_each_at_t_plus_k_h():
    x = [0.2, -0.1, 0.5]
    expect = x
    for k in range(7):
        expect = rk4_step(rhs, 1.0 + k * (0.07 / 7), expect, 0.07 / 7)
    assert rk4(rhs, 1.0, x, 0.07, 7) == expect
    assert rk4(rhs, 1.0, x, 0.07) == rk4_step(rhs, 1.0, x, 0.07)


def test_fourth_order_on_a_known_solution():
    # x' = -x + t, x(0) = 1: x(t) = t - 1 + 2 exp(-t); halving h divides the error by about 16
    def f(t, x):
        return [-x[0] + t]

    errors = [abs(rk4(f, 0.0, [1.0], 1.0, n)[0] - (2.0 * math.exp(-1.0))) for n in (10, 20)]
    assert 14.0 < errors[0] / errors[1] < 18.0


def test_kernel_refuses_a_bad_length():
    with pytest.raises(ValueError, match="expected a positive integer"):
        rk4_kernel(0)
