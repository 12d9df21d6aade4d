"""The FMU variables of a component, as the model description states them: :class:`VarSpec`, and how the
core's layouts and parameter dataclasses become them (signals, parameters, ``der_<state>`` outputs,
``<state>_start`` parameters, the internal step)."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .core.fields import describe
from .core.integrators import MAX_STEP
from .core.layout import Layout

__all__ = ["BAKED_STARTS", "VarSpec", "derivative_specs", "max_step_spec", "parameter_specs", "signal_specs",
           "start_specs", "with_baked_starts"]

BAKED_STARTS = "starts.json"
"""The file in an FMU's ``resources`` folder that holds the start values it was built with, by variable name."""

_KINDS = {float: "Real", int: "Integer", bool: "Boolean", str: "String"}


@dataclass(frozen=True)
class VarSpec:
    """One FMI variable: what the model description says about it."""

    name: str
    kind: str  # Real, Integer, Boolean or String
    causality: str  # input, output, parameter
    description: str
    start: Any = None
    unit: str = ""
    min: float | None = None
    max: float | None = None
    variability: str = ""  # default from causality and kind
    group: str = ""  # which dataclass a parameter belongs to, or "start", or "option"
    gt: bool = False  # min is exclusive

    @property
    def fmi_variability(self) -> str:
        if self.variability:
            return self.variability
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.kind == "Real" else "discrete"


def signal_specs(layout: Layout, causality: str, *, starts: Sequence[float] | None = None,
                 bounds: dict[str, tuple[float | None, float | None]] | None = None,
                 discrete: Sequence[str] = ()) -> list[VarSpec]:
    """Input or output specs for every signal of a core layout."""
    bounds = bounds or {}
    out = []
    for i, s in enumerate(layout):
        lo, hi = bounds.get(s.name, (None, None))
        out.append(VarSpec(
            s.name, "Real", causality, s.description,
            start=None if starts is None else float(starts[i]), unit="" if s.unit == "" else s.unit,
            min=lo, max=hi, variability="discrete" if s.name in discrete else ""))
    return out


def parameter_specs(cls: type, group: str, defaults: Any = None) -> list[VarSpec]:
    """Parameter specs for every field of a parameter dataclass, with its unit and range."""
    out = []
    for name, meta in describe(cls).items():
        kind = _KINDS[meta["type"]]
        start = getattr(defaults, name) if defaults is not None else meta["default"]
        lo = meta["gt"] if meta["gt"] is not None else meta["ge"]
        desc = meta["description"]
        if meta["gt"] is not None:
            desc += f" (> {meta['gt']:g})"
        if meta["choices"]:
            desc += f" (one of: {', '.join(meta['choices'])})"
        out.append(VarSpec(name, kind, "parameter", desc, start=start,
                           unit=meta["unit"] if kind == "Real" else "", min=lo, max=meta["le"], group=group,
                           gt=meta["gt"] is not None))
    return out


def _per_second(unit: str) -> str:
    return unit[:-2] + "/s2" if unit.endswith("/s") else f"{unit}/s"


def derivative_specs(layout: Layout) -> list[VarSpec]:
    """``der_<name>`` outputs: the time derivative of each state of a layout, at the current inputs.

    With the ``<name>_start`` parameters (:func:`start_specs`) they let a tool linearise the FMU
    through its interface: set the start values and the inputs in initialisation mode, read the
    derivatives and the outputs.
    """
    return [VarSpec(f"der_{s.name}", "Real", "output", f"time derivative of: {s.description}",
                    unit=_per_second(s.unit)) for s in layout]


def start_specs(layout: Layout, starts: Sequence[float] | None = None) -> list[VarSpec]:
    """``<name>_start`` parameters: the initial value of each state of a layout."""
    return [VarSpec(f"{s.name}_start", "Real", "parameter", f"initial value of: {s.description}",
                    start=0.0 if starts is None else float(starts[i]), unit=s.unit, group="start")
            for i, s in enumerate(layout)]


def max_step_spec(default: float = MAX_STEP) -> VarSpec:
    """The largest internal RK4 step; communication steps are split into equal sub-steps."""
    return VarSpec("max_step", "Real", "parameter",
                   "largest internal integration step; a communication step is split into equal RK4 steps (> 0)",
                   start=default, unit="s", min=0.0, gt=True, group="option")


def with_baked_starts(specs: list[VarSpec], resources: str | None, instance: str) -> list[VarSpec]:
    """``specs`` with the start values of :data:`BAKED_STARTS` in the FMU's ``resources`` folder, if it has one.

    Raises
    ------
    ValueError
        The file names a variable that is not a parameter of the value's type (``instance`` is named).
    """
    where = Path(resources) / BAKED_STARTS if resources else None
    if where is None or not where.is_file():
        return specs
    index = {s.name: i for i, s in enumerate(specs)}
    for name, value in json.loads(where.read_text(encoding="utf-8")).items():
        i = index.get(name)
        kind = {str: "String", float: "Real", int: "Integer", bool: "Boolean"}.get(type(value))
        if i is None or specs[i].causality != "parameter" or specs[i].kind != kind:
            raise ValueError(f"{instance}: resources/{BAKED_STARTS} sets {name} = {value!r}, which is not a "
                             "parameter of that type")
        specs[i] = dataclasses.replace(specs[i], start=value)
    return specs
