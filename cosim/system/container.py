"""A system as one co-simulation FMU, for tools that import FMUs but not SSP (``quadfmu build --system``).

The container is fmu-manipulation-toolbox's (``fmu_manipulation_toolbox.assembly``): a C runtime
that loads the components' FMUs from its resources and steps them at one inner step. It is run in
its sequential mode, with the components in the master's Gauss-Seidel order
(:func:`cosim.system.graph.step_order`), so that it flies the system as ``quadfmu simulate`` does
with its default algorithm. What the toolbox does not carry, this module adds to the container's
model description: the units of the variables (and their definitions), a description of what the
FMU is, and start values of String parameters as they are (the toolbox writes them with a leading
line break).

What it refuses, with the reason: a system with an algebraic loop (the container does not iterate),
component rates (it steps every FMU at its own step), connections that convert units or carry a
linear transformation (it copies values unchanged), String start values with spaces or line breaks (its
configuration holds one value per line, and it counts an array's elements by the spaces), and any
problem :func:`check_system` finds.
"""

from __future__ import annotations

import logging
import re
import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from builders.reproducible import write_reproducible_zip

from ..errors import ContainerError
from ..fmi.loader import inspect_fmu
from .checks import check_system, coerce_value, real_scale
from .graph import loops, step_order
from .model import System

__all__ = ["ContainerError", "ContainerPlan", "build_system_fmu", "container_plan"]


def _changed_parameters(system: System, mds: dict[str, Any]) -> list[tuple[str, str, Any]]:
    """``(component, parameter, value)`` of the system's values that differ from the start
    value the component's FMU declares. Only these become the container's start values: the
    container applies its start values in fmi2SetupExperiment, over what a host set before it (fmusim
    sets start values right after fmi2Instantiate), so a value the FMU has already is left to it."""
    changed = []
    for name, comp in system.components.items():
        declared = {v.name: v for v in mds[name].modelVariables}
        for par, value in comp.parameters.items():
            var = declared.get(par)
            if var is None or not _same(coerce_value(var, value), var.start, var.type):
                changed.append((name, par, value))
    return changed


def _same(value: Any, start: Any, kind: str) -> bool:
    if start is None:
        return False
    if kind == "Boolean":
        return bool(value) == (str(start).lower() in ("true", "1"))
    if kind in ("String", "Binary"):
        return str(value) == str(start)
    try:
        return float(value) == float(start)
    except (TypeError, ValueError):
        return False


def _value_text(value: Any) -> str | bool:
    if isinstance(value, bool):
        return value
    return repr(value) if isinstance(value, float) else str(value)


@dataclass(frozen=True)
class ContainerPlan:
    """What a system becomes as one FMU: its components' model descriptions, their stepping order,
    the exposed outputs ``(component, variable)`` and the inner step [s]."""

    mds: dict[str, Any]
    order: list[str]
    outputs: list[tuple[str, str]]
    step: float


def container_plan(system: System, step: float | None = None, outputs: Sequence[str] | None = None) -> ContainerPlan:
    """How ``system`` becomes one FMU, checked against what the container can do.

    Raises
    ------
    ContainerError
        What the container cannot do for this system, named with the component and variable.
    """
    mds = {name: inspect_fmu(name, c.source) for name, c in system.components.items()}
    errors = [p for p in check_system(system, mds) if p.level == "error"]
    if errors:
        raise ContainerError("the system has problems: " + "; ".join(map(str, errors)))
    h = step if step is not None else system.step
    if h is None or not h > 0.0:
        raise ContainerError(f"system {system.name!r}: the inner step must be > 0 s, got {h!r} (give --step)")
    if system.rates:
        rates = ", ".join(f"{c} every {r:g} s" for c, r in system.rates.items())
        raise ContainerError(f"system {system.name!r} steps components at their own rates ({rates}): the container "
                             "steps every FMU at its inner step; remove the rates (--rate, osp:StepSizeHint) or "
                             "co-simulate the system with quadfmu simulate")
    found = loops(system, mds)
    if found:
        raise ContainerError(f"system {system.name!r} has an algebraic loop ({found[0]}): the container does not "
                             "iterate; co-simulate it with quadfmu simulate")
    for c in system.connections:
        src = next(v for v in mds[c.src].modelVariables if v.name == c.src_var)
        scale = real_scale(system, mds, c) if src.type in ("Real", "Float64", "Float32") else None
        if scale is not None and not scale.identity:
            raise ContainerError(f"connection {c} converts its value ({scale.text}): the container copies values "
                                 "unchanged; connect variables of the same unit")
    for name, par, value in _changed_parameters(system, mds):
        if isinstance(value, str) and any(c.isspace() for c in value):
            raise ContainerError(f"{name}.{par} = {value[:60]!r}{'...' if len(value) > 60 else ''}: the container "
                                 "carries String start values without spaces or line breaks only (a waypoint table "
                                 "can be written t,x,y,z,psi;t,x,y,z,psi...)")
    return ContainerPlan(mds, step_order(system, mds), _outputs(system, mds, outputs), float(h))


