"""Fixed-step integration in plain floats, for the per-step path (FMU sub-steps, reference runs).

:func:`rk4_step` is the classical Runge-Kutta step written for any state length.
:func:`rk4` takes one or more steps with a kernel unrolled for the state's length: the same
arithmetic in the same order (so the same bits), without the per-element ``zip`` and list
comprehension overhead, which for the 12 and 14 states of the plant and the controller costs
about as much as one evaluation of their right-hand sides. The kernels are generated once per
length, the way :mod:`dataclasses` generates its methods.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import cache

__all__ = ["IVP_METHODS", "MAX_STEP", "not_finite_after_step", "rk4", "rk4_kernel", "rk4_step", "step_failed",
           "substeps"]

IVP_METHODS = ("DOP853", "RK45", "Radau", "BDF", "LSODA")
"""The variable-step methods of scipy's ``solve_ivp`` that the reference run offers besides fixed-step RK4."""

MAX_STEP = 1e-3
"""The FMUs' largest internal RK4 step by default [s] (their ``max_step`` parameter)."""

Derivative = Callable[[float, Sequence[float]], Sequence[float]]
Kernel = Callable[..., list[float]]  # kernel(f, t, x, h, k1=None)


def rk4_step(f: Derivative, t: float, x: Sequence[float], h: float,
             k1: Sequence[float] | None = None) -> list[float]:
    """One classical Runge-Kutta step of ``dx/dt = f(t, x)``.

    Parameters
    ----------
    f : callable
        ``f(t, x) -> dx``.
    t : float
        Time at the start of the step [s].
    x : sequence of float
        State at ``t``.
    h : float
        Step [s].
    k1 : sequence of float, optional
        ``f(t, x)`` when the caller has already evaluated it.

    Returns
    -------
    list of float
        State at ``t + h``.
    """
    if k1 is None:
        k1 = f(t, x)
    h2 = 0.5 * h
    k2 = f(t + h2, [a + h2 * b for a, b in zip(x, k1, strict=True)])
    k3 = f(t + h2, [a + h2 * b for a, b in zip(x, k2, strict=True)])
    k4 = f(t + h, [a + h * b for a, b in zip(x, k3, strict=True)])
    h6 = h / 6.0
    return [a + h6 * (b + 2.0 * (c + d) + e) for a, b, c, d, e in zip(x, k1, k2, k3, k4, strict=True)]


def step_failed(t: float, exc: BaseException) -> str:
    """What a component reports when its step from ``t`` [s] raised ``exc``."""
    return f"step from t = {t!r} s failed: {type(exc).__name__}: {exc}"


def not_finite_after_step(t: float, bad: Sequence[str]) -> str:
    """What a component reports when its step from ``t`` [s] left the values named ``bad`` not finite."""
    return f"non-finite values after the step from t = {t!r} s: {', '.join(bad)}"


def substeps(h: float, max_step: float) -> tuple[int, float]:
    """Number and size of the equal RK4 steps, none longer than ``max_step``, that cover ``h`` [s]."""
    n = max(1, math.ceil(h / max_step - 1e-9))
    return n, h / n


@cache
def rk4_kernel(n: int) -> Kernel:
    """An RK4 step ``kernel(f, t, x, h, k1=None)`` unrolled for states of length ``n``.

    It computes exactly what :func:`rk4_step` computes (``k1`` is ``f(t, x)`` when the caller has
    it already), element by element in the same order.
    """
    if not (isinstance(n, int) and n >= 1):
        raise ValueError(f"rk4_kernel: n = {n!r} is invalid: expected a positive integer")

    def names(prefix: str) -> str:
        return ", ".join(f"{prefix}{i}" for i in range(n)) + ","

    def stage(k: str, c: str) -> str:
        return "[" + ", ".join(f"x{i} + {c} * {k}{i}" for i in range(n)) + "]"

    final = ", ".join(f"x{i} + h6 * (a{i} + 2.0 * (b{i} + c{i}) + d{i})" for i in range(n))
    source = "\n".join((
        "def kernel(f, t, x, h, k1=None):",
        f"    {names('x')} = x",
        "    h2 = 0.5 * h",
        f"    {names('a')} = f(t, x) if k1 is None else k1",
        f"    {names('b')} = f(t + h2, {stage('a', 'h2')})",
        f"    {names('c')} = f(t + h2, {stage('b', 'h2')})",
        f"    {names('d')} = f(t + h, {stage('c', 'h')})",
        "    h6 = h / 6.0",
        f"    return [{final}]",
    ))
    namespace: dict = {}
    exec(compile(source, f"<rk4 kernel, n = {n}>", "exec"), namespace)
    return namespace["kernel"]


def rk4(f: Derivative, t: float, x: Sequence[float], h: float, steps: int = 1) -> list[float]:
    """``steps`` RK4 steps of ``h / steps`` each from ``t`` over ``h`` [s] (see :func:`rk4_kernel`).

    Parameters
    ----------
    f : callable
        ``f(t, x) -> dx``, returning a sequence as long as ``x``.
    t : float
        Start time [s].
    x : sequence of float
        State at ``t``.
    h : float
        Interval [s].
    steps : int
        Number of equal steps; the i-th starts at ``t + i * (h / steps)``.

    Returns
    -------
    list of float
        State at ``t + h``.
    """
    kernel = rk4_kernel(len(x))
    if steps == 1:
        return kernel(f, t, x, h)
    dt = h / steps
    for k in range(steps):
        x = kernel(f, t + k * dt, x, dt)
    return list(x)
