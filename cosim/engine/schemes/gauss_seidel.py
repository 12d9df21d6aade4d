"""Gauss-Seidel: each component gets the newest outputs, steps, and gives its outputs at once.

The components are called in the order of their dependencies (:func:`~cosim.system.graph.step_order`),
so each sees the outputs the ones before it gave at the end of this step. An algebraic loop is
solved at each communication point: the last member of the loop in the order carries the loop's
``settle(t)``, called once its outputs are read, which solves the loop at the new time before the
components after it pull their inputs.
"""

from __future__ import annotations

from collections.abc import Sequence

from .base import Entry, MacroStep, Scheme, SingleStep

__all__ = ["GaussSeidel"]


class GaussSeidel(Scheme):
    """Gauss-Seidel in the order of the dependencies, with algebraic loops solved at each point."""

    name = "gauss-seidel"
    solves_loops = True

    def order(self, names: Sequence[str], dependency_order: Sequence[str]) -> list[str]:
        return list(dependency_order)

    def single_rate(self, entries: list[Entry]) -> SingleStep:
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
        plain = [(e.pull, e.advance, e.get) for e in entries]

        def step(t: float, h: float) -> None:
            for pull, advance, get in plain:
                pull()
                advance(t, h)
                get()

        return step

    def multi_rate(self, entries: list[Entry], h: float, start: float) -> MacroStep:
        rated = [(e.pull, e.advance, e.get, e.every, e.settle) for e in entries]
        slow = [(get, m) for _, _, get, m, _ in rated if m > 1]

        def step(k: int, t: float) -> None:
            for pull, advance, get, m, settle in rated:
                if k % m == 0:
                    pull()
                    advance(t, (start + (k + m) * h) - t)
                    if m == 1:
                        get()
                        if settle is not None:
                            settle(t + h)
            for get, m in slow:  # a slow component's outputs at the end of its step
                if (k + 1) % m == 0:
                    get()

        return step
