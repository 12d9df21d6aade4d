"""What the runs of a system take from its structure, and the initialisation that uses it.

Initialisation sets the system's parameter values, enters initialisation mode, propagates each
connection in dependency order (so the outputs at ``t0`` are consistent), and leaves it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..fmi.kinds import transfer_type
from ..system.checks import coerce_value, real_scale
from ..system.graph import init_order, step_order
from ..system.model import Connection, System
from ..system.units import Scale

__all__ = ["Wiring", "initialise"]


@dataclass(frozen=True)
class Wiring:
    """The Gauss-Seidel order, the order of the initial propagation, and how each Real connection
    scales its value: computed once per system."""

    order: list[str]
    init: list[Connection]
    scales: dict[Connection, Scale]

    @classmethod
    def of(cls, system: System, mds: dict[str, Any]) -> Wiring:
        """The wiring of ``system`` given its components' model descriptions."""
        variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
        scales = {c: real_scale(system, mds, c) for c in system.connections
                  if transfer_type(variables[c.src][c.src_var]) == "Real"}
        return cls(step_order(system, mds), init_order(system, mds), scales)


def initialise(system: System, comps: dict[str, Any], wiring: Wiring, start: float, stop: float) -> None:
    """Set the parameters, initialise every component from ``start`` to ``stop`` [s], propagate the connections.

    ``comps`` are instantiated components by name (their ``set_value``, ``get_value``, ``setup``
    and ``exit_initialization``).
    """
    for name, comp in system.components.items():
        for pname, value in comp.parameters.items():
            comps[name].set_value(pname, coerce_value(comps[name].variables[pname], value))
    for c in comps.values():
        c.setup(start, stop)
    for conn in wiring.init:
        value = comps[conn.src].get_value(conn.src_var)
        scale = wiring.scales.get(conn)
        if scale is not None and not scale.identity:
            value = ([scale.factor * v + scale.offset for v in value] if isinstance(value, list)
                     else scale.factor * value + scale.offset)
        comps[conn.dst].set_value(conn.dst_var, value)
    for c in comps.values():
        c.exit_initialization()
