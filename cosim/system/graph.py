"""The dependency graph of a system: the order in which its components step and initialise, and its loops.

The graph's nodes are ``comp.var`` names; its edges are the connections and, inside each FMU, the
dependencies of its outputs on its inputs as the model description declares them (all inputs
where it declares none). :func:`step_order` gives the Gauss-Seidel order of the components,
:func:`init_order` the order in which initialisation propagates the connections, and
:func:`algebraic_loop` a cycle of direct dependencies, if there is one.
"""

from __future__ import annotations

from typing import Any

from ..errors import Problem, SystemCheckError
from .model import Connection, System

__all__ = ["algebraic_loop", "init_order", "step_order"]


def _loop_error(what: str, cycle: list[str]) -> SystemCheckError:
    return SystemCheckError([Problem("error", cycle[0].split(".")[0], "",
                                     f"algebraic loop {what}: " + " -> ".join(cycle + [cycle[0]]))])


def _dependencies(md, initial: bool) -> dict[str, list[str]]:
    """Output name -> input names it depends on (all inputs when the FMU does not say)."""
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    unknowns = md.initialUnknowns if initial else md.outputs
    out = {v.name: list(inputs) for v in md.modelVariables if v.causality == "output"}
    for u in unknowns:
        if u.variable.causality != "output":
            continue
        if u.dependencies is not None:
            out[u.variable.name] = [d.name for d in u.dependencies if d.causality == "input"]
    return out


def _graph(system: System, mds: dict[str, Any], initial: bool) -> dict[str, list[str]]:
    edges: dict[str, list[str]] = {}
    for name, md in mds.items():
        for out, ins in _dependencies(md, initial).items():
            for i in ins:
                edges.setdefault(f"{name}.{i}", []).append(f"{name}.{out}")
    for c in system.connections:
        edges.setdefault(f"{c.src}.{c.src_var}", []).append(f"{c.dst}.{c.dst_var}")
    return edges


def _topological(edges: dict[str, list[str]]) -> tuple[list[str], list[str]]:
    """``(order, cycle)``: a topological order of the nodes, or a cycle when there is one."""
    nodes = set(edges) | {b for bs in edges.values() for b in bs}
    state: dict[str, int] = {}
    order: list[str] = []
    for root in sorted(nodes):
        if state.get(root):
            continue
        stack = [(root, iter(edges.get(root, ())))]
        path = [root]
        state[root] = 1
        while stack:
            node, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                stack.pop()
                path.pop()
                state[node] = 2
                order.append(node)
            elif state.get(nxt) == 1:
                return [], path[path.index(nxt):]
            elif not state.get(nxt):
                state[nxt] = 1
                path.append(nxt)
                stack.append((nxt, iter(edges.get(nxt, ()))))
    order.reverse()
    return order, []


def algebraic_loop(system: System, mds: dict[str, Any]) -> list[str]:
    """A cycle of direct dependencies (``comp.var`` names) while stepping or initialising, if any."""
    for initial in (False, True):
        _, cycle = _topological(_graph(system, mds, initial))
        if cycle:
            return cycle
    return []


def step_order(system: System, mds: dict[str, Any]) -> list[str]:
    """Gauss-Seidel order: a component steps after the sources of its direct-feedthrough inputs."""
    used = {(c.src, c.src_var) for c in system.connections}
    # an input constrains the order only through outputs that are connected onwards
    feed = {n: {i for out, ins in _dependencies(md, False).items() if (n, out) in used for i in ins}
            for n, md in mds.items()}
    edges: dict[str, list[str]] = {n: [] for n in system.components}
    for c in system.connections:
        if c.dst_var in feed.get(c.dst, ()) and c.src != c.dst:
            edges[c.src].append(c.dst)
    order, cycle = _topological(edges)
    if cycle:
        raise _loop_error("between components", cycle)
    rank = {n: i for i, n in enumerate(system.components)}
    # stable: among components free to go, keep the system's order
    placed: list[str] = []
    pending = list(order)
    while pending:
        ready = [n for n in pending if all(n not in edges[m] for m in pending if m != n)]
        pick = min(ready, key=rank.__getitem__)
        placed.append(pick)
        pending.remove(pick)
    return placed


def init_order(system: System, mds: dict[str, Any]) -> list[Connection]:
    """Connections in the order initialisation must propagate them (initial dependencies)."""
    order, cycle = _topological(_graph(system, mds, True))
    if cycle:
        raise _loop_error("at initialisation", cycle)
    rank = {n: i for i, n in enumerate(order)}
    return sorted(system.connections, key=lambda c: rank.get(f"{c.dst}.{c.dst_var}", 0))
