"""What the runs of a system take from its structure, and the initialisation that uses it.

Initialisation sets the system's parameter values, enters initialisation mode, propagates each
connection in dependency order (so the outputs at ``t0`` are consistent), solving each algebraic
loop of the initial dependencies by iteration (:mod:`cosim.engine.loops`), and leaves it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..errors import LoopNotConverged, OptionsError, RunEnded
from ..fmi.kinds import transfer_type
from ..fmi.structural import structural_values
from ..system.checks import coerce_value, real_scale
from ..system.graph import Loop, init_order, loops, step_order
from ..system.model import Connection, System
from ..system.units import Scale
from .loops import LoopSettings, failure, solve, tear

__all__ = ["Wiring", "initialise"]


@dataclass(frozen=True)
class Wiring:
    """The Gauss-Seidel order, the order of the initial propagation (a loop as one item), how each Real
    connection scales its value, and the algebraic loops while stepping: computed once per system."""

    order: list[str]
    init: list[Connection | Loop]
    scales: dict[Connection, Scale]
    loops: list[Loop]

    @classmethod
    def of(cls, system: System, mds: dict[str, Any]) -> Wiring:
        """The wiring of ``system`` given its components' model descriptions."""
        variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
        scales = {c: real_scale(system, mds, c) for c in system.connections
                  if transfer_type(variables[c.src][c.src_var]) == "Real"}
        return cls(step_order(system, mds), init_order(system, mds), scales, loops(system, mds))

    def check_rates(self, rates: dict[str, int]) -> None:
        """Refuse a rate of its own for a component of an algebraic loop (its members step together).

        Raises
        ------
        OptionsError
            Naming the component, the loop and the rate.
        """
        for loop in self.loops:
            for name in loop.components:
                if rates.get(name, 1) != 1:
                    raise OptionsError(f"{name}: a communication step of {rates[name]} base steps, but it is in the "
                                       f"algebraic loop {loop}, whose components step together at the base step")


def initialise(system: System, comps: dict[str, Any], wiring: Wiring, start: float, stop: float,
               settings: LoopSettings | None = None) -> list[dict]:
    """Set the parameters, initialise every component from ``start`` to ``stop`` [s], propagate the connections.

    ``comps`` are instantiated components by name (their ``set_value``, ``get_value``, ``setup``
    and ``exit_initialization``). Returns, for each loop solved, its cycle, iterations and residual.

    Raises
    ------
    RunEnded
        A loop that did not converge (status ``failed``).
    """
    for name, comp in system.components.items():  # structural parameters first, in Configuration Mode
        variables = comps[name].variables
        structural = structural_values(variables, comp.parameters)
        comps[name].configure({p: coerce_value(variables[p], v) for p, v in structural.items()})
        for pname, value in comp.parameters.items():
            if pname not in structural:
                comps[name].set_value(pname, coerce_value(variables[pname], value))
    for c in comps.values():
        c.setup(start, stop)
    solved = []
    for item in wiring.init:
        if isinstance(item, Loop):
            solved.append(_initial_loop(item, comps, wiring, settings or LoopSettings(), start))
        else:
            comps[item.dst].set_value(item.dst_var, _scaled(wiring, item, comps[item.src].get_value(item.src_var)))
    for c in comps.values():
        c.exit_initialization()
    return solved


def _scaled(wiring: Wiring, conn: Connection, value: Any) -> Any:
    scale = wiring.scales.get(conn)
    if scale is None or scale.identity:
        return value
    if isinstance(value, list):
        return [scale.factor * v + scale.offset for v in value]
    return scale.factor * value + scale.offset


def _initial_loop(loop: Loop, comps: dict[str, Any], wiring: Wiring, settings: LoopSettings, start: float) -> dict:
    """Solve a loop in initialisation mode by setting its inputs and reading its outputs, torn as in a run."""
    def values(comp: str, var: str) -> list[float]:
        value = comps[comp].get_value(var)
        return list(value) if isinstance(value, list) else [value]

    torn, forward = tear(loop.components, loop.connections)
    sizes = [len(values(c.dst, c.dst_var)) for c in torn]

    def g(x: list[float]) -> list[float]:
        at = 0
        for c, n in zip(torn, sizes, strict=True):
            comps[c.dst].set_value(c.dst_var, x[at:at + n] if n > 1 else x[at])
            at += n
        for member in loop.components:
            for c in forward[member]:
                comps[c.dst].set_value(c.dst_var, _scaled(wiring, c, comps[c.src].get_value(c.src_var)))
        out: list[float] = []
        for c in torn:
            value = _scaled(wiring, c, comps[c.src].get_value(c.src_var))
            out += value if isinstance(value, list) else [value]
        return out

    x0 = [v for c in torn for v in values(c.dst, c.dst_var)]
    try:
        _, iterations, residual = solve(g, x0, settings)
    except LoopNotConverged as exc:
        raise RunEnded(failure(loop, start, exc, settings)) from None
    return {"cycle": str(loop), "iterations": iterations, "residual": residual}
