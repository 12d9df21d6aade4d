"""The transfer plan of a run: preallocated ports for each component and the copies between them.

Values move element by element: an FMI 3.0 array of 3 values is three consecutive places of a
port's buffer (:attr:`cosim.fmi.ports.Port.offsets`), and a connection between two arrays copies
all of them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

from ..fmi.kinds import element_names, transfer_type, unrecordable
from ..fmi.kinds import kind as value_kind
from ..fmi.ports import Port
from ..observe.recorder import picker
from ..system.model import Connection, System
from ..system.units import Scale
from .selection import recorded_columns

__all__ = ["Link", "Plan", "Transfer"]

_PORT_KINDS = ("Real", "Integer", "Boolean")


class Transfer(NamedTuple):
    """One value a connection moves into a component's input port: from ``place`` of the port of ``src``'s outputs to
    ``into`` of the input port, as ``factor * value + offset``."""

    into: int
    src: str
    place: int
    factor: float
    offset: float

    @property
    def plain(self) -> bool:
        """Whether the value moves as it is (a slice copy), not scaled."""
        return self.factor == 1.0 and self.offset == 0.0


class Link(NamedTuple):
    """One value a Real connection carries, as :meth:`Plan.puller` moves it: ``dst[i] = factor * src[j] + offset``.
    The step's path holds it as a plain tuple of these fields in this order (see ``Plan.scaled``)."""

    dst: memoryview
    i: int
    src: memoryview
    j: int
    factor: float
    offset: float

    @property
    def plain(self) -> bool:
        """Whether the value moves as it is."""
        return self.factor == 1.0 and self.offset == 0.0


