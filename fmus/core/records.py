"""Named records of floats that the core's kernels pass between them: one list of names, two forms.

A kernel reads a record by name (``c.m``, ``hd.e1``), never by position. :func:`record` makes, from
one list of field names,

* the class the core's Python code builds and reads: a slotted dataclass, whose attributes Python
  reads about as fast as it unpacks a tuple (a named tuple's attributes cost five times more, which
  on the FMUs' per-step path would be felt);
* its twin for compiled code, ``cls.compiled``: a :func:`collections.namedtuple` of the same fields
  in the same order, which numba compiles to a plain struct (:mod:`cosim.batch.compiled` swaps the
  class for its twin in the compiled kernels, so the same source builds either).

:func:`parameter_values` turns a parameter dataclass into the floats a constants record holds, so that
a field added to a parameter class reaches the kernels as ``c.<field>`` with no other edit.
"""

from __future__ import annotations

import dataclasses
import functools
from collections import namedtuple
from collections.abc import Sequence
from operator import attrgetter
from typing import Any

from .fields import describe

__all__ = ["parameter_names", "parameter_values", "record"]


def record(name: str, fields: Sequence[str], doc: str, module: str) -> type:
    """A record class of float fields ``fields``, with its compiled twin as ``cls.compiled``.

    Parameters
    ----------
    name : str
        The class's name.
    fields : sequence of str
        The field names, in the order of the twin's tuple and of :meth:`values`.
    doc : str
        What the record holds (its docstring).
    module : str
        The defining module's ``__name__`` (for pickling and the docs).

    Returns
    -------
    type
        A slotted dataclass; instances have ``values()``, the fields as a tuple in order.

    Raises
    ------
    ValueError
        If a name repeats.
    """
    fields = tuple(fields)
    if len(set(fields)) != len(fields):
        raise ValueError(f"record {name}: duplicate field names in {fields}")
    getter = attrgetter(*fields)
    cls = dataclasses.make_dataclass(name, [(f, float) for f in fields], slots=True,
                                     namespace={"values": lambda self: getter(self), "__doc__": doc})
    cls.__module__ = module
    cls.compiled = namedtuple(name, fields, module=module)
    cls.compiled.__doc__ = f"The compiled form of :class:`{module}.{name}` (the same fields in order)."
    return cls


def parameter_names(cls: type) -> tuple[str, ...]:
    """The fields of the parameter dataclass ``cls`` in declaration order: the first fields of its constants."""
    return tuple(f.name for f in dataclasses.fields(cls))


def parameter_values(p: Any) -> dict[str, float]:
    """Every field of the parameter dataclass ``p`` as a float, by name.

    A number is itself, a flag 1.0 or 0.0, a choice the index of its value among the field's choices
    (``flap_omega = "mean"`` is 1.0 of ``rms, mean, per_rotor``).
    """
    numbers, flags, choices = _kinds(type(p))
    out = {name: float(getattr(p, name)) for name in numbers}
    for name in flags:
        out[name] = 1.0 if getattr(p, name) else 0.0
    for name, among in choices:
        out[name] = float(among.index(getattr(p, name)))
    return out


@functools.cache
def _kinds(cls: type) -> tuple[tuple[str, ...], tuple[str, ...], tuple[tuple[str, tuple[str, ...]], ...]]:
    """The fields of the parameter class ``cls``, read once: the numbers, the flags, and the choices with theirs."""
    meta = describe(cls)
    return (tuple(n for n, m in meta.items() if m["type"] not in (bool, str)),
            tuple(n for n, m in meta.items() if m["type"] is bool),
            tuple((n, m["choices"]) for n, m in meta.items() if m["type"] is str))
