"""Windows Pythons for the tests under wine: python.org's embeddable CPython with fmpy's win_amd64 wheels in it.

numpy is 2.1.0: later releases (2.5.5 measured) call ucrtbase's crealf on import, which wine 8.0 has as an
aborting stub; fmpy 0.3.32 asks numpy>=2.1.3 but runs the FMUs with 2.1.0.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

__all__ = ["FMPY_WHEELS", "SITECUSTOMIZE", "with_fmpy"]

FMPY_WHEELS = ("fmpy==0.3.32", "numpy==2.1.0", "lxml", "attrs", "msgpack")
# Used only by the bench's Pythons, only under wine: wine 8.0 lacks what platform asks WMI for
# (propsys.VariantToString), so anything that calls platform.system() would abort; without _wmi it asks the
# registry instead.
SITECUSTOMIZE = 'import sys\nsys.modules["_wmi"] = None\n'


def with_fmpy(python: Path, work: Path) -> Path:
    """A copy of the embeddable CPython ``python`` with fmpy and its dependencies, made once per machine beside it
    (``work`` is a scratch folder); its folder."""
    folder = python.parent / f"{python.name}-fmpy"
    if (folder / "Lib" / "site-packages" / "fmpy").is_dir():
        return folder
    minor = next(python.glob("python3*._pth")).stem.removeprefix("python3")
    shutil.copytree(python, work / "python")
    subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps", "--only-binary=:all:",
                    "--platform", "win_amd64", "--python-version", f"3.{minor}", "-d", str(work / "wheels"),
                    *FMPY_WHEELS], check=True, timeout=600, capture_output=True)
    site = work / "python" / "Lib" / "site-packages"
    for wheel in (work / "wheels").glob("*.whl"):
        with zipfile.ZipFile(wheel) as zf:
            zf.extractall(site)
    (site / "sitecustomize.py").write_text(SITECUSTOMIZE, encoding="utf-8")
    pth = next((work / "python").glob("python3*._pth"))
    pth.write_text(pth.read_text(encoding="utf-8").replace("#import site", "Lib\\site-packages\nimport site"),
                   encoding="utf-8")
    try:
        (work / "python").rename(folder)
    except OSError:  # another worker made it first
        pass
    return folder
