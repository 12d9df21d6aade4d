"""The engine: runs a system of co-simulation FMUs, once or many times.

* :mod:`~cosim.engine.options` and :mod:`~cosim.engine.grid`: how to run, and the time grid;
* :mod:`~cosim.engine.plan`: the transfers between components;
* :mod:`~cosim.engine.schemes`: the co-simulation algorithms (the calls of a macro step, Gauss-Seidel,
  Jacobi) and their names; :mod:`~cosim.engine.stepping`: how a run steps one over its grid (fixed
  steps, step doubling with :mod:`~cosim.engine.stepcontrol`);
* :mod:`~cosim.engine.wiring`: what the runs take from a system's structure, and initialisation;
* :mod:`~cosim.engine.run`: one run and how it ends; :mod:`~cosim.engine.signals` and
  :mod:`~cosim.engine.watchdog`: interruptions and step timeouts;
* :mod:`~cosim.engine.session`: :class:`Session` (load once, run many times) and :func:`simulate`.

The engine names no signal of any model: what a model adds comes as observers
(:mod:`cosim.observe`).
"""

from .._lazy import exports

_EXPORTS = {"ALGORITHMS": "options", "GENERIC_FIELDS": "options", "RunOptions": "options", "POLICIES": "session",
            "Session": "session", "simulate": "session"}
__all__ = sorted(_EXPORTS)  # imported on first use: the command line's parser needs none of them

__getattr__, __dir__ = exports(__name__, _EXPORTS)
