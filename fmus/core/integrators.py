"""Fixed-step integration in plain floats, for the per-step path (FMU sub-steps, reference runs)."""

from __future__ import annotations

from collections.abc import Callable, Sequence

__all__ = ["rk4_step"]

Derivative = Callable[[float, Sequence[float]], Sequence[float]]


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