def _outputs(system: System, mds: dict[str, Any], names: Sequence[str] | None) -> list[tuple[str, str]]:
    if not names:
        return [(comp, v.name) for comp, md in mds.items() for v in md.modelVariables
                if v.causality == "output" and not v.name.startswith("der_")]
    exposed = []
    for name in names:
        comp, _, var = name.partition(".")
        if comp not in mds:
            raise ContainerError(f"--output {name!r}: no component {comp!r}; components: {', '.join(mds)}")
        causality = next((v.causality for v in mds[comp].modelVariables if v.name == var), None)
        if causality != "output":
            raise ContainerError(f"--output {name!r}: {comp} has no output {var!r}"
                                 + (f" ({var} is a {causality})" if causality else ""))
        exposed.append((comp, var))
    return exposed


def build_system_fmu(system: System, out: Path, *, fmi: int = 2, step: float | None = None,
                     outputs: Sequence[str] | None = None, plan: ContainerPlan | None = None,
                     finish: Callable[[dict[str, bytes]], dict[str, bytes]] | None = None) -> Path:
    """Build ``system`` into the co-simulation FMU ``out`` and return its path.

    Parameters
    ----------
    system : System
        The components (any co-simulation FMUs), their parameter values and connections.
    out : Path
        The FMU to write; written beside itself first and renamed when complete.
    fmi : int
        FMI version of the container's interface, 2 or 3 (its components keep their own).
    step : float, optional
        Inner communication step [s] (default: the system's).
    outputs : sequence of str, optional
        ``component.variable`` outputs to expose (default: every output not named ``der_*``).
    plan : ContainerPlan, optional
        :func:`container_plan` of ``system``, ``step`` and ``outputs``, when the caller has it already.
    finish : callable, optional
        Changes the container's members (archive name to bytes) before they are written: the command line's
        ``--bundle-python`` leaves one Python for all the parts (:func:`builders.bundle.share_python`).

    Raises
    ------
    ContainerError
        A system the container cannot run as the master does, or a build the toolbox refused.
    """
    from fmu_manipulation_toolbox.assembly import AssemblyNode
    from fmu_manipulation_toolbox.container import FMUContainerError

    if fmi not in (2, 3):
        raise ContainerError(f"FMI version {fmi!r}: choose 2 or 3")
    plan = plan or container_plan(system, step, outputs)
    mds, order, exposed, h = plan.mds, plan.order, plan.outputs, plan.step
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="quadfmu-container-") as tmp:
        work = Path(tmp)
        for name in order:  # each FMU under its component's name: the container's names are <component>.<var>
            shutil.copy2(system.components[name].source, work / f"{name}.fmu")
        identifier = re.sub(r"\W", "_", out.stem)  # the model identifier: a C name, as FMI asks
        if not identifier or identifier[0].isdigit():
            identifier = f"system_{identifier}"
        node = AssemblyNode(f"{identifier}.fmu", step_size=h, sequential=True, auto_link=False, auto_input=False,
                            auto_output=False, auto_parameter=True)
        for name in order:
            node.add_fmu(f"{name}.fmu")
        for c in system.connections:
            node.add_link(f"{c.src}.fmu", c.src_var, f"{c.dst}.fmu", c.dst_var)
        for comp, var in exposed:
            node.add_output(f"{comp}.fmu", var, f"{comp}.{var}")
        for name, par, value in _changed_parameters(system, mds):
            node.add_start_value(f"{name}.fmu", par, _value_text(value))
        toolbox = logging.getLogger("fmu_manipulation_toolbox")
        level, toolbox.level = toolbox.level, logging.ERROR  # its per-port notes are not the user's business
        try:
            node.make_fmu(work, fmi_version=fmi)
        except FMUContainerError as exc:
            raise ContainerError(f"fmu-manipulation-toolbox refused the system: {exc.reason}") from None
        finally:
            toolbox.setLevel(level)
        built = work / f"{identifier}.fmu"
        if not built.is_file():
            raise ContainerError("fmu-manipulation-toolbox wrote no container (its log above says why)")
        members = _members(built)
        if finish is not None:
            members = finish(members)
        members["modelDescription.xml"] = _describe(members["modelDescription.xml"], system, mds, order, h, fmi)
        partial = out.with_name(f".{out.name}.partial")
        write_reproducible_zip(partial, members)
        partial.replace(out)
    return out


