"""Deprecated: :mod:`cosim.analysis.fmu_linear` holds the linearisation of FMUs, which is not the quadrotor's own;
importing from here warns and gives the same functions."""

from __future__ import annotations

import warnings

from ..analysis import fmu_linear as _moved

_NAMES = ("Identified", "identify_fmu", "interface_states", "linearize_fmu")


def __getattr__(name: str) -> object:
    if name in _NAMES:
        warnings.warn(f"cosim.quadrotor.fmu_linear.{name} is deprecated: import it from cosim.analysis.fmu_linear",
                      DeprecationWarning, stacklevel=2)
        return getattr(_moved, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
