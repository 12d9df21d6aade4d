"""The kind of value a variable moves as, the same for FMI 2.0 and FMI 3.0 variables.

The engine knows four kinds, named as FMI 2.0 names its types: ``Real``, ``Integer``, ``Boolean`` and
``String``, with ``Enumeration`` moved as an ``Integer``. An FMI 3.0 variable's type maps onto them:
Float64 and Float32 are ``Real``, the eight integer types ``Integer``. fmpy's model description is
left as it is (its variables have a ``type`` of their own version); :func:`kind` reads it.
"""

from __future__ import annotations

from typing import Any

__all__ = ["FMI3_KINDS", "kind", "transfer_type", "unsupported"]

FMI3_KINDS = {"Float64": "Real", "Float32": "Real", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
              "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer", "UInt64": "Integer"}


def kind(var: Any) -> str:
    """``Real``, ``Integer``, ``Boolean``, ``String`` or ``Enumeration``; for a variable the engine cannot
    move (an FMI 3.0 array, Binary or Clock), its type with the array's dimensions (``Float64[3]``)."""
    if getattr(var, "dimensions", None):
        return f"{var.type}[{'x'.join(_size(d) for d in var.dimensions)}]"
    return FMI3_KINDS.get(var.type, var.type)


def transfer_type(var: Any) -> str:
    """The kind a variable's value moves as in a connection: :func:`kind`, with enumerations as Integer."""
    k = kind(var)
    return "Integer" if k == "Enumeration" else k


def unsupported(var: Any) -> str:
    """Why the engine cannot connect, record or set ``var``, in words; empty when it can."""
    if getattr(var, "dimensions", None):
        sizes = "x".join(_size(d) for d in var.dimensions)
        return f"an FMI 3.0 array ({var.type}, dimensions {sizes}); only scalar variables are supported"
    if var.type in ("Binary", "Clock"):
        return f"an FMI 3.0 {var.type} variable; only Float, Int, Boolean, String and enumeration variables are"
    return ""


def _size(dimension: Any) -> str:
    return str(dimension.start) if getattr(dimension, "start", None) is not None else "?"
