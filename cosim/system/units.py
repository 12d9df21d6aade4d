"""Units of connectors as FMI 2.0 and SSP 1.0 define them, and the conversion on each connection.

A connector's unit is the SSD connector's ``unit`` where the system gives one, else the FMU
variable's ``unit``, else the unit of its ``declaredType``. Its definition comes from the SSD's
``ssd:Units`` first, then from the FMU's ``UnitDefinitions``: exponents of the SI base units, a
factor and an offset (a value ``v`` is ``factor * v + offset`` in SI). A unit named but defined
nowhere is known by its name only.

On a connection (:func:`connection_scale`):

=====================================  ==========================================================
both sides the same unit               copied as is
same dimension, other factor or offset converted: ``dst = f * src + o``, f and o computed once
one side without a unit                copied as is, with a warning
different dimensions                   refused
an ``ssc:LinearTransformation``        applied as given (``dst = factor * src + offset``); no unit
                                       conversion on top of it
=====================================  ==========================================================
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Any

__all__ = ["BASE_UNITS", "Scale", "Unit", "connection_scale", "connector_unit", "fmu_units"]

BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Unit:
    """A unit: its name and, when defined, its SI base-unit exponents, factor and offset."""

    name: str
    exponents: tuple[int, ...] | None = None  # in the order of BASE_UNITS; None: defined nowhere
    factor: float = 1.0
    offset: float = 0.0

    def same_dimension(self, other: Unit) -> bool:
        """Equal base-unit exponents (both defined), or, where one is defined nowhere, the same name."""
        if self.exponents is None or other.exponents is None:
            return self.name == other.name
        return self.exponents == other.exponents


@dataclass(frozen=True)
class Scale:
    """How a connection moves its value: ``dst = factor * src + offset``, and why (one line)."""

    kind: str  # "same", "convert", "transform", "unitless" or "mismatch"
    factor: float = 1.0
    offset: float = 0.0
    text: str = ""

    @property
    def identity(self) -> bool:
        return self.factor == 1.0 and self.offset == 0.0


_DEFINED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # model description -> its units


def fmu_units(md: Any) -> dict[str, Unit]:
    """The units an FMU defines (fmpy's model description; read once per description, do not change).

    Remembered while the description lives, not longer: a long-lived process reads a new
    description for every session.
    """
    found = _DEFINED.get(md)
    if found is None:
        found = _DEFINED[md] = _read_units(md)
    return found


def _read_units(md: Any) -> dict[str, Unit]:
    out = {}
    for u in getattr(md, "unitDefinitions", None) or []:
        b = u.baseUnit
        if b is None:
            out[u.name] = Unit(u.name, tuple(0 for _ in BASE_UNITS))
        else:
            out[u.name] = Unit(u.name, tuple(int(getattr(b, k, 0) or 0) for k in BASE_UNITS),
                               float(getattr(b, "factor", 1.0) or 1.0), float(getattr(b, "offset", 0.0) or 0.0))
    return out


def connector_unit(system: Any, comp: str, var: Any, md: Any) -> Unit | None:
    """The unit of ``comp.var`` in ``system`` (see the module docstring), or ``None`` for no unit."""
    name = system.connector_units.get((comp, var.name)) or getattr(var, "unit", None)
    if not name and getattr(var, "declaredType", None) is not None:
        name = getattr(var.declaredType, "unit", None)
    if not name:
        return None
    return system.units.get(name) or fmu_units(md).get(name) or Unit(name)


def _describe(u: Unit | None) -> str:
    return u.name if u is not None else "no unit"


def connection_scale(src: Unit | None, dst: Unit | None, transform: tuple[float, float] | None = None) -> Scale:
    """The :class:`Scale` of a Real connection from a connector of unit ``src`` to one of unit ``dst``."""
    if transform is not None:
        f, o = transform
        return Scale("transform", f, o, f"linear transformation dst = {f:g} * src + {o:g} "
                                        f"({_describe(src)} to {_describe(dst)})")
    if src is None or dst is None:
        if src is None and dst is None:
            return Scale("same")
        return Scale("unitless", text=f"{_describe(src)} to {_describe(dst)}: connected as is")
    if src.name == dst.name:
        return Scale("same")
    if src.exponents is None or dst.exponents is None:  # different names, at least one defined nowhere
        return Scale("mismatch", text=f"{src.name} to {dst.name}: no definition to convert by")
    if not src.same_dimension(dst):
        return Scale("mismatch", text=f"{src.name} to {dst.name}: different dimensions")
    factor = src.factor / dst.factor
    offset = (src.offset - dst.offset) / dst.factor
    if math.isclose(factor, 1.0, rel_tol=1e-15) and offset == 0.0:
        return Scale("same")
    return Scale("convert", factor, offset, f"converted from {src.name} to {dst.name} "
                                            f"(x {factor:.12g}" + (f" + {offset:.12g})" if offset else ")"))
