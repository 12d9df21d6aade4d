"""The dependency graph of a system: the order in which its components step and initialise, and its loops.

The graph's nodes are ``comp.var`` names; its edges are the connections and, inside each FMU, the
dependencies of its outputs on its inputs as the model description declares them (all inputs
where it declares none). :func:`step_order` gives the Gauss-Seidel order of the components,
:func:`init_order` the order in which initialisation propagates the connections.

An algebraic loop is a cycle of direct dependencies: a strongly connected set of components whose
outputs feed each other's direct-feedthrough inputs (:func:`loops` while stepping,
:func:`init_loops` at initialisation). Its members step one after the other in the order, and the
engine solves it by iteration (:mod:`cosim.engine.loops`); :func:`algebraic_loop` gives one such
cycle for messages.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .model import Connection, System

__all__ = ["Loop", "algebraic_loop", "init_loops", "init_order", "loops", "step_order"]


@dataclass(frozen=True)
class Loop:
    """An algebraic loop: its components (in the system's order), the connections that close it, and
    one cycle through it (``comp.var`` names, for messages)."""

    components: tuple[str, ...]
    connections: tuple[Connection, ...]
    cycle: tuple[str, ...]

    def __str__(self) -> str:
        return " -> ".join(self.cycle + self.cycle[:1])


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


def _sccs(nodes: list[str], edges: dict[str, list[str]]) -> list[list[str]]:
    """The strongly connected components of a graph (Tarjan's algorithm, without recursion), each a
    list of nodes, in an order where every edge between two of them goes from a later to an earlier one."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(edges.get(root, ())))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, it = work[-1]
            nxt = next(it, None)
            if nxt is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    scc = []
                    while True:
                        top = stack.pop()
                        on_stack.discard(top)
                        scc.append(top)
                        if top == node:
                            break
                    out.append(scc)
            elif nxt not in index:
                index[nxt] = low[nxt] = len(index)
                stack.append(nxt)
                on_stack.add(nxt)
                work.append((nxt, iter(edges.get(nxt, ()))))
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
    return out


def _cycle(nodes: set[str], edges: dict[str, list[str]]) -> list[str]:
    """One cycle through a strongly connected set of nodes."""
    inner = {n: [m for m in edges.get(n, ()) if m in nodes] for n in nodes}
    _, cycle = _topological(inner)
    return cycle


def _feed(system: System, mds: dict[str, Any]) -> dict[str, set[str]]:
    """Each component's inputs that an output connected onwards depends on directly."""
    used = {(c.src, c.src_var) for c in system.connections}
    return {n: {i for out, ins in _dependencies(md, False).items() if (n, out) in used for i in ins}
            for n, md in mds.items()}


def _component_edges(system: System, mds: dict[str, Any]) -> tuple[dict[str, list[str]], list[Connection]]:
    """Component -> the components it feeds directly; and the connections that make those edges."""
    feed = _feed(system, mds)
    edges: dict[str, list[str]] = {n: [] for n in system.components}
    direct = []
    for c in system.connections:
        if c.dst_var in feed.get(c.dst, ()):
            edges[c.src].append(c.dst)
            direct.append(c)
    return edges, direct


def loops(system: System, mds: dict[str, Any]) -> list[Loop]:
    """The algebraic loops while stepping: components whose outputs feed each other's direct-feedthrough
    inputs, in the order they step."""
    edges, direct = _component_edges(system, mds)
    graph = _graph(system, mds, False)
    rank = {n: i for i, n in enumerate(system.components)}
    found = []
    for scc in reversed(_sccs(list(system.components), edges)):
        members = set(scc)
        if len(scc) == 1 and scc[0] not in edges[scc[0]]:
            continue
        closing = tuple(c for c in direct if c.src in members and c.dst in members)
        variables = {node for node in graph if node.split(".")[0] in members}
        found.append(Loop(tuple(sorted(scc, key=rank.__getitem__)), closing, tuple(_cycle(variables, graph))))
    return found


def _initial_components(system: System, mds: dict[str, Any]) -> tuple[list[list[str]], list[Loop]]:
    """The strongly connected components of the initial dependencies, in topological order, and the
    loops among them."""
    graph = _graph(system, mds, True)
    nodes = sorted(set(graph) | {b for bs in graph.values() for b in bs})
    sccs = list(reversed(_sccs(nodes, graph)))
    rank = {n: i for i, n in enumerate(system.components)}
    found = []
    for scc in sccs:
        members = set(scc)
        if len(scc) == 1 and scc[0] not in graph.get(scc[0], ()):
            continue
        closing = tuple(c for c in system.connections if f"{c.src}.{c.src_var}" in members
                        and f"{c.dst}.{c.dst_var}" in members)
        comps = sorted({node.split(".")[0] for node in scc}, key=rank.__getitem__)
        found.append(Loop(tuple(comps), closing, tuple(_cycle(members, graph))))
    return sccs, found


def init_loops(system: System, mds: dict[str, Any]) -> list[Loop]:
    """The algebraic loops at initialisation (by the initial dependencies)."""
    return _initial_components(system, mds)[1]


def step_order(system: System, mds: dict[str, Any]) -> list[str]:
    """Gauss-Seidel order: a component steps after the sources of its direct-feedthrough inputs.

    The members of an algebraic loop step one after the other, in the system's order; among the
    components free to go, the system's order is kept.
    """
    edges, _ = _component_edges(system, mds)
    rank = {n: i for i, n in enumerate(system.components)}
    group = {n: i for i, scc in enumerate(_sccs(list(system.components), edges)) for n in scc}
    after: dict[int, set[int]] = {g: set() for g in group.values()}  # group -> the groups it must follow
    for src, dsts in edges.items():
        for dst in dsts:
            if group[src] != group[dst]:
                after[group[dst]].add(group[src])
    members: dict[int, list[str]] = {}
    for n in sorted(group, key=rank.__getitem__):
        members.setdefault(group[n], []).append(n)
    placed: list[str] = []
    done: set[int] = set()
    while len(done) < len(members):
        ready = [g for g in members if g not in done and after[g] <= done]
        pick = min(ready, key=lambda g: rank[members[g][0]])
        placed += members[pick]
        done.add(pick)
    return placed


def init_order(system: System, mds: dict[str, Any]) -> list[Connection | Loop]:
    """Connections in the order initialisation must propagate them (initial dependencies); the
    connections of a loop come as one :class:`Loop`, to be solved together."""
    sccs, found = _initial_components(system, mds)
    in_loop = {c: loop for loop in found for c in loop.connections}
    rank = {node: i for i, scc in enumerate(sccs) for node in scc}  # topological: every edge goes forward
    out: list[Connection | Loop] = []
    # within one component of the graph, what enters a loop goes before the loop is solved
    for c in sorted(system.connections, key=lambda c: (rank.get(f"{c.dst}.{c.dst_var}", 0), c in in_loop)):
        loop = in_loop.get(c)
        if loop is None:
            out.append(c)
        elif loop not in out:
            out.append(loop)
    return out
