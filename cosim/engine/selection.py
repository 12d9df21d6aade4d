"""What a run records: one column per value of every recorded variable, whatever its type.

By default every output of every component is recorded, but the ``der_<state>`` outputs of the
linearisation convention (reading them costs the plant one more derivative, 3 % of a step):
Real (Float64 and Float32), Integer (every integer width, enumerations as their integer), Boolean
(as 0 or 1), String (as quoted CSV text) and FMI 3.0 Binary (as hex). An array has a column per
element, ``c.y[1]``, ``c.y[2]``, ..., as :func:`cosim.fmi.kinds.element_names` names them.

``--record`` names variables (``c.y``: all of its elements) or single elements (``c.y[2]``), of any
causality; their columns come by component, in the system's order, and in the order named within one.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import Problem, SystemCheckError
from ..fmi.kinds import element_names, kind, unrecordable

__all__ = ["Column", "recorded_columns"]

_FORMAT_KIND = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
                "String": "String", "Binary": "Binary"}


@dataclass(frozen=True)
class Column:
    """One recorded value: ``comp.var`` (or ``comp.var[i,j]``) and how it is written."""

    comp: str
    var: str
    element: int  # its place among the variable's values, row-major from 0
    name: str
    kind: str  # Real, Integer, Boolean, String or Binary


def _columns(comp: str, var: Any) -> list[Column]:
    return [Column(comp, var.name, i, f"{comp}.{e}", _FORMAT_KIND[kind(var)])
            for i, e in enumerate(element_names(var.name, var))]


def _default(comp: str, variables: dict[str, Any]) -> list[Column]:
    out = []
    for v in variables.values():
        if v.causality != "output" or unrecordable(v) or kind(v) not in _FORMAT_KIND:
            continue
        if kind(v) == "Real" and v.name.startswith("der_"):
            continue
        out += _columns(comp, v)
    return out


def recorded_columns(comps: dict[str, Any], record: list[str] | None) -> list[Column]:
    """The columns of ``results.csv`` after ``time``, in order.

    Parameters
    ----------
    comps : dict
        The components by name (their ``variables``).
    record : list of str or None
        ``comp.var`` or ``comp.var[i,...]`` names; ``None`` for the default (see the module docstring).

    Raises
    ------
    SystemCheckError
        A name that is no variable or element, or a variable that cannot be read (a Clock, an array
        sized by a structural parameter).
    """
    if record is None:
        return [c for name, comp in comps.items() for c in _default(name, comp.variables)]
    out: list[Column] = []
    for item in record:
        comp, _, rest = item.partition(".")
        var = rest.partition("[")[0]
        variables = comps[comp].variables if comp in comps else {}
        if var not in variables:
            raise SystemCheckError([Problem("error", comp, rest, "cannot record: no such variable")])
        v = variables[var]
        why = unrecordable(v) or ("" if kind(v) in _FORMAT_KIND else f"of type {v.type}")
        if why:
            raise SystemCheckError([Problem("error", comp, var, f"cannot record: {var} is {why}")])
        columns = _columns(comp, v)
        if rest != var:
            columns = [c for c in columns if c.name == item]
            if not columns:
                names = ", ".join(element_names(var, v))
                raise SystemCheckError([Problem("error", comp, rest, f"cannot record: no such element; {var} has "
                                                                     f"{names}")])
        out += [c for c in columns if c not in out]
    rank = {name: i for i, name in enumerate(comps)}
    return sorted(out, key=lambda c: rank[c.comp])  # by component, in the system's order; stable within one
