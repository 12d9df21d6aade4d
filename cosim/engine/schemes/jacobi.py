"""Jacobi: every component gets its inputs from the outputs at ``t``, every component steps, then every
output is read (libcosim's fixed-step algorithm).

The order of the calls does not matter to the results; the components are called as the system lists
them. Each connection carries a delay of one step, which breaks an algebraic loop, so none is solved.
"""

from __future__ import annotations

from .base import Entry, MacroStep, Scheme, SingleStep

__all__ = ["Jacobi"]


class Jacobi(Scheme):
    """Jacobi: inputs from the outputs at the step's start; loops broken by the one-step delay."""

    name = "jacobi"
    solves_loops = False

    def single_rate(self, entries: list[Entry]) -> SingleStep:
        pulls, advances, gets = [e.pull for e in entries], [e.advance for e in entries], [e.get for e in entries]

        def step(t: float, h: float) -> None:
            for pull in pulls:
                pull()
            for advance in advances:
                advance(t, h)
            for get in gets:
                get()

        return step

    def multi_rate(self, entries: list[Entry], h: float, start: float) -> MacroStep:
        rated = [(e.pull, e.advance, e.every) for e in entries]  # plain tuples: unpacked every step (plan.py)
        gets = [(e.get, e.every) for e in entries]

        def step(k: int, t: float) -> None:
            due = [(pull, advance, every) for pull, advance, every in rated if k % every == 0]
            for pull, _, _ in due:
                pull()
            for _, advance, every in due:
                advance(t, (start + (k + every) * h) - t)
            for get, every in gets:  # every output at the end of its component's step
                if (k + 1) % every == 0:
                    get()

        return step
