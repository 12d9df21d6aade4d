"""Builds the hand-written C FMUs of the tests (tests/fmus/*) with gcc and fmpy's FMI 2.0 headers."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy

SOURCES = Path(__file__).resolve().parent / "fmus"
HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"


def build_c_fmu(name: str, out_dir: Path) -> Path:
    """Compile ``tests/fmus/<name>/<name>.c`` into ``out_dir/<name>.fmu`` (linux64)."""
    gcc = shutil.which("gcc")
    if gcc is None:
        import pytest

        pytest.skip("gcc is needed to build the C test FMUs")
    src = SOURCES / name
    out_dir.mkdir(parents=True, exist_ok=True)
    lib = out_dir / f"{name}.so"
    subprocess.run([gcc, "-shared", "-fPIC", "-O2", "-Wall", "-I", str(HEADERS), "-o", str(lib),
                    str(src / f"{name}.c"), "-lm"], check=True, capture_output=True, timeout=120)
    fmu = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.write(src / "modelDescription.xml", "modelDescription.xml")
        zf.write(lib, f"binaries/linux64/{name}.so")
    return fmu
