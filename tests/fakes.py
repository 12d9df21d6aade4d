"""In-process fake components for the engine's unit tests: FMI's contract in Python, no FMU built.

:class:`FakeComponent` is a :class:`cosim.fmi.base.FmuComponent` whose "binary" is Python: the
base's own ports and single-value calls run unchanged, against functions that read and write a
dictionary of values by value reference. A component is declared by its variables and a step
function ``step(comp, t, h)`` that updates ``comp.values``; every call the engine makes is
logged in ``comp.log``, so a test can assert the order, times and step sizes exactly.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from ctypes import c_double, c_int
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace
from typing import Any, ClassVar

from cosim.fmi.base import FmuComponent


@dataclass
class Var:
    """A model-description variable as fmpy reads one (the fields the engine uses)."""

    name: str
    causality: str
    type: str = "Real"
    start: Any = 0.0
    valueReference: int = 0
    unit: str | None = None
    declaredType: Any = None
    min: float | None = None
    max: float | None = None
    dimensions: list = field(default_factory=list)
    variability: str | None = None


@dataclass
class Unknown:
    variable: Var
    dependencies: list[Var] | None


def description(variables: list[Var], feedthrough: dict[str, list[str]], can_get_state: bool = True) -> Any:
    """A model description: ``feedthrough`` maps an output to the inputs it depends on directly."""
    for vr, v in enumerate(variables):
        v.valueReference = vr
    by_name = {v.name: v for v in variables}
    unknowns = [Unknown(v, [by_name[i] for i in feedthrough.get(v.name, [])])
                for v in variables if v.causality == "output"]
    return Description(modelVariables=variables, outputs=unknowns, initialUnknowns=unknowns, unitDefinitions=[],
                       guid="fake", fmiVersion="2.0",
                       coSimulation=SimpleNamespace(canGetAndSetFMUstate=can_get_state, modelIdentifier="fake",
                                                    canBeInstantiatedOnlyOncePerProcess=False))


class Description:
    """The model description's fields the engine reads (hashable by identity, as fmpy's is)."""

    def __init__(self, **fields: Any) -> None:
        self.__dict__.update(fields)


class FakeComponent(FmuComponent):
    """A component whose equations are Python (see the module docstring).

    Parameters
    ----------
    name : str
    variables : list of Var
    step : callable, optional
        ``step(comp, t, h)``: advance ``comp.values`` over ``h`` from ``t``.
    feedthrough : dict, optional
        Output -> the inputs it depends on directly (default: none).
    outputs : callable, optional
        ``outputs(comp)``: compute the outputs from ``comp.values`` before every read, as a direct
        feedthrough does between two steps.
    """

    FMI, STATE, COUNTED = "fake", "State", False
    NATIVE: ClassVar[dict[str, tuple[Any, str]]] = {
        "Real": (c_double, "Real"), "Integer": (c_int, "Integer"), "Boolean": (c_int, "Boolean"),
        "Enumeration": (c_int, "Integer")}
    SIGNATURES: ClassVar[dict[str, tuple[Any, tuple]]] = {}

    def __init__(self, name: str, variables: list[Var], step: Callable[[Any, float, float], None] | None = None,
                 feedthrough: dict[str, list[str]] | None = None, can_get_state: bool = True,
                 outputs: Callable[[Any], None] | None = None) -> None:
        super().__init__(name, Path(f"{name}.fake"), description(variables, feedthrough or {}, can_get_state))
        self.values = {v.name: v.start for v in variables}
        self._outputs = outputs
        self.names = {v.valueReference: v.name for v in variables}
        self.log: list[tuple] = []
        self._equations = step or (lambda comp, t, h: None)
        self._impls: dict[int, Callable] = {}

    # the "binary": Python functions behind the addresses the base asks for
    def load(self) -> None:
        self._library = SimpleNamespace(freeLibrary=lambda: None)

    def address(self, function: str) -> int:
        verb, kind = function[:3], function[3:]
        impl = self._getter(kind) if verb == "Get" else self._setter(kind) if verb == "Set" else (lambda *a: 0)
        key = len(self._impls) + 1
        self._impls[key] = impl
        return key

    def direct(self, address: int, argtypes: Any = None, restype: Any = c_int) -> Callable:
        return self._impls[address]

    def _getter(self, kind: str) -> Callable:
        def get(handle, vrs, n, values, *count) -> int:
            if self._outputs is not None:
                self._outputs(self)
            for i in range(n.value):
                value = self.values[self.names[vrs[i]]]
                values[i] = value.encode() if kind == "String" else value
            return 0

        return get

    def _setter(self, kind: str) -> Callable:
        def set_(handle, vrs, n, values, *count) -> int:
            for i in range(n.value):
                value = values[i]
                self.values[self.names[vrs[i]]] = (value.decode() if kind == "String" else bool(value)
                                                   if kind == "Boolean" else value)
            return 0

        return set_

    # the version's calls, logged
    def _new_instance(self, router: Any) -> int:
        self.log.append(("instantiate",))
        return 1

    def _route_messages(self, router: Any) -> None:
        pass

    def setup(self, start: float, stop: float | None) -> None:
        self.time = start
        self.log.append(("setup", start, stop))

    def exit_initialization(self) -> None:
        self._initialized = True
        self.log.append(("exit_initialization",))

    def do_step(self, t: float, h: float) -> None:
        self.time = t
        self.log.append(("step", t, h, dict(self.values)))
        self._equations(self, t, h)

    def steps(self) -> list[tuple[float, float]]:
        """``(t, h)`` of every step taken so far."""
        return [(e[1], e[2]) for e in self.log if e[0] == "step"]

    def get_state(self) -> Any:
        self.log.append(("get_state", self.time))
        return copy.deepcopy((self.values, self.time))

    def set_state(self, state: Any) -> None:
        self.log.append(("set_state", state[1]))
        self.values, self.time = copy.deepcopy(state)

    def free_state(self, state: Any) -> None:
        pass


def real(name: str, causality: str, start: float = 0.0, **kw: Any) -> Var:
    return Var(name, causality, "Real", start, **kw)


def instantiated(*comps: FakeComponent) -> dict[str, FakeComponent]:
    """The components by name, instantiated, as a session hands them to a run."""
    for c in comps:
        c.instantiate()
    return {c.name: c for c in comps}
