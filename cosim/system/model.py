"""A system of co-simulation components: which FMUs, their parameters, and the connections.

This is the in-memory form of an SSP system structure description (see :mod:`cosim.system.ssp`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import OptionsError, Problem, SystemCheckError

__all__ = ["Component", "Connection", "System"]


@dataclass(slots=True)
class Component:
    """One component: an FMU file and the parameter values the system gives it.

    Slotted, so that a misspelt attribute (``component.fmu = path`` for ``source``) raises
    ``AttributeError`` instead of being kept unread.
    """

    name: str
    source: Path
    parameters: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Connection:
    """An output of one component driving an input of another.

    ``transform`` is an SSP ``ssc:LinearTransformation`` ``(factor, offset)``: the input gets
    ``factor * output + offset`` (Real connections only).
    """

    src: str
    src_var: str
    dst: str
    dst_var: str
    transform: tuple[float, float] | None = None

    def __str__(self) -> str:
        return f"{self.src}.{self.src_var} -> {self.dst}.{self.dst_var}"


@dataclass(slots=True)
class System:
    """Components, connections and the default experiment [s] (slotted, as :class:`Component`)."""

    name: str
    components: dict[str, Component]
    connections: list[Connection]
    start: float = 0.0
    stop: float | None = None
    step: float | None = None
    output_interval: float | None = None  # rows of results.csv every this [s]; None: the engine's default
    extracted: Path | None = None  # folder an archive was unpacked into, removed with the run's files
    # from the SSD: connector units that override the FMUs' ((component, variable) -> unit name), and
    # the definitions of ssd:Units (name -> cosim.system.units.Unit)
    connector_units: dict[tuple[str, str], str] = field(default_factory=dict)
    units: dict[str, Any] = field(default_factory=dict)
    # communication step of a component that steps less often than the base step [s] (an integer
    # multiple of it; the SSD's osp:StepSizeHint, as libcosim reads it)
    rates: dict[str, float] = field(default_factory=dict)

    def with_fmu(self, name: str, path: Path) -> System:
        """A copy with component ``name`` taken from another FMU file (parameters kept).

        Raises
        ------
        OptionsError
            No component ``name`` (the message lists them).
        """
        if name not in self.components:
            raise OptionsError(f"no component {name!r} in system {self.name!r}; components: "
                               f"{', '.join(self.components)}")
        comps = dict(self.components)
        comps[name] = Component(name, Path(path), dict(self.components[name].parameters))
        return dataclasses.replace(self, components=comps, connections=list(self.connections),
                                   rates=dict(self.rates), connector_units=dict(self.connector_units))

    def with_parameters(self, settings: Mapping[str, Any]) -> System:
        """A copy with ``{"comp.param": value}`` set on top of the components' own parameters.

        Raises
        ------
        SystemCheckError
            A name without a dot or with an unknown component.
        """
        comps = {n: Component(n, c.source, dict(c.parameters)) for n, c in self.components.items()}
        for name, value in settings.items():
            found = self.component_of(name)
            if isinstance(found, Problem):
                raise SystemCheckError([found])
            comps[found].parameters[name.partition(".")[2]] = value
        return dataclasses.replace(self, components=comps, connections=list(self.connections),
                                   rates=dict(self.rates), connector_units=dict(self.connector_units))

    def component_of(self, name: str) -> str | Problem:
        """The component of the setting ``comp.param``, or the problem when there is no such component."""
        comp, _, par = name.partition(".")
        if comp in self.components and par:
            return comp
        return Problem("error", comp, par, f"unknown component {comp!r}; known: {', '.join(self.components)}")
