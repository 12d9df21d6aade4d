"""FMI 3.0 arrays sized by structural parameters, their dimensions fixed from the parameters' values.

An FMI 3.0 array's ``<Dimension valueReference="..."/>`` names a structural parameter (causality
``structuralParameter``, an integer type) whose value is the length of that dimension. :func:`resolve`
fixes every such dimension from the value the system sets, else the parameter's start value, in a copy
of the model description. The engine then sees arrays of fixed dimensions, which it connects, converts,
records one column per element and checks as it does any other.

The FMU is told the values before any other: :meth:`cosim.fmi.fmi3.Fmi3Component.configure` sets the
structural parameters between ``fmi3EnterConfigurationMode`` and ``fmi3ExitConfigurationMode``, as the
standard asks and as fmusim does.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

from ..errors import Problem

__all__ = ["STRUCTURAL", "is_structural", "resolve", "structural_values"]

STRUCTURAL = "structuralParameter"
_CHANGEABLE = ("fixed", "tunable")  # a structural parameter's variabilities that Configuration Mode may change


def is_structural(var: Any) -> bool:
    """Whether ``var`` is a structural parameter."""
    return getattr(var, "causality", None) == STRUCTURAL


def structural_values(variables: Mapping[str, Any], values: Mapping[str, Any]) -> dict[str, Any]:
    """The items of ``values`` (a component's parameters, by name) that set structural parameters."""
    return {n: v for n, v in values.items() if n in variables and is_structural(variables[n])}


def _sizing(md: Any) -> dict[int, tuple[Any, list[str]]]:
    """Per value reference that sizes a dimension: the variable it names and the arrays it sizes."""
    by_vr = {v.valueReference: v for v in md.modelVariables}
    found: dict[int, tuple[Any, list[str]]] = {}
    for v in md.modelVariables:
        for d in getattr(v, "dimensions", None) or ():
            if getattr(d, "start", None) is None:
                entry = found.setdefault(d.valueReference, (by_vr.get(d.valueReference), []))
                if v.name not in entry[1]:
                    entry[1].append(v.name)
    return found


def resolve(md: Any, values: Mapping[str, Any], component: str) -> tuple[Any, list[Problem]]:
    """The model description ``md`` with every dimension fixed, and the problems of the values that size them.

    Parameters
    ----------
    md : fmpy.model_description.ModelDescription
        As :func:`cosim.fmi.loader.inspect_fmu` read it (not changed).
    values : mapping
        The component's parameter values, by name (text or numbers).
    component : str
        Its name in the system, for the problems.

    Returns
    -------
    tuple
        ``md`` itself when no dimension is set by a structural parameter, else a copy whose dimensions
        have their lengths as ``start``; and the problems (a dimension named by a variable that is not a
        structural parameter, a length that is not a whole number >= 0, a structural parameter that
        cannot be changed), each naming the parameter and the arrays it sizes. A dimension with a problem
        keeps no length, and its arrays stay unsupported.
    """
    sizing = _sizing(md)
    if not sizing:
        return md, []
    problems: list[Problem] = []
    lengths: dict[int, int] = {}
    for vr, (var, arrays) in sizing.items():
        sized = f"it sizes {', '.join(arrays)}"
        if var is None:
            problems.append(Problem("error", component, arrays[0], f"a dimension names value reference {vr}, "
                                                                   "which is no variable of the FMU"))
            continue
        if not is_structural(var):
            problems.append(Problem("error", component, var.name, f"{sized}, but its causality is {var.causality}, "
                                                                  f"not {STRUCTURAL}"))
            continue
        given = var.name in values
        if given and var.variability not in _CHANGEABLE:
            problems.append(Problem("error", component, var.name, f"cannot be changed: a structural parameter of "
                                                                  f"variability {var.variability} ({sized})"))
            continue
        raw = values[var.name] if given else var.start
        try:
            length = int(str(raw).strip())
        except (TypeError, ValueError):
            length = -1
        if length < 0:
            problems.append(Problem("error", component, var.name, f"value {raw!r} is not a whole number >= 0, "
                                                                  f"the length of a dimension ({sized})"))
            continue
        lengths[vr] = length
    fixed = copy.deepcopy(md)
    for v in fixed.modelVariables:
        for d in getattr(v, "dimensions", None) or ():
            if getattr(d, "start", None) is None and d.valueReference in lengths:
                d.start = lengths[d.valueReference]
    return fixed, problems
