"""Algorithms own their calling order: a new one is a Scheme subclass, run without touching the engine.

The test algorithm here calls the components in the reverse of their dependency order, as
Gauss-Seidel would run a chain written backwards: a direct feedthrough then sees the output of the
step before, one step of delay, which the fakes measure exactly (as in tests/test_engine.py). It
also refuses components that cannot save their state, to show that what an algorithm needs of the
FMUs is checked before the run.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pytest

from cosim import RunOptions
from cosim.engine.grid import grid_of
from cosim.engine.schemes import ALGORITHMS, DEFAULT_ALGORITHM, GaussSeidel, Jacobi, Scheme, scheme_of
from cosim.engine.stepping import StepDoubling, Stepping, refusals
from cosim.errors import OptionsError
from cosim.system import Component, System

from .fakes import instantiated
from .test_engine import LINK, column, counter, execute, follower


class ReversedGaussSeidel(GaussSeidel):
    """Gauss-Seidel in the reverse of the dependency order; needs every component to save its state."""

    name = "reversed-gauss-seidel"

    def order(self, names: Sequence[str], dependency_order: Sequence[str]) -> list[str]:
        return list(reversed(dependency_order))

    def refusals(self, comps: Mapping[str, Any]) -> list[str]:
        return [f"{n}: the reversed order needs FMU state" for n, c in comps.items()
                if not c.md.coSimulation.canGetAndSetFMUstate]


def test_the_engine_s_algorithms_are_named_once_and_unknown_names_are_refused():
    assert dict(ALGORITHMS) == {"gauss-seidel": GaussSeidel, "jacobi": Jacobi}
    assert DEFAULT_ALGORITHM == "gauss-seidel" and RunOptions().algorithm == DEFAULT_ALGORITHM
    assert isinstance(scheme_of("jacobi"), Jacobi)
    with pytest.raises(OptionsError, match="algorithm 'seidel' is unknown; use gauss-seidel or jacobi"):
        scheme_of("seidel")


def test_a_scheme_of_the_tests_runs_in_its_own_order_with_its_own_delay(tmp_path):
    comps = instantiated(counter(), follower())
    s, header, data = execute(comps, LINK, tmp_path, 0.5, 0.1, output_interval=0.1,
                              algorithm=ReversedGaussSeidel())
    assert s["status"] == "completed" and s["algorithm"] == "reversed-gauss-seidel" and s["steps"] == 5
    # the follower steps first, on the counter's output of the step before: one step of delay, as Jacobi's
    assert column(header, data, "src.y") == [0, 1, 2, 3, 4, 5]
    assert column(header, data, "sink.z") == [0, 0, 1, 2, 3, 4]
    assert [e[3]["u"] for e in comps["sink"].log if e[0] == "step"] == [0, 1, 2, 3, 4]


def test_what_an_algorithm_needs_of_the_fmus_is_checked_before_the_run(tmp_path):
    comps = instantiated(counter(), follower())
    comps["sink"].md.coSimulation.canGetAndSetFMUstate = False
    system = System("fakes", {n: Component(n, c.path) for n, c in comps.items()}, LINK, 0.0, 1.0, 0.1)
    fixed = grid_of(system, RunOptions())
    controlled = grid_of(system, RunOptions(tolerance=1e-6, output_interval=0.1))
    assert refusals(GaussSeidel(), fixed, comps) == []
    assert refusals(ReversedGaussSeidel(), fixed, comps) == ["sink: the reversed order needs FMU state"]
    why = refusals(GaussSeidel(), controlled, comps)
    assert why == StepDoubling.refusals(comps) and len(why) == 1
    assert "cannot save their state: sink" in why[0] and "src" not in why[0]


@pytest.mark.parametrize(("old", "name", "new"), [
    ("cosim.engine.schedule", "Scheme", Scheme), ("cosim.engine.algorithms", "StepDoubling", StepDoubling),
    ("cosim.engine.algorithms", "Algorithm", Stepping)])
def test_the_modules_that_moved_still_give_their_names_and_say_where_they_are_now(old, name, new):
    import importlib

    with pytest.warns(DeprecationWarning, match=f"{old}.{name} is deprecated: use cosim.engine"):
        assert getattr(importlib.import_module(old), name) is new
