"""Deprecated: :mod:`cosim.analysis.fmu_linear` holds the linearisation of FMUs, which is not the quadrotor's own;
importing from here warns and gives the same functions."""

from __future__ import annotations

from .._lazy import moved

__getattr__ = moved(__name__, {n: f"cosim.analysis.fmu_linear.{n}"
                               for n in ("Identified", "identify_fmu", "interface_states", "linearize_fmu")})
