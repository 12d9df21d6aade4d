"""Building the hand-written C FMUs of ``examples/c_fmus`` with gcc and fmpy's FMI 2.0 headers.

These FMUs show that the master runs FMUs that pythonfmu did not make: ``motor`` (first-order
rotor-speed dynamics) and ``fault`` (fails on purpose, for fault injection).
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy

__all__ = ["C_FMUS", "build_c_fmu"]

C_FMUS = Path(__file__).resolve().parents[1] / "examples" / "c_fmus"
HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"


def build_c_fmu(name: str, out_dir: Path, sources: Path = C_FMUS) -> Path:
    """Compile ``sources/<name>/<name>.c`` into ``out_dir/<name>.fmu`` (linux64).

    Raises
    ------
    FileNotFoundError
        If gcc is not installed.
    subprocess.CalledProcessError
        If the source does not compile.
    """
    gcc = shutil.which("gcc")
    if gcc is None:
        raise FileNotFoundError("gcc is needed to build the C FMUs")
    src = Path(sources) / name
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = out_dir / f"{name}.so"
    subprocess.run([gcc, "-shared", "-fPIC", "-O2", "-Wall", "-I", str(HEADERS), "-o", str(lib),
                    str(src / f"{name}.c"), "-lm"], check=True, capture_output=True, timeout=120)
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.write(src / "modelDescription.xml", "modelDescription.xml")
        zf.write(lib, f"binaries/linux64/{name}.so")
    lib.unlink()
    return fmu
