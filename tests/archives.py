"""Editing a built FMU for the tests: a copy with one archive member's text changed."""

from __future__ import annotations

import zipfile
from pathlib import Path


def edited(fmu: Path, out: Path, member: str, edit) -> Path:
    """A copy of ``fmu`` with the text of one archive member changed by ``edit``."""
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            zout.writestr(info, edit(data.decode("utf-8")).encode("utf-8") if info.filename == member else data)
    return out