class Plan:
    """Preallocated ports and the transfers between them.

    Real values move as slices of memoryviews where a connection copies them as they are, and one
    by one as ``f * value + o`` where units or a linear transformation scale them (``scales``,
    computed once). Integer and Boolean values move through ports of their own; strings one by one.
    A component's outputs are read by :meth:`getter`, its inputs written by :meth:`puller`.

    Every Real output is *watched*: read after every step, whatever is recorded, for the non-finite
    guard and the observers (:meth:`row`, :attr:`columns`). The recorded values of other types are
    read after every step too (:meth:`others`), so that the results can keep the last sample of a
    run that ends between two rows.

    Parameters
    ----------
    system : System
        The connections.
    comps : dict
        The instantiated components by name (:class:`~cosim.fmi.FmuComponent`, or anything with
        its ``md``, ``variables``, ``port``, ``values_port``, ``get_value`` and ``set_value``).
    record : list of str or None
        What to record (:func:`~cosim.engine.selection.recorded_columns`); ``None`` for every output
        but ``der_*``.
    scales : dict
        How each Real connection scales its value (units, linear transformations).

    Raises
    ------
    SystemCheckError
        A variable to record that does not exist or cannot be read.
    """

    def __init__(self, system: System, comps: dict[str, Any], record: list[str] | None,
                 scales: dict[Connection, Scale]) -> None:
        self.comps = comps
        self.recorded = recorded_columns(comps, record)
        recorded_vars: dict[str, dict[str, list[str]]] = {n: {"Real": [], "other": []} for n in comps}
        for col in self.recorded:
            names = recorded_vars[col.comp]["Real" if col.kind == "Real" else "other"]
            if col.var not in names:
                names.append(col.var)
        watched = {n: [v.name for v in c.md.modelVariables if v.causality == "output" and value_kind(v) == "Real"
                       and not unrecordable(v)] for n, c in comps.items()}
        for n in comps:
            watched[n] += [v for v in recorded_vars[n]["Real"] if v not in watched[n]]
        by_type: dict[str, list[Connection]] = {}
        for c in system.connections:
            by_type.setdefault(transfer_type(comps[c.src].variables[c.src_var]), []).append(c)
        self.out: dict[str, dict[str, Port]] = {n: {} for n in comps}
        self.inp: dict[str, dict[str, Port]] = {n: {} for n in comps}
        transfers: dict[str, dict[str, list[Transfer]]] = {n: {} for n in comps}
        self._links: dict[Connection, list[Link]] = {}
        for kind in _PORT_KINDS:
            conns = by_type.get(kind, [])
            outputs = {n: list(watched[n]) if kind == "Real" else [] for n in comps}
            inputs: dict[str, list[str]] = {n: [] for n in comps}
            for c in conns:
                if c.src_var not in outputs[c.src]:
                    outputs[c.src].append(c.src_var)
                inputs[c.dst].append(c.dst_var)
            for n, names in inputs.items():  # in value-reference order: a slave can take them as one slice
                names.sort(key=lambda v, comp=comps[n]: comp.variables[v].valueReference)
            for n in comps:
                if outputs[n] or kind == "Real":
                    self.out[n][kind] = comps[n].port(outputs[n], kind, "get")
                if inputs[n] or kind == "Real":
                    self.inp[n][kind] = comps[n].port(inputs[n], kind, "set")
            for c in conns:
                scale = scales.get(c)
                f, o = (scale.factor, scale.offset) if scale is not None else (1.0, 0.0)
                (i, size), (j, _) = self.inp[c.dst][kind].offsets[c.dst_var], self.out[c.src][kind].offsets[c.src_var]
                transfers[c.dst].setdefault(kind, []).extend(Transfer(i + e, c.src, j + e, f, o) for e in range(size))
                if kind == "Real":
                    self._links[c] = [Link(self.inp[c.dst][kind].view, i + e, self.out[c.src][kind].view, j + e, f, o)
                                      for e in range(size)]
        # what is recorded but not a Real: read exactly, whatever its type and width, for the results only
        self.reads = {n: comps[n].values_port(recorded_vars[n]["other"]) for n in comps if recorded_vars[n]["other"]}
        self.strings = {n: [(c.dst_var, comps[c.src], c.src_var) for c in by_type.get("String", []) if c.dst == n]
                        for n in comps}
        self.copies = {n: self._runs(n, "Real", sorted(t for t in transfers[n].get("Real", []) if t.plain))
                       for n in comps}
        # plain tuples, unpacked on every step: a named tuple's unpacking took 82 ns against 13 ns (timeit, 3.11)
        self.scaled = {n: [tuple(link) for c in by_type.get("Real", []) if c.dst == n for link in self._links[c]
                           if not link.plain] for n in comps}
        self.discrete = {n: [(self.inp[n][k], self._runs(n, k, sorted(transfers[n][k]))) for k in ("Integer", "Boolean")
                             if k in transfers[n]] for n in comps}
        self._connected = sorted({(t.src, t.place) for n in comps for t in transfers[n].get("Real", [])})
        self._connected_views = [(self.out[src]["Real"].view, j) for src, j in self._connected]
        heads = {n: sum(self.out[n]["Real"].offsets[v][1] for v in watched[n]) for n in comps}
        self.columns = [f"{n}.{e}" for n in comps for v in watched[n] for e in element_names(v, comps[n].variables[v])]
        self.drivers = {f"{c.dst}.{c.dst_var}": (f"{c.src}.{c.src_var}", self._links[c][0].factor,
                                                  self._links[c][0].offset)
                        for c in by_type.get("Real", []) if len(self._links[c]) == 1}
        """Each connected Real scalar input ``comp.var``: the watched column that drives it, and the connection's
        ``(factor, offset)``: the input's value is ``factor * column + offset`` (an observer's ``drivers``)."""
        # the watched outputs come first in each Real port: a row is the head of every port
        self._heads = [self.out[n]["Real"].view[:heads[n]] for n in comps if heads[n]]
        self._others, self.other_columns = self._other_sources()
        self.recorded_columns = [c.name for c in self.recorded]
        self.recorded_kinds = [c.kind for c in self.recorded]
        self.pick = self._picker()

    def _runs(self, name: str, kind: str, transfers: list[Transfer]) -> list[tuple[memoryview, memoryview]]:
        """Group ``name``'s transfers (sorted) into runs of consecutive inputs fed by consecutive outputs.

        Each run is a pair of memoryviews (destination, source): one slice assignment copies it.
        """
        runs: list[tuple[Transfer, int]] = []  # the run's first transfer and its length
        for t in transfers:
            if runs:
                first, n = runs[-1]
                if first.src == t.src and first.into + n == t.into and first.place + n == t.place:
                    runs[-1] = (first, n + 1)
                    continue
            runs.append((t, 1))
        dst = self.inp[name][kind].view
        return [(dst[t.into:t.into + n], self.out[t.src][kind].view[t.place:t.place + n]) for t, n in runs]

    def _other_sources(self) -> tuple[list[tuple[Any, int]], list[str]]:
        """Where each recorded value that is not Real is read: ``(values port, index)``."""
        sources, names = [], []
        for col in self.recorded:
            if col.kind != "Real":
                port = self.reads[col.comp]
                sources.append((port, port.offsets[col.var][0] + col.element))
                names.append(col.name)
        return sources, names

    def _picker(self) -> Callable[[Sequence[Any], Sequence[Any]], Sequence[Any]] | None:
        """``pick(row, others)``: the recorded values in order; ``None`` when they are the row itself."""
        place = {name: i for i, name in enumerate(self.columns)}
        place |= {name: len(self.columns) + i for i, name in enumerate(self.other_columns)}
        picks = [place[name] for name in self.recorded_columns]
        if picks == list(range(len(self.columns))) and not self.other_columns:
            return None
        get = picker(picks)
        if not self.other_columns:
            return lambda row, others: get(row)
        return lambda row, others: get(list(row) + list(others))

    def links(self, connection: Connection) -> list[Link]:
        """Each value the Real ``connection`` carries (:class:`Link`)."""
        return self._links[connection]

    def others(self) -> list[Any]:
        """The recorded values that are not Real, in the order of :attr:`other_columns` (as last read)."""
        return [port.values[i] for port, i in self._others]

    def puller(self, name: str) -> Callable[[], None]:
        """``pull()``: copy the connected outputs into ``name``'s input buffers and set them."""
        copies, send = self.copies[name], self.inp[name]["Real"].transfer
        scaled, discrete, strings = self.scaled[name], self.discrete[name], self.strings[name]
        if not (scaled or discrete or strings):  # the common case: plain copies only
            def pull() -> None:
                for dst, src in copies:
                    dst[:] = src
                send()

            return pull
        comp = self.comps[name]

        def pull_all() -> None:
            for dst, src in copies:
                dst[:] = src
            for dst, i, src, j, f, o in scaled:
                dst[i] = f * src[j] + o
            send()
            for port, runs in discrete:
                for dst, src in runs:
                    dst[:] = src
                port.transfer()
            for var, source, src_var in strings:
                comp.set_value(var, source.get_value(src_var))

        return pull_all

    def getter(self, name: str) -> Callable[[], None]:
        """``get()``: read ``name``'s connected and recorded outputs, of every type."""
        ports = [p.transfer for p in self.out[name].values()] + ([self.reads[name].transfer] if name in self.reads
                                                                 else [])
        if len(ports) == 1:
            return ports[0]

        def get() -> None:
            for transfer in ports:
                transfer()

        return get

    def reads_more(self, name: str) -> bool:
        """Whether ``name``'s :meth:`getter` reads more than its Real outputs."""
        return len(self.out[name]) > 1 or name in self.reads

    def connected(self) -> list[float]:
        """The values of the Real outputs that feed a connection (what a step's error is measured on)."""
        return [view[j] for view, j in self._connected_views]

    def snapshot(self) -> list[bytes]:
        """The values of every output port, to put back with :meth:`restore` (a rolled-back step)."""
        return [memoryview(port.values).cast("B").tobytes() for ports in self.out.values() for port in ports.values()]

    def restore(self, snapshot: list[bytes]) -> None:
        """Put back the output values of a :meth:`snapshot`."""
        ports = [port for ports in self.out.values() for port in ports.values()]
        for port, saved in zip(ports, snapshot, strict=True):
            memoryview(port.values).cast("B")[:] = saved

    def row(self) -> list[float]:
        """The watched values, in the order of :attr:`columns`."""
        out: list[float] = []
        for head in self._heads:
            out += head.tolist()
        return out
