"""An FMU file alone as a system: ``quadfmu simulate model.fmu``, as fmusim runs one FMU.

The component takes the file's stem as its name, and the system the FMU's default experiment: its
start time (fmusim starts there too), stop time and step size, each left to the options when the FMU
gives none. Nothing is connected; every output is recorded, and the inputs keep their start values.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..fmi.loader import inspect_fmu
from .model import Component, System
from .ssp import read_ssp

__all__ = ["lone_fmu_system", "read_system"]


def _time(experiment: Any, attribute: str) -> float | None:
    value = getattr(experiment, attribute, None) if experiment is not None else None
    return float(value) if value not in (None, "") else None


def lone_fmu_system(path: Path) -> System:
    """The system of the FMU file ``path`` alone, on its default experiment.

    Raises
    ------
    FmuLoadError
        A file that is no usable co-simulation FMU (:func:`~cosim.fmi.loader.inspect_fmu`).
    """
    path = Path(path)
    name = re.sub(r"\W", "_", path.stem) or "fmu"
    md = inspect_fmu(name, path)
    experiment = md.defaultExperiment
    return System(name, {name: Component(name, path)}, [], start=_time(experiment, "startTime") or 0.0,
                  stop=_time(experiment, "stopTime"), step=_time(experiment, "stepSize"))


def read_system(path: Path) -> tuple[System, Path | None]:
    """The system in an ``.ssp`` archive, an ``.ssd`` file or a lone ``.fmu``, and the folder an archive was
    extracted into (``None`` for the others): :func:`~cosim.system.ssp.read_ssp` or :func:`lone_fmu_system`."""
    if Path(path).suffix.lower() == ".fmu":
        return lone_fmu_system(path), None
    return read_ssp(path)
