"""The ``modelDescription.xml`` of a component, from its slave's variable specs, for FMI 2.0 or 3.0.

pythonfmu's own description has no units, no ``min``/``max``, no ``InitialUnknowns`` and no
output dependencies; this one has all of them (see :mod:`builders.structure` for how the
dependencies are obtained). The FMI 3.0 description declares the same variables with the same
value references (Real as Float64, Integer as Int32), and one more, ``time``, the independent
variable FMI 3.0 asks for (value reference :data:`fmus.fmi3_slave.TIME_VR`).
"""

from __future__ import annotations

import datetime
import os
import uuid
from xml.dom.minidom import parseString
from xml.etree.ElementTree import Element, SubElement, tostring

from fmus.core.params import MISSION_EXPERIMENT
from fmus.core.units import unit_elements
from fmus.fmi3_slave import TIME_VR
from fmus.slave import ComponentSlave
from fmus.variables import VarSpec

from .structure import Structure

__all__ = ["DEFAULT_EXPERIMENT", "FMI3_TYPES", "model_description"]

FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


def _fmt(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


DEFAULT_EXPERIMENT = {"startTime": _fmt(MISSION_EXPERIMENT.start), "stopTime": _fmt(MISSION_EXPERIMENT.stop),
                      "stepSize": _fmt(MISSION_EXPERIMENT.step)}
"""The paper's 70 s mission at a 1 ms communication step."""

_NAMESPACE = uuid.UUID("5b1d0c56-3c1e-4b43-9d0e-6a2b53f0c8a1")


def _attributes(vr: int, s: VarSpec) -> dict[str, str]:
    attrib = {"name": s.name, "valueReference": str(vr), "description": s.description,
              "causality": s.causality, "variability": s.fmi_variability}
    if s.causality == "parameter":
        attrib["initial"] = "exact"
    elif s.causality == "output":
        attrib["initial"] = "calculated"
    return attrib


def _typed(s: VarSpec) -> dict[str, str]:
    typed: dict[str, str] = {}
    if s.kind == "Real":
        if s.unit:
            typed["unit"] = s.unit
        if s.min is not None:
            typed["min"] = _fmt(float(s.min))
        if s.max is not None:
            typed["max"] = _fmt(float(s.max))
    elif s.kind == "Integer":  # the wind's seed
        if s.min is not None:
            typed["min"] = str(int(s.min))
        if s.max is not None:
            typed["max"] = str(int(s.max))
    if s.causality != "output":
        typed["start"] = _fmt(s.start)
    return typed


def _variable(vr: int, s: VarSpec) -> Element:
    var = Element("ScalarVariable", _attributes(vr, s))
    SubElement(var, s.kind, _typed(s))
    return var


def _variable3(vr: int, s: VarSpec) -> Element:
    attrib, typed = _attributes(vr, s), _typed(s)
    start = typed.pop("start", None) if s.kind == "String" else None
    var = Element(FMI3_TYPES[s.kind], {**attrib, **typed})
    if start is not None:
        SubElement(var, "Start", {"value": start})
    return var


def model_description(slave: ComponentSlave, model_identifier: str, digest: str,
                      outputs: Structure, initial: Structure, *, version: str, fmi: int = 2) -> bytes:
    """Serialise the model description of ``slave``.

    Parameters
    ----------
    slave : ComponentSlave
        An instance of the component (not initialised).
    model_identifier : str
        The FMU's model identifier (also the name of its binary).
    digest : str
        Hash of the FMU's other content (binaries, resources); the GUID (FMI 3.0: the
        instantiation token) derives from it and the description, so the same sources give the same.
    outputs, initial : Structure
        Dependencies of the outputs on inputs, after and during initialisation.
    version : str
        Version of the project, written into the description.
    fmi : int
        2 or 3: the FMI version to describe.
    """
    token = "guid" if fmi == 2 else "instantiationToken"
    root = Element("fmiModelDescription", {
        "fmiVersion": f"{fmi}.0",
        "modelName": model_identifier,
        token: "",
        "description": type(slave).description,
        "version": version,
        "generationTool": f"quadrotor-fmi {version} ({'pythonfmu' if fmi == 2 else 'pythonfmu3'})",
        "variableNamingConvention": "structured",
    })
    if fmi == 2:
        root.set("numberOfEventIndicators", "0")
    epoch = os.environ.get("SOURCE_DATE_EPOCH")  # a build date only when the build asks for one
    if epoch:
        when = datetime.datetime.fromtimestamp(int(epoch), datetime.UTC)
        root.set("generationDateAndTime", when.isoformat(timespec="seconds").replace("+00:00", "Z"))
    if fmi == 2:
        cosim = {"canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
                 "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
                 "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true"}
    else:
        cosim = {"canHandleVariableCommunicationStepSize": "true", "canBeInstantiatedOnlyOncePerProcess": "false",
                 "canGetAndSetFMUState": "true", "canSerializeFMUState": "true", "hasEventMode": "false",
                 "providesIntermediateUpdate": "false"}
    SubElement(root, "CoSimulation", {"modelIdentifier": model_identifier, "needsExecutionTool": "true", **cosim,
                                      "providesDirectionalDerivative": "false"})
    units = {s.unit for s in slave.specs if s.kind == "Real" and s.unit}
    if fmi == 3:
        units.add("s")
    if units:
        root.append(unit_elements(units))
    cats = SubElement(root, "LogCategories")
    for name, text in slave.log_categories.items():
        SubElement(cats, "Category", {"name": name, "description": text})
    stop = slave.experiment_stop()
    SubElement(root, "DefaultExperiment", DEFAULT_EXPERIMENT if stop is None else
               {**DEFAULT_EXPERIMENT, "stopTime": _fmt(float(stop))})
    variables = SubElement(root, "ModelVariables")
    for vr, s in enumerate(slave.specs):
        variables.append((_variable if fmi == 2 else _variable3)(vr, s))
    if fmi == 3:
        SubElement(variables, "Float64", {"name": "time", "valueReference": str(TIME_VR),
                                          "causality": "independent", "variability": "continuous", "unit": "s",
                                          "description": "simulation time"})
    _structure(SubElement(root, "ModelStructure"), slave, outputs, initial, fmi)
    body = tostring(root, "unicode")
    root.set(token, "{" + str(uuid.uuid5(_NAMESPACE, digest + body)) + "}")
    return parseString(tostring(root, "UTF-8")).toprettyxml(indent="  ", encoding="UTF-8")


def _structure(structure: Element, slave: ComponentSlave, outputs: Structure, initial: Structure, fmi: int) -> None:
    """``ModelStructure``: FMI 2.0 names variables by 1-based index, FMI 3.0 by value reference."""
    ref = (lambda vr: vr + 1) if fmi == 2 else (lambda vr: vr)
    params = [ref(i) for i, s in enumerate(slave.specs) if s.causality == "parameter"]
    out_el = SubElement(structure, "Outputs") if fmi == 2 else structure
    init_el = SubElement(structure, "InitialUnknowns") if fmi == 2 else structure
    key, out_tag, init_tag = ("index", "Unknown", "Unknown") if fmi == 2 else ("valueReference", "Output",
                                                                                "InitialUnknown")
    for o in slave.outputs:
        SubElement(out_el, out_tag, {key: str(ref(o)), "dependencies": " ".join(str(ref(i)) for i in outputs[o])})
    for o in slave.outputs:
        deps = sorted({ref(i) for i in initial[o]} | set(params))
        SubElement(init_el, init_tag, {key: str(ref(o)), "dependencies": " ".join(map(str, deps))})
