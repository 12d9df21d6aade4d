"""Algebraic loops, solved by iteration on their tear variables.

A loop (:class:`cosim.system.graph.Loop`) is torn (:func:`tear`): with its members in the order
they step, the connections that feed a member from itself or a later one are cut, and their inputs
are the unknowns ``x``. Setting them, then taking the members in order (each getting the newest
outputs of those before it, setting its inputs and giving its outputs) gives ``g(x)``, what the
torn connections carry; the loop is solved where ``x = g(x)``, within

    max_i |g(x)_i - x_i| / (1 + |x_i|) <= tolerance

The FMUs are not stepped while the loop is solved: at a communication point, after every member
has stepped, the engine sets inputs and reads outputs until they agree, as FMI allows between two
steps (and in initialisation mode, at the start). Two methods:

* ``aitken``: fixed-point iteration with Aitken's dynamic relaxation (Irons and Tuck's form):
  ``x <- x + w r`` with ``r = g(x) - x`` and ``w`` updated from the last two residuals. It needs one
  evaluation per iteration and converges where the plain fixed point diverges, for a loop gain
  beyond 1 included, as long as the loop is close to linear.
* ``newton``: Newton's method on ``g(x) - x``, its Jacobian by forward differences (one evaluation
  per tear variable and iteration); in one iteration for a linear loop.

A loop that does not converge within the iteration limit ends the run as ``failed``, naming the
loop, the time and the residual.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import LoopNotConverged, OptionsError, Outcome, RunEnded
from ..system.graph import Loop

__all__ = ["METHODS", "LoopSettings", "LoopSolver", "solve"]

METHODS = ("aitken", "newton")


@dataclass(frozen=True)
class LoopSettings:
    """How loops are solved: the method, the tolerance and the largest number of iterations per solve."""

    method: str = "aitken"
    tolerance: float = 1e-10
    iterations: int = 100

    def check(self) -> LoopSettings:
        """The settings, checked.

        Raises
        ------
        OptionsError
            An unknown method, a tolerance that is not > 0, fewer than one iteration.
        """
        if self.method not in METHODS:
            raise OptionsError(f"loop method {self.method!r} is unknown; use {' or '.join(METHODS)}")
        if not (isinstance(self.tolerance, int | float) and math.isfinite(self.tolerance) and self.tolerance > 0):
            raise OptionsError(f"loop tolerance {self.tolerance!r} is invalid: expected a number > 0")
        if not (isinstance(self.iterations, int) and self.iterations >= 1):
            raise OptionsError(f"loop iterations {self.iterations!r} is invalid: expected a whole number >= 1")
        return self


def _norm(r: Sequence[float], x: Sequence[float]) -> float:
    worst = 0.0
    for ri, xi in zip(r, x, strict=True):
        e = abs(ri) / (1.0 + abs(xi))
        if e > worst or e != e:
            worst = e
    return worst


def solve(g: Callable[[list[float]], list[float]], x0: Sequence[float], settings: LoopSettings) -> tuple[list[float],
                                                                                                           int, float]:
    """The fixed point ``x = g(x)`` from ``x0``: ``(x, iterations, residual)``; ``g`` was last called at ``x``.

    Raises
    ------
    LoopNotConverged
        Not within ``settings.tolerance`` after ``settings.iterations`` iterations.
    """
    x = list(x0)
    gx = g(x)
    r = [a - b for a, b in zip(gx, x, strict=True)]
    residual = _norm(r, x)
    if residual <= settings.tolerance:
        return x, 0, residual
    if settings.method == "newton":
        return _newton(g, x, r, settings)
    w = 1.0
    for k in range(1, settings.iterations + 1):
        x_new = [xi + w * ri for xi, ri in zip(x, r, strict=True)]
        r_new = [a - b for a, b in zip(g(x_new), x_new, strict=True)]
        residual = _norm(r_new, x_new)
        if residual <= settings.tolerance:
            return x_new, k, residual
        dr = [a - b for a, b in zip(r_new, r, strict=True)]
        dd = sum(d * d for d in dr)
        if dd > 0.0:
            w = -w * sum(a * b for a, b in zip(r, dr, strict=True)) / dd
        x, r = x_new, r_new
    raise LoopNotConverged(settings.iterations, residual)


def _newton(g: Callable[[list[float]], list[float]], x: list[float], r: list[float],
            settings: LoopSettings) -> tuple[list[float], int, float]:
    import numpy as np  # here: the command line's parser imports this module for METHODS

    n = len(x)
    residual = _norm(r, x)
    for k in range(1, settings.iterations + 1):
        jac = np.empty((n, n))
        for j in range(n):
            h = 1e-7 * (1.0 + abs(x[j]))
            xp = list(x)
            xp[j] += h
            rp = [a - b for a, b in zip(g(xp), xp, strict=True)]
            jac[:, j] = (np.array(rp) - np.array(r)) / h
        try:
            dx = np.linalg.solve(jac, -np.array(r))
        except np.linalg.LinAlgError:
            raise LoopNotConverged(k, residual) from None
        x = [xi + float(d) for xi, d in zip(x, dx, strict=True)]
        r = [a - b for a, b in zip(g(x), x, strict=True)]
        residual = _norm(r, x)
        if residual <= settings.tolerance:
            return x, k, residual
    raise LoopNotConverged(settings.iterations, residual)


def tear(order: Sequence[str], connections: Sequence[Any]) -> tuple[list[Any], dict[str, list[Any]]]:
    """Split a loop's connections for iteration: the *torn* ones, which feed a member from one at or
    after it in ``order`` (their inputs are the unknowns), and the others, by the member they feed,
    which are evaluated in sequence within each iteration."""
    place = {n: i for i, n in enumerate(order)}
    torn, forward = [], {n: [] for n in order}
    for c in connections:
        (torn if place[c.src] >= place[c.dst] else forward[c.dst]).append(c)
    return torn, forward


class LoopSolver:
    """One loop of a run: solved by :meth:`settle` at each communication point, its statistics kept.

    The unknowns are the inputs of the torn connections (:func:`tear`); one evaluation sets them,
    then takes the members in order, each getting the newest outputs of the members before it,
    setting its inputs and giving its outputs, and returns what the torn connections carry.

    Parameters
    ----------
    loop : Loop
    order : sequence of str
        The members in the order they step.
    links : callable
        ``links(connection)``: each value it carries, a :class:`~cosim.engine.plan.Link` (``dst, i, src, j, factor,
        offset``, unpacked in that order on the solver's path).
    sends, gets : dict of callable
        By member: set its inputs, read its Real outputs (what the loop's connections carry).
    settings : LoopSettings
    after : list of callable
        Read, once the loop is solved, what else the members give (their outputs of other types and
        the recorded ones); default nothing.
    """

    def __init__(self, loop: Loop, order: Sequence[str], links: Callable[[Any], list[tuple]],
                 sends: dict[str, Callable[[], None]], gets: dict[str, Callable[[], None]],
                 settings: LoopSettings, after: Sequence[Callable[[], None]] = ()) -> None:
        self.loop, self.settings, self._after = loop, settings, list(after)
        torn, forward = tear(order, loop.connections)
        self.torn = [str(c) for c in torn]
        # plain tuples, unpacked at every iteration: a named tuple's unpacking costs six times a tuple's (plan.py)
        self._torn = [tuple(link) for c in torn for link in links(c)]
        self._members = [([tuple(link) for c in forward[n] for link in links(c)], sends[n], gets[n]) for n in order]
        self.solves = self.iterations = self.most = 0
        self.residual = 0.0  # the largest residual accepted

    def _g(self, x: list[float]) -> list[float]:
        for (dst, i, *_), v in zip(self._torn, x, strict=True):
            dst[i] = v
        for forward, send, get in self._members:
            for dst, i, src, j, f, o in forward:
                dst[i] = f * src[j] + o
            send()
            get()
        return [f * src[j] + o for _, _, src, j, f, o in self._torn]

    def settle(self, t: float) -> None:
        """Solve the loop at ``t`` [s], after its members have stepped there.

        Raises
        ------
        RunEnded
            Not converged (status ``failed``).
        """
        try:
            _, k, residual = solve(self._g, [dst[i] for dst, i, *_ in self._torn], self.settings)
        except LoopNotConverged as exc:
            raise RunEnded(failure(self.loop, t, exc, self.settings)) from None
        for read in self._after:
            read()
        self.solves += 1
        self.iterations += k
        self.most = max(self.most, k)
        self.residual = max(self.residual, residual)

    def summary(self) -> dict:
        """The loop's section of the run's summary."""
        return {"components": list(self.loop.components), "cycle": str(self.loop),
                "connections": [str(c) for c in self.loop.connections], "torn": self.torn,
                "method": self.settings.method, "tolerance": self.settings.tolerance, "solves": self.solves,
                "iterations": self.iterations, "most_iterations": self.most,
                "mean_iterations": self.iterations / self.solves if self.solves else 0.0,
                "largest_residual": self.residual}


def failure(loop: Loop, t: float, exc: LoopNotConverged, settings: LoopSettings) -> Outcome:
    """The outcome of a loop that did not converge at ``t`` [s]."""
    return Outcome("failed", f"algebraic loop {loop}: not solved at t = {t:.9g} s: residual {exc.residual:.3g} after "
                             f"{exc.iterations} iterations ({settings.method}, tolerance {settings.tolerance:g})",
                   loop.components[0])