def _members(path: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as zf:
        return {i.filename: zf.read(i) for i in zf.infolist() if not i.is_dir()}


def _unit_definitions(md_xml: bytes) -> dict[str, ET.Element]:
    root = ET.fromstring(md_xml)
    return {u.get("name"): u for u in root.iter("Unit") if u.get("name")}


def _drop_shadowed_locals(root: ET.Element, variables: ET.Element, fmi: int) -> None:
    """Remove the local variable the toolbox adds for each linked output that is also exposed as an
    output under the same name (two variables of one name); FMI 2.0 indices are renumbered."""
    elements = list(variables)
    outputs = {e.get("name") for e in elements if e.get("causality") == "output"}
    drop = [e for e in elements if e.get("causality") == "local" and e.get("name") in outputs]
    if not drop:
        return
    kept = [e for e in elements if all(e is not d for d in drop)]
    for element in drop:
        variables.remove(element)
    if fmi == 2:  # ModelStructure refers to variables by their 1-based position
        index = {str(elements.index(e) + 1): str(k + 1) for k, e in enumerate(kept)}
        for unknown in root.iter("Unknown"):
            unknown.set("index", index[unknown.get("index")])
            if unknown.get("dependencies"):
                unknown.set("dependencies", " ".join(index[i] for i in unknown.get("dependencies").split()))


def _describe(xml: bytes, system: System, mds: dict[str, Any], order: list[str], h: float, fmi: int) -> bytes:
    """The container's model description with units, start values of Strings and what the FMU is."""
    root = ET.fromstring(xml)
    inner = {}
    definitions: dict[str, ET.Element] = {}
    for name, md in mds.items():
        inner.update({f"{name}.{v.name}": v for v in md.modelVariables})
        with zipfile.ZipFile(system.components[name].source) as zf:
            definitions.update({k: v for k, v in _unit_definitions(zf.read("modelDescription.xml")).items()
                                if k not in definitions})
    variables = root.find("ModelVariables")
    _drop_shadowed_locals(root, variables, fmi)
    used = set()
    for element in list(variables):
        var = inner.get(element.get("name", ""))
        if var is None:
            continue
        typed = element[0] if fmi == 2 and len(element) else element
        if getattr(var, "unit", None) and typed.tag in ("Real", "Float64", "Float32"):
            typed.set("unit", var.unit)
            used.add(var.unit)
        start = typed.get("start")
        if start is not None and start.startswith("\n"):
            typed.set("start", start[1:])
        for start_element in element.iter("Start"):
            if (start_element.get("value") or "").startswith("\n"):
                start_element.set("value", start_element.get("value")[1:])
    if used:
        units = ET.Element("UnitDefinitions")
        for name in sorted(used):
            units.append(definitions.get(name, ET.Element("Unit", {"name": name})))
        children = list(root)
        at = next(i for i, c in enumerate(children) if c.tag == "CoSimulation") + 1
        root.insert(at, units)
    root.set("description", f"the system {system.name!r} as one co-simulation FMU (quadfmu build --system, "
             f"fmu-manipulation-toolbox's container): {', '.join(order)} stepped in this order every {h:g} s "
             "(Gauss-Seidel), as quadfmu simulate does; no FMU state")
    experiment = root.find("DefaultExperiment")
    if experiment is not None:
        experiment.set("startTime", repr(float(system.start)))
        experiment.set("stepSize", repr(h))
        if system.stop is not None:
            experiment.set("stopTime", repr(float(system.stop)))
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
