"""Deprecated: :mod:`cosim.engine.schemes` holds what this module held (``Entry``, ``Scheme``, ``span``), with the
engine's algorithms and their names; importing from here warns and gives the same objects."""

from __future__ import annotations

import warnings

from . import schemes as _schemes

_MOVED = ("Entry", "MacroStep", "Scheme", "SingleStep", "span")


def __getattr__(name: str) -> object:
    if name in _MOVED:
        warnings.warn(f"cosim.engine.schedule.{name} is deprecated: import it from cosim.engine.schemes",
                      DeprecationWarning, stacklevel=2)
        return getattr(_schemes, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
