"""Checks of a system against its FMUs' model descriptions, before the first step.

:func:`check_system` returns a list of :class:`~cosim.errors.Problem` (errors, warnings and notes),
each naming the component and the variable: the connections (ends, causality, types, units), the
unconnected inputs, the algebraic loops (:mod:`cosim.system.graph`) and the parameter values.
"""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable
from typing import Any

from fmus.core.fields import check_range, parse_bool

from ..errors import Problem
from ..fmi.kinds import describe_shape, shape, size, transfer_type, unrecordable, unsupported
from ..fmi.kinds import kind as value_kind
from ..fmi.structural import STRUCTURAL
from .graph import init_loops, loops
from .model import Connection, System
from .units import Scale, connection_scale, connector_unit

__all__ = ["check_system", "coerce_value", "loop_problems", "parameter_problems", "parse_value", "real_scale",
           "setting_problems", "structure_problems"]


def coerce_value(var, value: Any) -> Any:
    """Convert a parameter value (possibly text) to the type of an FMU variable.

    An array takes a sequence, or text of its values separated by spaces or commas, one per element.

    Raises
    ------
    ValueError
        If it does not convert, has the wrong number of values, or a value is a NaN or out of the
        variable's ``min``/``max``.
    """
    why = unsupported(var)
    if why:
        raise ValueError(f"cannot set {var.name}: it is {why}")
    n = size(var)
    if not shape(var):
        return _coerce_one(var, value)
    values = value.replace(",", " ").split() if isinstance(value, str) else list(value)
    if len(values) != n:
        raise ValueError(f"value {value!r}: {var.name} is {describe_shape(var)}: it takes {n} values, not "
                         f"{len(values)}")
    return [_coerce_one(var, v) for v in values]


def parse_value(var, value: Any) -> Any:
    """A parameter value (possibly text) in the type of the FMU variable ``var``, each element of an array, without
    the range check of :func:`coerce_value`; ``ValueError`` where it is not of that type (``'0.7..1.0'`` for a
    Real)."""
    if not shape(var):
        return _parse_one(var, value)
    values = value.replace(",", " ").split() if isinstance(value, str) else list(value)
    return [_parse_one(var, v) for v in values]


def _parse_one(var, value: Any) -> Any:
    kind = value_kind(var)
    if kind == "String":
        return str(value)
    if kind == "Boolean":
        try:
            return parse_bool(value)
        except ValueError as exc:
            raise ValueError(f"value {exc}") from None
    try:
        return float(value) if kind == "Real" else int(str(value).strip())
    except (TypeError, ValueError):
        raise ValueError(f"value {value!r} is not {'a number' if kind == 'Real' else 'an integer'}") from None


def _coerce_one(var, value: Any) -> Any:
    number = _parse_one(var, value)
    if value_kind(var) in ("String", "Boolean"):
        return number
    unit = getattr(var, "unit", None) or ""
    check_range(f"value {number!r} {unit}".rstrip(), number, unit, ge=None if var.min is None else float(var.min),
                le=None if var.max is None else float(var.max))
    return number


def real_scale(system: System, mds: dict[str, Any], c: Connection) -> Scale:
    """How the Real connection ``c`` moves its value (units and linear transformation)."""
    a = next(v for v in mds[c.src].modelVariables if v.name == c.src_var)
    b = next(v for v in mds[c.dst].modelVariables if v.name == c.dst_var)
    return connection_scale(connector_unit(system, c.src, a, mds[c.src]), connector_unit(system, c.dst, b, mds[c.dst]),
                            c.transform)


def check_system(system: System, mds: dict[str, Any]) -> list[Problem]:
    """Every problem of ``system`` given the model descriptions of its components."""
    return structure_problems(system, mds) + parameter_problems(system, mds)


