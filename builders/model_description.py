"""The ``modelDescription.xml`` of a component, from its slave's variable specs.

pythonfmu's own description has no units, no ``min``/``max``, no ``InitialUnknowns`` and no
output dependencies; this one has all of them (see :mod:`builders.structure` for how the
dependencies are obtained).
"""

from __future__ import annotations

import datetime
import os
import uuid
from xml.dom.minidom import parseString
from xml.etree.ElementTree import Element, SubElement, tostring

from fmus.core.params import MISSION_EXPERIMENT
from fmus.slave import ComponentSlave, VarSpec
from fmus.units import unit_elements

from .structure import Structure

__all__ = ["DEFAULT_EXPERIMENT", "model_description"]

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


def _variable(vr: int, s: VarSpec) -> Element:
    attrib = {"name": s.name, "valueReference": str(vr), "description": s.description,
              "causality": s.causality, "variability": s.fmi_variability}
    if s.causality == "parameter":
        attrib["initial"] = "exact"
    elif s.causality == "output":
        attrib["initial"] = "calculated"
    var = Element("ScalarVariable", attrib)
    typed: dict[str, str] = {}
    if s.kind == "Real":
        if s.unit:
            typed["unit"] = s.unit
        if s.min is not None:
            typed["min"] = _fmt(float(s.min))
        if s.max is not None:
            typed["max"] = _fmt(float(s.max))
    if s.causality != "output":
        typed["start"] = _fmt(s.start)
    SubElement(var, s.kind, typed)
    return var


def model_description(slave: ComponentSlave, model_identifier: str, digest: str,
                      outputs: Structure, initial: Structure, *, version: str) -> bytes:
    """Serialise the model description of ``slave``.

    Parameters
    ----------
    slave : ComponentSlave
        An instance of the component (not initialised).
    model_identifier : str
        The FMU's model identifier (also the name of its binary).
    digest : str
        Hash of the FMU's other content (binaries, resources); the GUID derives from it and the
        description, so the same sources give the same GUID.
    outputs, initial : Structure
        Dependencies of the outputs on inputs, after and during initialisation.
    version : str
        Version of the project, written into the description.
    """
    root = Element("fmiModelDescription", {
        "fmiVersion": "2.0",
        "modelName": model_identifier,
        "guid": "",
        "description": type(slave).description,
        "version": version,
        "generationTool": f"quadrotor-fmi {version} (pythonfmu)",
        "variableNamingConvention": "structured",
        "numberOfEventIndicators": "0",
    })
    epoch = os.environ.get("SOURCE_DATE_EPOCH")  # a build date only when the build asks for one
    if epoch:
        when = datetime.datetime.fromtimestamp(int(epoch), datetime.UTC)
        root.set("generationDateAndTime", when.isoformat(timespec="seconds").replace("+00:00", "Z"))
    SubElement(root, "CoSimulation", {
        "modelIdentifier": model_identifier,
        "needsExecutionTool": "true",
        "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",
        "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true",
        "canSerializeFMUstate": "true",
        "providesDirectionalDerivative": "false",
    })
    units = {s.unit for s in slave.specs if s.kind == "Real" and s.unit}
    if units:
        root.append(unit_elements(units))
    cats = SubElement(root, "LogCategories")
    for name, text in slave.log_categories.items():
        SubElement(cats, "Category", {"name": name, "description": text})
    SubElement(root, "DefaultExperiment", DEFAULT_EXPERIMENT)
    variables = SubElement(root, "ModelVariables")
    for vr, s in enumerate(slave.specs):
        variables.append(_variable(vr, s))
    structure = SubElement(root, "ModelStructure")
    index = {vr: vr + 1 for vr in range(len(slave.specs))}  # ScalarVariable index, 1-based
    params = [index[i] for i, s in enumerate(slave.specs) if s.causality == "parameter"]
    out_el = SubElement(structure, "Outputs")
    for o in slave.outputs:
        SubElement(out_el, "Unknown", {"index": str(index[o]),
                                       "dependencies": " ".join(str(index[i]) for i in outputs[o])})
    init_el = SubElement(structure, "InitialUnknowns")
    for o in slave.outputs:
        deps = sorted({index[i] for i in initial[o]} | set(params))
        SubElement(init_el, "Unknown", {"index": str(index[o]), "dependencies": " ".join(map(str, deps))})
    body = tostring(root, "unicode")
    root.set("guid", "{" + str(uuid.uuid5(_NAMESPACE, digest + body)) + "}")
    return parseString(tostring(root, "UTF-8")).toprettyxml(indent="  ", encoding="UTF-8")
