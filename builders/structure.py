"""Measured dependency structure of a slave: which outputs change when an input is set.

The measurement runs the slave in-process at generic operating points (random inputs and
random start values of the hidden state, so that no dependency vanishes by symmetry) and sets
one input at a time, by a small and by two large amounts (the large ones reach piecewise-constant
outputs such as clipping counters; a slave names in ``dependency_aliases`` the outputs computed
from others, which take their dependencies). ``Outputs`` dependencies are measured after initialisation without a step
(direct feedthrough in co-simulation); ``InitialUnknowns`` dependencies before leaving
initialisation mode.
"""

from __future__ import annotations

import random
from collections.abc import Callable

from fmus.slave import ComponentSlave

__all__ = ["Structure", "measure"]

Structure = dict[int, list[int]]  # output value reference -> input value references it depends on

_POINTS = 2
_SPREAD = 0.002  # random offset of inputs and start values (relative and absolute): small enough not to saturate


def _instance(factory: Callable[[], ComponentSlave], rng: random.Random) -> tuple[ComponentSlave, dict[int, float]]:
    s = factory()
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    starts = [i for i, spec in enumerate(s.specs) if spec.group == "start"]
    s.set_real(starts, [rng.uniform(-_SPREAD, _SPREAD) for _ in starts])
    inputs = {i: float(s._values[i]) * (1.0 + rng.uniform(-_SPREAD, _SPREAD)) + rng.uniform(-_SPREAD, _SPREAD)
              for i in s.inputs}
    s.set_real(list(inputs), list(inputs.values()))
    return s, inputs


def measure(factory: Callable[[], ComponentSlave], seed: int = 2016) -> tuple[Structure, Structure]:
    """Return ``(outputs, initial_unknowns)`` dependency maps of a slave class.

    Parameters
    ----------
    factory : callable
        Makes a fresh, uninitialised slave instance.
    seed : int
        Seed of the operating points (the result is deterministic).
    """
    rng = random.Random(seed)
    probe = factory()
    feed: Structure = {o: [] for o in probe.outputs}
    init: Structure = {o: [] for o in probe.outputs}
    for _ in range(_POINTS):
        point = rng.getstate()
        s, inputs = _instance(factory, rng)
        s.exit_initialization_mode()
        base = s.get_real(s.outputs)
        for i, u in inputs.items():
            for d in _deltas(u):
                s.set_real([i], [u + d])
                _mark(feed, s.outputs, base, s.get_real(s.outputs), i)
            s.set_real([i], [u])
        for i, u in inputs.items():  # at initialisation: a fresh instance per change
            for d in _deltas(u):
                rng.setstate(point)
                t, _ = _instance(factory, rng)
                t.set_real([i], [u + d])
                t.exit_initialization_mode()
                _mark(init, t.outputs, base, t.get_real(t.outputs), i)
        rng.setstate(point)
        rng.random()
    for deps in (feed, init):  # outputs computed from others share their dependencies
        for name, sources in probe.dependency_aliases.items():
            o = probe.vr[name]
            deps[o] = sorted(set(deps[o]).union(*(deps[probe.vr[n]] for n in sources)))
    return feed, init


def _deltas(u: float) -> tuple[float, float, float]:
    scale = 1.0 + abs(u)
    return (1e-4 * scale, 10.0 * scale, -10.0 * scale)


def _mark(deps: Structure, outputs: list[int], base: list[float], now: list[float], i: int) -> None:
    for o, a, b in zip(outputs, base, now, strict=True):
        if a != b and not (a != a and b != b) and i not in deps[o]:
            deps[o].append(i)
            deps[o].sort()