def structure_problems(system: System, mds: dict[str, Any]) -> list[Problem]:
    """The problems of the connections, the unconnected inputs and the algebraic loops (not the parameters)."""
    problems: list[Problem] = []
    variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
    drivers: dict[tuple[str, str], Connection] = {}
    for c in system.connections:
        bad = False
        for comp, var, role in ((c.src, c.src_var, "source"), (c.dst, c.dst_var, "destination")):
            if comp not in variables:
                problems.append(Problem("error", comp, var, f"unknown component in connection {c} "
                                                            f"(components: {', '.join(system.components)})"))
                bad = True
            elif var not in variables[comp]:
                problems.append(Problem("error", comp, var, f"no such variable ({role} of connection {c})"))
                bad = True
        if bad:
            continue
        a, b = variables[c.src][c.src_var], variables[c.dst][c.dst_var]
        refused = [(comp, v, why) for comp, v in ((c.src, a), (c.dst, b)) if (why := unsupported(v))]
        for comp, v, why in refused:
            problems.append(Problem("error", comp, v.name, f"cannot connect {c}: {v.name} is {why}"))
        if refused:
            continue
        if a.causality != "output":
            problems.append(Problem("error", c.src, c.src_var,
                                    f"connection {c} starts at a variable of causality {a.causality}; "
                                    "connections go from an output"))
        if b.causality != "input":
            problems.append(Problem("error", c.dst, c.dst_var,
                                    f"connection {c} ends at a variable of causality {b.causality}; "
                                    "connections go to an input"))
        if shape(a) != shape(b):
            problems.append(Problem("error", c.dst, c.dst_var,
                                    f"cannot connect {c}: {c.src}.{c.src_var} is {describe_shape(a)}, "
                                    f"{c.dst}.{c.dst_var} {describe_shape(b)}"))
        elif transfer_type(a) != transfer_type(b):
            problems.append(Problem("error", c.dst, c.dst_var,
                                    f"type mismatch in {c}: {value_kind(a)} to {value_kind(b)}"))
        elif transfer_type(a) == "Real":
            scale = real_scale(system, mds, c)
            if scale.kind == "mismatch":
                problems.append(Problem("error", c.dst, c.dst_var, f"unit mismatch in {c}: {scale.text}"))
            elif scale.kind == "unitless":
                problems.append(Problem("warning", c.dst, c.dst_var, f"{c}: {scale.text}"))
            elif scale.kind in ("convert", "transform"):
                problems.append(Problem("note", c.dst, c.dst_var, f"{c}: {scale.text}"))
        elif c.transform is not None:
            problems.append(Problem("error", c.dst, c.dst_var,
                                    f"{c}: a linear transformation applies to Real connections, not {value_kind(a)}"))
        key = (c.dst, c.dst_var)
        if key in drivers:
            problems.append(Problem("error", c.dst, c.dst_var,
                                    f"input driven by two sources: {drivers[key]} and {c}"))
        else:
            drivers[key] = c
    for name, vars_ in variables.items():
        for v in vars_.values():
            if v.causality == "input" and (name, v.name) not in drivers:
                given = system.components[name].parameters if name in system.components else {}
                held = (f"the value the system sets, {given[v.name]}" if v.name in given
                        else f"its start value {v.start}")
                problems.append(Problem("warning", name, v.name, f"input not connected; it keeps {held}"))
            elif v.causality == "output" and (why := unrecordable(v)):
                problems.append(Problem("note", name, v.name, f"not recorded: it is {why}"))
    if not any(p.level == "error" for p in problems):
        problems += loop_problems(system, mds)
    return problems


def loop_problems(system: System, mds: dict[str, Any]) -> list[Problem]:
    """A note for each algebraic loop, which the engine solves; an error for one it cannot (a loop that
    is not closed by Real connections alone)."""
    variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
    problems, seen = [], set()
    for loop in loops(system, mds) + init_loops(system, mds):
        if str(loop) in seen:
            continue
        seen.add(str(loop))
        kinds = {transfer_type(variables[c.src][c.src_var]) for c in loop.connections}
        if kinds - {"Real"}:
            problems.append(Problem("error", loop.components[0], "", f"algebraic loop {loop}: it is closed by "
                                    f"{' and '.join(sorted(kinds - {'Real'}))} connections; only loops of Real "
                                    "connections are solved"))
        else:
            problems.append(Problem("note", loop.components[0], "", f"algebraic loop {loop}: Gauss-Seidel solves it "
                                    "by iteration at every communication point; under Jacobi each component sees "
                                    "the others' outputs of the step before; both solve it at initialisation"))
    return problems


def _nearest(name: str, variables: dict[str, Any]) -> list[str]:
    """The settable variables a misspelt ``name`` may mean: the nearest spellings, then those whose description
    has ``name`` as a word (``mass``: the plant's ``m``, "vehicle mass"); three at most."""
    near = difflib.get_close_matches(name, list(variables), n=3)
    word = name.lower()
    described = [n for n, var in variables.items()
                 if word in re.findall(r"[a-z0-9]+", (getattr(var, "description", None) or "").lower())]
    return list(dict.fromkeys(near + described))[:3]


def _settable(variables: dict[str, Any], comp: str, pname: str) -> tuple[Any, Problem | None]:
    """The variable ``pname`` of ``comp`` if a value may be set on it, else the problem."""
    v = variables.get(pname)
    if v is None:
        near = _nearest(pname, {n: var for n, var in variables.items()
                                 if var.causality in ("parameter", STRUCTURAL, "input")})
        hint = f"; did you mean {' or '.join(f'{comp}.{n}' for n in near)}?" if near else ""
        return None, Problem("error", comp, pname, f"no such parameter{hint}")
    if v.causality not in ("parameter", STRUCTURAL, "input"):
        return None, Problem("error", comp, pname, f"cannot be set: its causality is {v.causality}")
    return v, None


def setting_problems(system: System, mds: dict[str, Any], names: Iterable[str]) -> list[Problem]:
    """The problems of the names of settings (``comp.param``), before any value: an unknown component, no
    such parameter, or a variable whose causality cannot be set."""
    problems = []
    for name in names:
        found = system.component_of(name)
        if isinstance(found, Problem):
            problems.append(found)
        elif found in mds:
            _, problem = _settable({v.name: v for v in mds[found].modelVariables}, found, name.partition(".")[2])
            problems += [problem] if problem else []
    return problems


def parameter_problems(system: System, mds: dict[str, Any]) -> list[Problem]:
    """The problems of the parameter values of ``system``: unknown names, causality, type and range."""
    problems: list[Problem] = []
    for name, comp in system.components.items():
        if name not in mds:
            continue
        variables = {v.name: v for v in mds[name].modelVariables}
        for pname, value in comp.parameters.items():
            v, problem = _settable(variables, name, pname)
            if problem is None:
                try:
                    coerce_value(v, value)
                except ValueError as exc:
                    problem = Problem("error", name, pname, str(exc))
            problems += [problem] if problem else []
    return problems
