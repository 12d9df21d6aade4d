"""The transfer plan of a run: preallocated ports for each component and the copies between them."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import Problem, SystemCheckError
from ..fmi.kinds import kind as value_kind
from ..fmi.kinds import transfer_type
from ..fmi.ports import Port
from ..system.model import Connection, System
from ..system.units import Scale

__all__ = ["Plan"]


class Plan:
    """Preallocated ports and the transfers between them.

    Real values move as slices of memoryviews where a connection copies them as they are, and one
    by one as ``f * value + o`` where units or a linear transformation scale them (``scales``,
    computed once). Integer and Boolean values move through ports of their own; strings one by one.
    A component's outputs are read by :meth:`getter`, its inputs written by :meth:`puller`.

    Parameters
    ----------
    system : System
        The connections.
    comps : dict
        The instantiated components by name (:class:`~cosim.fmi.FmuComponent`, or anything with
        its ``md``, ``variables``, ``port``, ``get_value`` and ``set_value``).
    record : list of str or None
        The ``comp.var`` outputs to record; ``None`` for every Real output but ``der_*``.
    scales : dict
        How each Real connection scales its value (units, linear transformations).

    Raises
    ------
    SystemCheckError
        A variable to record that does not exist or is not Real.
    """

    def __init__(self, system: System, comps: dict[str, Any], record: list[str] | None,
                 scales: dict[Connection, Scale]) -> None:
        self.comps = comps
        # watched: every Real output, read after every step for the non-finite guard and the observers,
        # whatever is recorded; recorded by default: all of them but the der_<state> outputs of the
        # linearisation convention (reading them costs the plant one more derivative, 3 % of a step)
        watched = {n: [v.name for v in c.md.modelVariables if v.causality == "output" and value_kind(v) == "Real"]
                   for n, c in comps.items()}
        recorded: dict[str, list[str]] = {n: [] for n in comps}
        if record is None:
            recorded = {n: [v for v in names if not v.startswith("der_")] for n, names in watched.items()}
        else:
            for name in record:
                comp, _, var = name.partition(".")
                if comp not in comps or var not in comps[comp].variables:
                    raise SystemCheckError([Problem("error", comp, var, "cannot record: no such variable")])
                if value_kind(comps[comp].variables[var]) != "Real":
                    raise SystemCheckError([Problem("error", comp, var, "cannot record: not a Real variable")])
                recorded[comp].append(var)
                if var not in watched[comp]:
                    watched[comp].append(var)
        by_type: dict[str, list[Connection]] = {}
        for c in system.connections:
            by_type.setdefault(transfer_type(comps[c.src].variables[c.src_var]), []).append(c)
        self.out: dict[str, dict[str, Port]] = {n: {} for n in comps}
        self.inp: dict[str, dict[str, Port]] = {n: {} for n in comps}
        transfers: dict[str, dict[str, list]] = {n: {} for n in comps}
        real_outputs: dict[str, list[str]] = {}
        for kind in ("Real", "Integer", "Boolean"):
            conns = by_type.get(kind, [])
            outputs = {n: list(watched[n]) if kind == "Real" else [] for n in comps}
            if kind == "Real":
                real_outputs = outputs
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
                transfers[c.dst].setdefault(kind, []).append(
                    (inputs[c.dst].index(c.dst_var), c.src, outputs[c.src].index(c.src_var), f, o))
        self.strings = {n: [(c.dst_var, comps[c.src], c.src_var) for c in by_type.get("String", []) if c.dst == n]
                        for n in comps}
        self.copies = {n: self._runs(n, "Real", sorted(t for t in transfers[n].get("Real", []) if t[3:] == (1.0, 0.0)))
                       for n in comps}
        self.scaled = {n: [(self.inp[n]["Real"].view, i, self.out[src]["Real"].view, j, f, o)
                           for i, src, j, f, o in transfers[n].get("Real", []) if (f, o) != (1.0, 0.0)] for n in comps}
        self.discrete = {n: [(self.inp[n][k], self._runs(n, k, sorted(transfers[n][k]))) for k in ("Integer", "Boolean")
                             if k in transfers[n]] for n in comps}
        sources = dict.fromkeys((c.src, c.src_var) for c in by_type.get("Real", []))
        self._connected = [(self.out[n]["Real"].view, real_outputs[n].index(v)) for n, v in sources]
        self.columns = [f"{n}.{v}" for n in comps for v in watched[n]]
        self.recorded_columns = [f"{n}.{v}" for n in comps for v in recorded[n]]
        # the watched outputs come first in each Real port: a row is the head of every port
        self._heads = [self.out[n]["Real"].view[:len(watched[n])] for n in comps if watched[n]]

    def _runs(self, name: str, kind: str, transfers: list[tuple]) -> list[tuple[memoryview, memoryview]]:
        """Group ``name``'s transfers into runs of consecutive inputs fed by consecutive outputs.

        Each run is a pair of memoryviews (destination, source): one slice assignment copies it.
        """
        runs: list[list] = []
        for i, src, j, *_ in transfers:
            last = runs[-1] if runs else None
            if last is not None and last[1] == src and last[0] + last[3] == i and last[2] + last[3] == j:
                last[3] += 1
            else:
                runs.append([i, src, j, 1])
        dst = self.inp[name][kind].view
        return [(dst[i:i + n], self.out[src][kind].view[j:j + n]) for i, src, j, n in runs]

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
        ports = [p.transfer for p in self.out[name].values()]
        if len(ports) == 1:
            return ports[0]

        def get() -> None:
            for transfer in ports:
                transfer()

        return get

    def connected(self) -> list[float]:
        """The values of the Real outputs that feed a connection (what a step's error is measured on)."""
        return [view[j] for view, j in self._connected]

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
