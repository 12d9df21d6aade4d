"""The C FMUs of examples/c_fmus for the tests (skipped where gcc is missing)."""

from __future__ import annotations

from pathlib import Path

import pytest

from builders.c_fmu import build_c_fmu as _build
from builders.native import compiler


def build_c_fmu(name: str, out_dir: Path) -> Path:
    if compiler() is None:
        pytest.skip("a C compiler is needed to build the C test FMUs")
    return _build(name, out_dir)
