"""Building the hand-written C FMUs of ``examples/c_fmus`` with the C compiler and fmpy's FMI headers.

Their sources come with a checkout of the project, not with the installed package: where the checkout's
``examples/c_fmus`` is not beside this package, :func:`build_c_fmu` needs ``sources``, or says so.

These FMUs show that the master runs FMUs that pythonfmu did not make: ``motor`` (first-order
rotor-speed dynamics) and ``fault`` (fails on purpose, for fault injection), among others. Those
whose ``modelDescription.xml`` says ``fmiVersion="3.0"`` (``passthrough3``, ``motor3``) are FMI 3.0
FMUs, with their binary in FMI 3.0's platform folder.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from xml.etree import ElementTree

from .errors import BuildError
from .native import FMI_HEADERS, compile_shared
from .platforms import binary_folder

__all__ = ["C_FMUS", "build_c_fmu"]

C_FMUS = Path(__file__).resolve().parents[1] / "examples" / "c_fmus"
"""Where a checkout keeps the C FMUs' sources (absent in an installed package)."""


def build_c_fmu(name: str, out_dir: Path, sources: Path | None = None) -> Path:
    """Compile ``sources/<name>/<name>.c`` into ``out_dir/<name>.fmu`` (linux64, or x86_64-linux for FMI 3.0).

    ``sources`` defaults to the checkout's :data:`C_FMUS`.

    Raises
    ------
    BuildError
        If the sources are not there (an installed package without ``sources``).
    builders.native.NativeBuildError
        If there is no C compiler or the source does not compile.
    """
    folder = Path(sources) if sources is not None else C_FMUS
    src = folder / name
    if not (src / f"{name}.c").is_file():
        where = "" if sources is not None or folder.is_dir() else (
            " (they come with a checkout of the project, not with the installed package: pass sources=)")
        raise BuildError(f"{name}: no C FMU source {src / f'{name}.c'}{where}")
    out_dir = Path(out_dir)
    lib = compile_shared([src / f"{name}.c"], out_dir / f"{name}.so", [FMI_HEADERS], ["-lm"])
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.write(src / "modelDescription.xml", "modelDescription.xml")
        zf.write(lib, f"binaries/{_platform_folder(src / 'modelDescription.xml')}/{name}.so")
    lib.unlink()
    return fmu


def _platform_folder(model_description: Path) -> str:
    version = ElementTree.parse(model_description).getroot().get("fmiVersion", "")
    return binary_folder(version)
