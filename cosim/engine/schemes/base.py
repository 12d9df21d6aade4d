"""The calls of one macro step: which component gets its inputs, steps and gives its outputs, in what order.

Each component of a run is an :class:`Entry`: ``pull()`` copies the connected outputs into its
inputs, ``advance(t, h)`` steps it, ``get()`` reads its outputs, and it steps every ``every`` base
steps (1 for the base rate).

A co-simulation algorithm owns its calling order: a :class:`Scheme` says in what order the
components are called, whether it solves algebraic loops, what it needs of the FMUs, and makes the
macro step from the entries. The engine's are one module each (:mod:`cosim.engine.schemes.gauss_seidel`,
:mod:`cosim.engine.schemes.jacobi`) and are named in :data:`cosim.engine.schemes.ALGORITHMS`.

* **Multi-rate**: a component steps at the base steps ``k`` that ``every`` divides, over
  ``every * h``, taking its inputs then (sample); its outputs are read when its step ends and stay
  as they are until its next step ends (hold), never ahead of time.
* **Step sizes** are the differences of the grid's points, ``t_{k+m} - t_k`` with ``t_k = t0 + k*h``
  (:func:`span`), not ``m*h``: an FMU that computes its next communication point as ``t + h`` then
  lands on the grid's point as closely as floating point allows, and takes the internal steps it would
  take in fmusim, which steps the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any, ClassVar, NamedTuple

__all__ = ["Entry", "MacroStep", "Scheme", "SingleStep", "span"]

SingleStep = Callable[[float, float], None]  # step(t, h): every component over h from t [s]
MacroStep = Callable[[int, float], None]  # step(k, t): every component over base step k from t [s], at its rate


def span(start: float, h: float, k: int, m: int = 1) -> float:
    """The step from grid point ``k`` to ``k + m`` of the grid ``start + k*h`` [s], as the points' difference."""
    return (start + (k + m) * h) - (start + k * h)


class Entry(NamedTuple):
    """One component's part in a macro step."""

    pull: Callable[[], None]
    advance: Callable[[float, float], None]
    get: Callable[[], None]
    every: int = 1
    settle: Callable[[float], None] | None = None  # solves the loop this component closes, at the step's end


class Scheme:
    """A co-simulation algorithm's calling order: the base of every algorithm the engine runs.

    A subclass sets :attr:`name` and :attr:`solves_loops` and implements :meth:`single_rate` and
    :meth:`multi_rate`; it may override :meth:`order` and :meth:`refusals`. The engine steps with
    what :meth:`macro_step` returns on a fixed grid, and with :meth:`single_rate` under step control
    (:class:`cosim.engine.stepping.StepDoubling`).
    """

    name: ClassVar[str] = ""
    """What ``--algorithm`` and ``RunOptions.algorithm`` call it, and ``summary.json`` reports."""
    solves_loops: ClassVar[bool] = False
    """Whether an algebraic loop is solved at each communication point (else refused, or broken by a delay)."""

    def order(self, names: Sequence[str], dependency_order: Sequence[str]) -> list[str]:
        """The components in calling order, from their names as the system lists them and in the order of
        their dependencies (:func:`~cosim.system.graph.step_order`)."""
        return list(names)

    def refusals(self, comps: Mapping[str, Any]) -> list[str]:
        """Why the instantiated components ``comps`` cannot run under this algorithm (none by default)."""
        return []

    def single_rate(self, entries: list[Entry]) -> SingleStep:
        """``step(t, h)``: every component over one step ``h`` from ``t`` [s], in calling order."""
        raise NotImplementedError

    def multi_rate(self, entries: list[Entry], h: float, start: float) -> MacroStep:
        """``step(k, t)``: every component over the base step ``k`` from ``t`` [s], each at its rate, on the grid
        ``start + k*h`` (its steps the :func:`span` of its points)."""
        raise NotImplementedError

    def macro_step(self, entries: list[Entry], h: float, start: float = 0.0) -> MacroStep:
        """``step(k, t)`` over base steps of ``h`` [s] from ``start``: :meth:`single_rate` when every component
        steps at the base rate, else :meth:`multi_rate`."""
        if all(e.every == 1 for e in entries):
            single = self.single_rate(entries)
            return lambda k, t: single(t, (start + (k + 1) * h) - t)  # t is start + k*h: span(start, h, k)
        return self.multi_rate(entries, h, start)
