"""The project's FMUs, one per component, built on demand into a cache folder that changes when their sources do."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

from builders.bundle import WindowsPython
from builders.fmu import COMPONENTS, build, default_platforms, source_digest

__all__ = ["cache_dir", "default_fmus"]


def cache_dir(fmi: int = 2, python: WindowsPython | None = None) -> Path:
    """Folder of the FMUs of FMI version ``fmi`` built from the current sources for the platforms this machine
    builds (changes when either does: installing mingw-w64 adds Windows binaries), and carrying ``python``."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    platforms = "".join(f"-{p.fmi2}" for p in default_platforms()[1:])  # Linux always
    carried = f"-python{python.version}" if python is not None else ""
    return base / "quadrotor-fmi" / (f"fmus-{source_digest(fmi=fmi)}{platforms}{carried}"
                                     + ("" if fmi == 2 else "-fmi3"))


def default_fmus(folder: Path | None = None, report: Callable[[str], object] = print, fmi: int = 2,
                 python: WindowsPython | None = None) -> dict[str, Path]:
    """Paths of the FMUs of every component in ``folder`` (default :func:`cache_dir`), building the missing ones.

    ``fmi`` is the FMI version of the builds (2 or 3), ``python`` a Windows Python for them to carry
    (:func:`builders.bundle.windows_python`); an FMU found in ``folder`` is used as it is.
    """
    folder = Path(folder) if folder is not None else cache_dir(fmi, python)
    paths = {}
    missing = [n for n in COMPONENTS if not (folder / f"{n}.fmu").is_file()]
    if missing:
        report(f"building FMUs ({', '.join(missing)}) into {folder}")
    for name in COMPONENTS:
        target = folder / f"{name}.fmu"
        paths[name] = target if target.is_file() else build(name, folder, fmi=fmi, python=python)
    if not missing:
        report(f"using FMUs in {folder}")
    return paths
