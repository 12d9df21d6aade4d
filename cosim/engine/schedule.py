"""The calls of one macro step: which component gets its inputs, steps and gives its outputs, in what order.

Each component of a run is an :class:`Entry`: ``pull()`` copies the connected outputs into its
inputs, ``advance(t, h)`` steps it, ``get()`` reads its outputs, and it steps every ``every`` base
steps (1 for the base rate).

* **Gauss-Seidel**: in :func:`~cosim.system.graph.step_order`, each component gets its inputs from
  the newest outputs, steps, and its outputs are read at once, so the next one sees them.
* **Jacobi**: every component gets its inputs from the outputs at ``t``, every component steps,
  then every output is read (libcosim's fixed-step algorithm).
* **Multi-rate**: a component steps at the base steps ``k`` that ``every`` divides, over
  ``every * h``, taking its inputs then (sample); its outputs are read when its step ends and stay
  as they are until its next step ends (hold), never ahead of time.
* **Algebraic loops** under Gauss-Seidel: the last member of a loop in the order carries the
  loop's ``settle(t)``, called once its outputs are read, which solves the loop at the new time
  before the components after it pull their inputs. Jacobi calls none: its one-step delay breaks
  the loop.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

__all__ = ["Entry", "macro_step", "single_rate"]


class Entry(NamedTuple):
    """One component's part in a macro step."""

    pull: Callable[[], None]
    advance: Callable[[float, float], None]
    get: Callable[[], None]
    every: int = 1
    settle: Callable[[float], None] | None = None  # solves the loop this component closes, at the step's end


def single_rate(entries: list[Entry], jacobi: bool) -> Callable[[float, float], None]:
    """``step(t, h)``: every component over one step ``h`` from ``t`` [s] (the plain loop of each algorithm)."""
    if jacobi:
        pulls, advances, gets = ([e[i] for e in entries] for i in range(3))

        def step(t: float, h: float) -> None:
            for pull in pulls:
                pull()
            for advance in advances:
                advance(t, h)
            for get in gets:
                get()

        return step
    if any(e.settle is not None for e in entries):
        settled = [(e.pull, e.advance, e.get, e.settle) for e in entries]

        def step_with_loops(t: float, h: float) -> None:
            for pull, advance, get, settle in settled:
                pull()
                advance(t, h)
                get()
                if settle is not None:
                    settle(t + h)

        return step_with_loops
    plain = [e[:3] for e in entries]

    def step(t: float, h: float) -> None:
        for pull, advance, get in plain:
            pull()
            advance(t, h)
            get()

    return step


def macro_step(entries: list[Entry], jacobi: bool, h: float) -> Callable[[int, float], None]:
    """``step(k, t)``: every component over the base step ``k`` from ``t`` [s], each at its rate.

    ``entries`` are in calling order. With every ``every`` = 1 these are the plain loops of the two
    algorithms (:func:`single_rate`).
    """
    if all(e.every == 1 for e in entries):
        single = single_rate(entries, jacobi)
        return lambda k, t: single(t, h)
    rated = [(e.pull, e.advance, e.get, e.every, e.every * h, e.settle) for e in entries]
    slow = [(get, m) for _, _, get, m, _, _ in rated if m > 1 or jacobi]

    def step(k: int, t: float) -> None:
        if jacobi:
            due = [e for e in rated if k % e[3] == 0]
            for e in due:
                e[0]()
            for e in due:
                e[1](t, e[4])
        else:
            for pull, advance, get, m, hm, settle in rated:
                if k % m == 0:
                    pull()
                    advance(t, hm)
                    if m == 1:
                        get()
                        if settle is not None:
                            settle(t + h)
        for get, m in slow:
            if (k + 1) % m == 0:
                get()

    return step
