"""Deprecated: :mod:`cosim.engine.schemes` holds what this module held (``Entry``, ``Scheme``, ``span``), with the
engine's algorithms and their names; importing from here warns and gives the same objects."""

from __future__ import annotations

from .._lazy import moved

__getattr__ = moved(__name__, {n: f"cosim.engine.schemes.{n}" for n in ("Entry", "MacroStep", "Scheme", "SingleStep",
                                                                       "span")})
