"""Deprecated: :mod:`cosim.engine.stepping` holds what this module held (``FixedStep``, ``StepDoubling``, their
protocol, now ``Stepping``, and ``refusals``), and :mod:`cosim.engine.schemes` the algorithms' names; importing from
here warns and gives the same objects."""

from __future__ import annotations

from .._lazy import moved

__getattr__ = moved(__name__, {
    "Algorithm": "cosim.engine.stepping.Stepping", "FixedStep": "cosim.engine.stepping.FixedStep",
    "StepDoubling": "cosim.engine.stepping.StepDoubling", "Stateful": "cosim.engine.stepping.Stateful",
    "Outputs": "cosim.engine.stepping.Outputs", "refusals": "cosim.engine.stepping.refusals",
    "algorithm_for": "cosim.engine.stepping.stepping_for", "stepping_for": "cosim.engine.stepping.stepping_class",
    "ALGORITHMS": "cosim.engine.schemes.ALGORITHMS"})
