"""Deprecated: :mod:`cosim.engine.stepping` holds what this module held (``FixedStep``, ``StepDoubling``, their
protocol, now ``Stepping``, and ``refusals``), and :mod:`cosim.engine.schemes` the algorithms' names; importing from
here warns and gives the same objects."""

from __future__ import annotations

import warnings

from . import schemes as _schemes
from . import stepping as _stepping

_MOVED = {"Algorithm": (_stepping, "Stepping"), "FixedStep": (_stepping, "FixedStep"),
          "StepDoubling": (_stepping, "StepDoubling"), "Stateful": (_stepping, "Stateful"),
          "Outputs": (_stepping, "Outputs"), "refusals": (_stepping, "refusals"),
          "algorithm_for": (_stepping, "stepping_for"), "stepping_for": (_stepping, "stepping_class"),
          "ALGORITHMS": (_schemes, "ALGORITHMS")}


def __getattr__(name: str) -> object:
    if name in _MOVED:
        module, new = _MOVED[name]
        warnings.warn(f"cosim.engine.algorithms.{name} is deprecated: use {module.__name__}.{new}",
                      DeprecationWarning, stacklevel=2)
        return getattr(module, new)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
