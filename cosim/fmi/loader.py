"""FMU files: checked and read without loading their binary, and opened as the component of their version.

The FMU file is checked before anything is loaded: it exists, is a zip archive whose entries stay
inside it, has a ``modelDescription.xml`` that parses, is FMI 2.0 or 3.0 with co-simulation, and has
a binary for this platform. Each failure raises :class:`~cosim.errors.FmuLoadError` naming the
component and the file.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

from fmpy import platform, platform_tuple, read_model_description, sharedLibraryExtension

from ..errors import FmuLoadError
from .archive import unsafe_entry
from .base import FmuComponent
from .fmi2 import Fmi2Component
from .fmi3 import Fmi3Component

__all__ = ["inspect_fmu", "open_fmu", "runs_python"]

VERSIONS = ("2.0", "3.0")
_INTERFACES = (("modelExchange", "Model Exchange"), ("coSimulation", "Co-Simulation"),
               ("scheduledExecution", "Scheduled Execution"))


def runs_python(path: Path) -> bool:
    """Whether the FMU is a pythonfmu FMU (its resources name the slave module it imports)."""
    try:
        with zipfile.ZipFile(path) as zf:
            return "resources/slavemodule.txt" in zf.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def inspect_fmu(name: str, path: Path) -> Any:
    """Read and check the model description of an FMU file without loading its binary.

    Returns
    -------
    fmpy.model_description.ModelDescription

    Raises
    ------
    FmuLoadError
        Missing file, not a zip, an entry outside the archive, no or unreadable
        ``modelDescription.xml``, neither FMI 2.0 nor 3.0 co-simulation, no binary for this platform.
    """
    path = Path(path)
    where = f"{name}: {path}"
    if not path.is_file():
        raise FmuLoadError(f"{where}: no such file")
    if not zipfile.is_zipfile(path):
        raise FmuLoadError(f"{where}: not an FMU (not a zip archive)")
    with zipfile.ZipFile(path) as zf:
        infos = zf.infolist()
        names = {i.filename for i in infos}
        for info in infos:
            reason = unsafe_entry(info)
            if reason:
                raise FmuLoadError(f"{where}: refused: the archive entry {info.filename!r} is {reason}, outside the "
                                   "extraction folder")
        if "modelDescription.xml" not in names:
            raise FmuLoadError(f"{where}: not an FMU (no modelDescription.xml in the archive)")
        try:
            root = ElementTree.fromstring(zf.read("modelDescription.xml"))
        except ElementTree.ParseError as exc:
            raise FmuLoadError(f"{where}: modelDescription.xml cannot be read: {exc}") from None
        version = root.get("fmiVersion")
    if version not in VERSIONS:
        raise FmuLoadError(f"{where}: FMI {version} is not supported; only FMI 2.0 and 3.0 co-simulation FMUs are")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:
        raise FmuLoadError(f"{where}: modelDescription.xml cannot be read: {exc}") from None
    if md.coSimulation is None:
        has = [label for attr, label in _INTERFACES if getattr(md, attr, None) is not None]
        raise FmuLoadError(f"{where}: has no Co-Simulation interface (its model description declares "
                           f"{' and '.join(has) or 'no interface'}); the master runs Co-Simulation FMUs only")
    if version == "3.0":
        _unsigned_bounds(md, root)
    folder = platform_tuple if version == "3.0" else platform
    binary = f"binaries/{folder}/{md.coSimulation.modelIdentifier}{sharedLibraryExtension}"
    if binary not in names:
        raise FmuLoadError(f"{where}: no binary for this platform ({binary} is missing)")
    return md


def _unsigned_bounds(md: Any, root: ElementTree.Element) -> None:
    """The ``min`` and ``max`` of FMI 3.0 unsigned integers, which fmpy 0.3 does not read (it reads them for
    ``Float*`` and ``Int*`` only), from the model description's elements."""
    unsigned = {e.get("name"): e for e in root.iterfind("ModelVariables/*") if e.tag.startswith("UInt")}
    for v in md.modelVariables:
        e = unsigned.get(v.name)
        if e is not None:
            v.min = v.min if v.min is not None else e.get("min")
            v.max = v.max if v.max is not None else e.get("max")


def open_fmu(name: str, path: Path) -> FmuComponent:
    """The component for the FMU file ``path``: FMI 2.0 or FMI 3.0 as its model description says.

    Nothing is extracted or loaded yet (:meth:`FmuComponent.instantiate` does).

    Raises
    ------
    FmuLoadError
        As :func:`inspect_fmu`.
    """
    md = inspect_fmu(name, Path(path))
    adapter = Fmi3Component if md.fmiVersion.startswith("3.") else Fmi2Component
    return adapter(name, Path(path), md, in_process_python=runs_python(path))
