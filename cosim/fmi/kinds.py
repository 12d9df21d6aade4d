"""The kind of value a variable moves as, the same for FMI 2.0 and FMI 3.0 variables, and its shape.

The engine knows four kinds, named as FMI 2.0 names its types: ``Real``, ``Integer``, ``Boolean`` and
``String``, with ``Enumeration`` moved as an ``Integer``. An FMI 3.0 variable's type maps onto them:
Float64 and Float32 are ``Real``, the eight integer types ``Integer``. FMI 3.0's ``Binary`` is a
fifth kind that is recorded (as hex) but not connected. fmpy's model description is left as it is
(its variables have a ``type`` of their own version); :func:`kind` reads it.

An FMI 3.0 variable may be an array of fixed dimensions (:func:`shape`); its elements are named
as FMI 3.0's structured naming convention writes them, row-major and from 1: ``y[1]``, ``y[2]``,
``A[1,2]`` (:func:`element_names`). Dimensions set by a structural parameter are fixed from its value
before a run (:mod:`cosim.fmi.structural`); one that is still open is unsupported.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

__all__ = ["FMI3_KINDS", "element_names", "kind", "shape", "size", "transfer_type", "unrecordable", "unsupported"]

FMI3_KINDS = {"Float64": "Real", "Float32": "Real", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
              "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer", "UInt64": "Integer"}


def kind(var: Any) -> str:
    """``Real``, ``Integer``, ``Boolean``, ``String``, ``Enumeration``, ``Binary`` or ``Clock``."""
    return FMI3_KINDS.get(var.type, var.type)


def transfer_type(var: Any) -> str:
    """The kind a variable's value moves as in a connection: :func:`kind`, with enumerations as Integer."""
    k = kind(var)
    return "Integer" if k == "Enumeration" else k


def _structural(var: Any) -> bool:
    return any(getattr(d, "start", None) is None for d in getattr(var, "dimensions", None) or ())


def shape(var: Any) -> tuple[int, ...]:
    """The fixed dimensions of an array variable, ``()`` for a scalar (see :func:`unsupported` for the others)."""
    dims = getattr(var, "dimensions", None) or ()
    return tuple(int(d.start) for d in dims if getattr(d, "start", None) is not None)


def size(var: Any) -> int:
    """How many values the variable holds: 1 for a scalar, the product of an array's dimensions."""
    return math.prod(shape(var))


def element_names(name: str, var: Any) -> list[str]:
    """``[name]`` for a scalar; ``name[i]`` / ``name[i,j]`` for each element of an array, row-major, from 1."""
    dims = shape(var)
    if not dims:
        return [name]
    return [f"{name}[{','.join(str(i + 1) for i in index)}]" for index in itertools.product(*map(range, dims))]


def _dimensions(var: Any) -> str:
    return "x".join(str(d.start) if getattr(d, "start", None) is not None else f"(value reference {d.valueReference})"
                    for d in var.dimensions)


def unrecordable(var: Any) -> str:
    """Why the engine cannot read or record ``var``, in words; empty when it can."""
    if _structural(var):
        return (f"an FMI 3.0 array whose dimensions ({_dimensions(var)}) are set by a structural parameter "
                "without a usable value")
    if var.type == "Clock":
        return "an FMI 3.0 Clock variable, which has no value to read"
    return ""


def unsupported(var: Any) -> str:
    """Why the engine cannot connect or set ``var``, in words; empty when it can."""
    why = unrecordable(var)
    if why:
        return why
    if var.type == "Binary":
        return "an FMI 3.0 Binary variable; it is recorded, but only Float, Int, Boolean, String and enumeration " \
               "variables are connected or set"
    if var.type == "String" and shape(var):
        return f"an FMI 3.0 String array (dimensions {_dimensions(var)}); only scalar strings are connected or set"
    return ""


def describe_shape(var: Any) -> str:
    """``a scalar`` or ``an array of dimensions 3x2``, for messages."""
    dims = shape(var)
    return "a scalar" if not dims else f"an array of dimensions {'x'.join(map(str, dims))}"
