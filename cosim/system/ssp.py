"""SSP 1.0 system structure descriptions: read and write ``SystemStructure.ssd`` and SSV files.

An ``.ssp`` archive holds ``SystemStructure.ssd`` at its root, the FMUs and one parameter set
(``.ssv``) per component under ``resources/``. The reader also takes a bare ``.ssd`` file, with
sources relative to its folder. Connectors, units (``ssd:Units``) and a libcosim fixed-step
annotation are written so that libcosim, OMSimulator and fmpy can read the file as well.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree as ET

from builders.reproducible import write_reproducible_zip
from fmus.core.units import unit_elements

from ..errors import ArchiveError, SspError
from ..fmi.archive import inside, safe_extract
from ..fmi.kinds import kind as value_kind
from ..fmi.kinds import transfer_type, unsupported
from ..fmi.loader import inspect_fmu
from .model import Component, Connection, System
from .units import BASE_UNITS, Unit, connector_unit

__all__ = ["read_ssp", "write_ssp"]

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "https://opensimulationplatform.com/SSP/1.0",
    "qf": "urn:quadrotor-fmi:ssp:1.0",  # this project's annotation: the interval of the results' rows
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)

_FMU_TYPE = "application/x-fmu-sharedlibrary"


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _value_text(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):  # an FMI 3.0 array: its values separated by spaces
        return " ".join(_value_text(v) for v in value)
    return repr(value) if isinstance(value, float) else str(value)


def _parameter_set(name: str, values: dict[str, Any], types: dict[str, str]) -> ET.Element:
    root = ET.Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": name})
    params = ET.SubElement(root, _q("ssv", "Parameters"))
    for pname, value in values.items():
        p = ET.SubElement(params, _q("ssv", "Parameter"), {"name": pname})
        ET.SubElement(p, _q("ssv", types.get(pname, "Real")), {"value": _value_text(value)})
    return root


def _units_element(units: dict[str, Unit]) -> ET.Element:
    defined = {n: (dict(zip(BASE_UNITS, u.exponents, strict=True)), u.factor, u.offset)
               for n, u in units.items() if u.exponents is not None}
    return unit_elements(defined, _q("ssd", "Units"), _q("ssc", "Unit"), _q("ssc", "BaseUnit"))


def _read_units(root: ET.Element) -> dict[str, Unit]:
    out = {}
    for u in root.findall("ssd:Units/ssc:Unit", NS):
        b = u.find("ssc:BaseUnit", NS)
        attrib = b.attrib if b is not None else {}
        out[u.get("name")] = Unit(u.get("name"), tuple(int(attrib.get(k, 0)) for k in BASE_UNITS),
                                  float(attrib.get("factor", 1.0)), float(attrib.get("offset", 0.0)))
    return out


def _ssd(system: System, sources: dict[str, str], ssv: dict[str, str], mds: dict[str, Any]) -> ET.Element:
    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"version": "1.0", "name": system.name})
    sys_el = ET.SubElement(root, _q("ssd", "System"), {"name": system.name})
    elements = ET.SubElement(sys_el, _q("ssd", "Elements"))
    units: dict[str, Unit] = {}
    for name in system.components:
        el = ET.SubElement(elements, _q("ssd", "Component"),
                           {"name": name, "type": _FMU_TYPE, "source": sources[name]})
        connectors = ET.SubElement(el, _q("ssd", "Connectors"))
        for v in mds[name].modelVariables:
            if v.causality not in ("input", "output") or unsupported(v):
                continue
            c = ET.SubElement(connectors, _q("ssd", "Connector"), {"name": v.name, "kind": v.causality})
            attrib = {}
            unit = connector_unit(system, name, v, mds[name]) if value_kind(v) == "Real" else None
            if unit is not None:
                attrib["unit"] = unit.name
                units.setdefault(unit.name, unit)
            ET.SubElement(c, _q("ssc", transfer_type(v)), attrib)
        if name in ssv:
            bindings = ET.SubElement(el, _q("ssd", "ParameterBindings"))
            ET.SubElement(bindings, _q("ssd", "ParameterBinding"), {"source": ssv[name]})
        if name in system.rates:  # libcosim's per-component step (its fixed-step algorithm's decimation)
            ann = ET.SubElement(ET.SubElement(el, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                                {"type": "com.opensimulationplatform"})
            ET.SubElement(ann, _q("osp", "StepSizeHint"), {"value": repr(float(system.rates[name]))})
    conns = ET.SubElement(sys_el, _q("ssd", "Connections"))
    for c in system.connections:
        conn = ET.SubElement(conns, _q("ssd", "Connection"), {"startElement": c.src, "startConnector": c.src_var,
                                                              "endElement": c.dst, "endConnector": c.dst_var})
        if c.transform is not None:
            ET.SubElement(conn, _q("ssc", "LinearTransformation"),
                          {"factor": repr(float(c.transform[0])), "offset": repr(float(c.transform[1]))})
    if units:
        root.append(_units_element(units))
    exp = {"startTime": repr(float(system.start))}
    if system.stop is not None:
        exp["stopTime"] = repr(float(system.stop))
    de = ET.SubElement(root, _q("ssd", "DefaultExperiment"), exp)
    annotations = ET.Element(_q("ssd", "Annotations"))
    if system.step is not None:
        ann = ET.SubElement(annotations, _q("ssc", "Annotation"), {"type": "com.opensimulationplatform"})
        ET.SubElement(ET.SubElement(ann, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                      {"baseStepSize": repr(float(system.step))})
    if system.output_interval is not None:
        ann = ET.SubElement(annotations, _q("ssc", "Annotation"), {"type": "org.quadrotor-fmi"})
        ET.SubElement(ann, _q("qf", "OutputInterval"), {"value": repr(float(system.output_interval))})
    if len(annotations):
        de.append(annotations)
    return root


def write_ssp(system: System, out: Path) -> Path:
    """Write ``system`` as a self-contained ``.ssp`` archive (FMUs and parameter sets inside).

    The archive is written to a temporary file and renamed into place when complete. Its bytes
    depend on the system alone (sorted entries, one date): the same system exported twice has the
    same digest, by which sweep workers keep it loaded.
    """
    out = Path(out)
    mds = {n: inspect_fmu(n, c.source) for n, c in system.components.items()}
    sources = {n: f"resources/{n}.fmu" for n in system.components}
    ssv_paths = {n: f"resources/{n}.ssv" for n, c in system.components.items() if c.parameters}
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.partial")
    try:
        members = {"SystemStructure.ssd": _xml(_ssd(system, sources, ssv_paths, mds))}
        for n, comp in system.components.items():
            members[sources[n]] = Path(comp.source).read_bytes()
            if n in ssv_paths:
                types = {v.name: value_kind(v) for v in mds[n].modelVariables}
                members[ssv_paths[n]] = _xml(_parameter_set(n, comp.parameters, types))
        write_reproducible_zip(partial, members)
        partial.replace(out)
    finally:
        partial.unlink(missing_ok=True)
    return out


def _xml(root: ET.Element) -> bytes:
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _read_parameters(binding: ET.Element, base: Path, where: str) -> dict[str, Any]:
    source = binding.get("source")
    if source:
        path = base / source
        try:
            pset = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as exc:
            raise SspError(f"{where}: parameter binding {source}: {exc}") from None
    else:
        values = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        if values is None:
            return {}
        pset = values
    out: dict[str, Any] = {}
    for p in pset.findall("ssv:Parameters/ssv:Parameter", NS):
        for kind in ("Real", "Integer", "Boolean", "String"):
            v = p.find(f"ssv:{kind}", NS)
            if v is not None:
                text = v.get("value", "")
                if kind in ("Real", "Integer") and len(text.split()) > 1:
                    out[p.get("name")] = text  # an array's values: the checks convert them, one per element
                else:
                    out[p.get("name")] = {"Real": float, "Integer": int, "String": str,
                                          "Boolean": lambda s: s.strip().lower() in ("true", "1")}[kind](text)
                break
    return out


def read_ssp(path: Path) -> tuple[System, Path | None]:
    """Read an ``.ssp`` archive or an ``.ssd`` file.

    Returns
    -------
    system : System
        With component sources resolved to files on disk.
    extracted : Path or None
        The folder an archive was extracted into (the caller removes it), else ``None``.

    Raises
    ------
    SspError
        A missing or unreadable file, a component that is not an FMU, a missing attribute.
    """
    path = Path(path)
    if not path.exists():
        raise SspError(f"{path}: no such file")
    extracted = None
    if zipfile.is_zipfile(path):
        extracted = Path(tempfile.mkdtemp(prefix="quadfmu-ssp-"))
        try:
            safe_extract(path, extracted, str(path))
        except (ArchiveError, zipfile.BadZipFile) as exc:
            shutil.rmtree(extracted, ignore_errors=True)
            raise SspError(str(exc)) from None
        ssd = extracted / "SystemStructure.ssd"
    else:
        ssd = path
    try:
        system = _parse_ssd(ssd, confined=extracted is not None)
        system.extracted = extracted
        return system, extracted
    except Exception:
        if extracted is not None:
            shutil.rmtree(extracted, ignore_errors=True)
        raise


def _source(ssd: Path, name: str, source: str, confined: bool) -> Path:
    """The file of a component's ``source``: relative to the SSD's folder; in an archive, inside it."""
    base = ssd.parent
    target = (base / source).resolve()
    if confined and (Path(source).is_absolute() or not inside(base, target)):
        raise SspError(f"{ssd.name}: component {name}: refused: its source {source!r} lies outside the archive "
                       f"(an .ssp may only run FMUs it holds)")
    return target


def _parse_ssd(ssd: Path, confined: bool = False) -> System:
    try:
        root = ET.parse(ssd).getroot()
    except (OSError, ET.ParseError) as exc:
        raise SspError(f"{ssd}: cannot read the system structure: {exc}") from None
    if root.tag != _q("ssd", "SystemStructureDescription"):
        raise SspError(f"{ssd}: not an SSP system structure description (root element {root.tag})")
    sys_el = root.find("ssd:System", NS)
    if sys_el is None:
        raise SspError(f"{ssd}: no ssd:System element")
    base = ssd.parent
    connector_units: dict[tuple[str, str], str] = {}
    rates: dict[str, float] = {}
    comps: dict[str, Component] = {}
    for el in sys_el.findall("ssd:Elements/ssd:Component", NS):
        name, source = el.get("name"), el.get("source")
        if not name or not source:
            raise SspError(f"{ssd}: a component without name or source")
        kind = el.get("type", _FMU_TYPE)
        if kind != _FMU_TYPE:
            raise SspError(f"{ssd}: component {name}: type {kind} is not supported (only FMUs)")
        params: dict[str, Any] = {}
        for b in el.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            params.update(_read_parameters(b, base, f"{ssd}: component {name}"))
        comps[name] = Component(name, _source(ssd, name, source, confined), params)
        hint = el.find("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']/osp:StepSizeHint", NS)
        if hint is not None:
            try:
                rates[name] = float(hint.get("value", ""))
            except ValueError:
                raise SspError(f"{ssd}: component {name}: osp:StepSizeHint value {hint.get('value')!r} "
                               "is not a number") from None
        for conn in el.findall("ssd:Connectors/ssd:Connector", NS):
            typed = conn.find("ssc:Real", NS)
            if typed is not None and typed.get("unit"):
                connector_units[(name, conn.get("name"))] = typed.get("unit")
    conns = []
    for c in sys_el.findall("ssd:Connections/ssd:Connection", NS):
        attrs = [c.get(k) for k in ("startElement", "startConnector", "endElement", "endConnector")]
        if not all(attrs):
            raise SspError(f"{ssd}: a connection without startElement/startConnector/endElement/endConnector")
        lt = c.find("ssc:LinearTransformation", NS)
        transform = None if lt is None else (float(lt.get("factor", 1.0)), float(lt.get("offset", 0.0)))
        conns.append(Connection(*attrs, transform=transform))
    start, stop, step, interval = 0.0, None, None, None
    de = root.find("ssd:DefaultExperiment", NS)
    if de is not None:
        start = float(de.get("startTime", 0.0))
        stop = float(de.get("stopTime")) if de.get("stopTime") else None
        fixed = de.find(".//osp:FixedStepAlgorithm", NS)
        if fixed is not None and fixed.get("baseStepSize"):
            step = float(fixed.get("baseStepSize"))
        rows = de.find(".//qf:OutputInterval", NS)
        if rows is not None and rows.get("value"):
            interval = float(rows.get("value"))
    return System(root.get("name", sys_el.get("name", "system")), comps, conns, start, stop, step,
                  output_interval=interval, connector_units=connector_units, units=_read_units(root), rates=rates)
