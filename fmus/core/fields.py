"""Declared parameters: unit, description and admissible range on every dataclass field.

The metadata written by :func:`param` is read by :func:`validate` (called by every parameter
dataclass after construction), by the command line (``--set comp.name=value``) and, later, by
the FMU builders, which turn it into FMI units, descriptions and ``min``/``max`` attributes.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Iterable, Mapping
from typing import Any

__all__ = ["check_range", "coerce", "describe", "field_names", "param", "parse_bool", "validate", "with_changes"]


def param(
    default: Any,
    unit: str,
    description: str,
    *,
    gt: float | None = None,
    ge: float | None = None,
    le: float | None = None,
    choices: Iterable[str] | None = None,
) -> Any:
    """Declare a parameter field.

    Parameters
    ----------
    default
        Default value (the paper's value where it gives one).
    unit
        Unit as a string: SI (``"kg"``, ``"1"`` for dimensionless) except for rotor speeds, in rpm
        (``"N/rpm2"``).
    description
        One line saying what the parameter is.
    gt, ge, le
        Admissible range: strictly greater than, greater or equal, less or equal.
    choices
        For string parameters, the admissible values.
    """
    meta = {"unit": unit, "description": description, "gt": gt, "ge": ge, "le": le,
            "choices": tuple(choices) if choices is not None else None}
    return dataclasses.field(default=default, metadata=meta)


def describe(obj_or_cls: Any) -> dict[str, dict[str, Any]]:
    """Return ``{name: metadata}`` for every declared field, with ``type`` and ``default`` added.

    The metadata of a class is made once; each call returns a copy of it.
    """
    cls = obj_or_cls if isinstance(obj_or_cls, type) else type(obj_or_cls)
    return {name: dict(meta) for name, meta in _described(cls).items()}


def field_names(cls: type) -> frozenset[str]:
    """The names of the declared fields of a parameter dataclass."""
    return frozenset(_described(cls))


@functools.cache
def _described(cls: type) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for f in dataclasses.fields(cls):
        meta = dict(f.metadata)
        meta["type"] = type(f.default)
        meta["default"] = f.default
        out[f.name] = meta
    return out


def check_range(where: str, value: float, unit: str = "", *, gt: float | None = None, ge: float | None = None,
                le: float | None = None) -> None:
    """The one range check of the project: parameter dataclasses, the FMU slaves and the master's values.

    Raises
    ------
    ValueError
        ``"<where> is invalid: expected a finite number"`` or ``"... expected > 0 kg"`` (the bounds
        that fail, joined by "and"), ``where`` naming the parameter and the value.
    """
    if not math.isfinite(value):
        raise ValueError(f"{where} is invalid: expected a finite number")
    bounds = [(op, b) for op, b in ((">", gt), (">=", ge), ("<=", le)) if b is not None]
    if not all(value > b if op == ">" else value >= b if op == ">=" else value <= b for op, b in bounds):
        bounds = [f"{op} {b:g}" for op, b in bounds]
        raise ValueError(f"{where} is invalid: expected {' and '.join(bounds)} {unit}".rstrip())


def parse_bool(text: Any) -> bool:
    """``true/false``, ``1/0``, ``yes/no``, ``on/off`` (any case) as a bool; a bool as itself.

    Raises
    ------
    ValueError
        ``"<text> is not a boolean (true/false)"``.
    """
    if isinstance(text, bool):
        return text
    low = str(text).strip().lower()
    if low in ("1", "true", "yes", "on"):
        return True
    if low in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"{text!r} is not a boolean (true/false)")


def validate(obj: Any) -> None:
    """Check every declared field of a parameter dataclass instance.

    Raises
    ------
    ValueError
        Naming the class, the parameter, the value, its unit and what was expected.
    """
    cls = type(obj)
    for name, meta in _described(cls).items():
        value, kind = getattr(obj, name), meta["type"]
        if kind is bool:
            if not isinstance(value, bool):
                raise ValueError(f"{_where(cls.__name__, name, value, meta)} is invalid: expected a boolean")
        elif kind is str:
            choices = meta.get("choices")
            if not isinstance(value, str) or (choices and value not in choices):
                raise ValueError(f"{_where(cls.__name__, name, value, meta)} is invalid: expected one of "
                                 f"{', '.join(choices or ())}")
        elif kind is int and (isinstance(value, bool) or not isinstance(value, int)):
            raise ValueError(f"{_where(cls.__name__, name, value, meta)} is invalid: expected an integer")
        elif isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{_where(cls.__name__, name, value, meta)} is invalid: expected a real number")
        else:
            gt, ge, le = meta.get("gt"), meta.get("ge"), meta.get("le")
            if not (math.isfinite(value) and (gt is None or value > gt) and (ge is None or value >= ge)
                    and (le is None or value <= le)):  # the message is made only for a value that fails
                check_range(_where(cls.__name__, name, value, meta), value, meta.get("unit", ""), gt=gt, ge=ge,
                            le=le)


def _where(cls: str, name: str, value: Any, meta: Any) -> str:
    return f"{cls}.{name} = {value!r} {meta.get('unit', '')}".rstrip()


def coerce(cls: Any, name: str, text: str) -> Any:
    """Convert the text form of a parameter value (from a command line) to the field's type.

    Raises
    ------
    KeyError
        If ``cls`` has no parameter ``name`` (the message lists the known ones).
    ValueError
        If ``text`` cannot be read as the field's type.
    """
    fields = _described(cls)
    if name not in fields:
        known = ", ".join(sorted(fields))
        raise KeyError(f"{cls.__name__} has no parameter {name!r}; known parameters: {known}")
    kind = fields[name]["type"]
    if kind is bool:
        try:
            return parse_bool(text)
        except ValueError as exc:
            raise ValueError(f"{cls.__name__}.{name}: {exc}") from None
    if kind is str:
        return text
    if kind is int:
        try:
            return int(text)
        except ValueError:
            raise ValueError(f"{cls.__name__}.{name}: {text!r} is not an integer") from None
    try:
        return float(text)
    except ValueError:
        unit = fields[name]["unit"]
        raise ValueError(f"{cls.__name__}.{name}: {text!r} is not a number (unit {unit})") from None


def with_changes(obj: Any, changes: Mapping[str, str]) -> Any:
    """Return a copy of a parameter dataclass with text-valued ``changes`` applied and validated."""
    values = {name: coerce(type(obj), name, text) for name, text in changes.items()}
    return dataclasses.replace(obj, **values)
