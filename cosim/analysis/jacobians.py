"""State-space matrices of any model ``dx = f(x, u)``, ``y = g(x, u)`` by central differences: the quadrotor's
python-control models (:mod:`cosim.quadrotor.linear`) and FMUs through their interface
(:mod:`cosim.analysis.fmu_linear`) alike."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

__all__ = ["jacobians"]


def jacobians(f: Callable[[np.ndarray, np.ndarray], np.ndarray], g: Callable[[np.ndarray, np.ndarray], np.ndarray],
              x0: Sequence[float], u0: Sequence[float], rel: float = 1e-6,
              floor: float = 1e-6) -> tuple[np.ndarray, ...]:
    """``A, B, C, D`` of ``dx = f(x, u)``, ``y = g(x, u)`` by central differences.

    The step of each variable is ``max(floor, rel * |value|)``.
    """
    x0, u0 = np.asarray(x0, dtype=float), np.asarray(u0, dtype=float)

    def columns(fun, which):
        base = x0 if which == "x" else u0
        cols = []
        for j in range(base.size):
            h = max(floor, rel * abs(base[j]))
            plus, minus = base.copy(), base.copy()
            plus[j] += h
            minus[j] -= h
            args = ((plus, u0), (minus, u0)) if which == "x" else ((x0, plus), (x0, minus))
            cols.append((np.asarray(fun(*args[0])) - np.asarray(fun(*args[1]))) / (2.0 * h))
        return np.column_stack(cols) if cols else np.zeros((np.asarray(fun(x0, u0)).size, 0))

    return columns(f, "x"), columns(f, "u"), columns(g, "x"), columns(g, "u")
