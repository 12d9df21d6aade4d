"""Compile the FMUs' launchers, the runtime and the C hosts for every platform, into a wheel's ``builders/prebuilt``.

``python -m builders.prebuild FOLDER`` is what the wheel's build runs (``_build/backend.py``), with
``QUADFMU_TOOLCHAIN=zig``: zig cross-compiles both targets from one PyPI package, and its Linux target
``x86_64-linux-gnu.2.17`` keeps the binaries to glibc 2.17, so they load on any Linux from manylinux2014
(RHEL 7, Ubuntu 14.04) on. A wheel installed from it builds FMUs for Linux and Windows on a machine with
no compiler (:func:`builders.native.launcher_binaries` takes the prebuilt files while their sources are the
ones in ``csrc/``). It writes ``manifest.json``: the sources' digest, the toolchain, and each file.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from . import native
from .platforms import PLATFORMS

__all__ = ["prebuild"]


def _glibc_floor(path: Path) -> str | None:
    """The highest GLIBC_ symbol version a Linux binary needs (``objdump -T``), or ``None`` without objdump."""
    if shutil.which("objdump") is None:
        return None
    out = subprocess.run(["objdump", "-T", str(path)], capture_output=True, text=True).stdout
    versions = {tuple(map(int, v.split("."))) for v in re.findall(r"\bGLIBC_([0-9]+(?:\.[0-9]+)*)", out)}
    return "GLIBC_" + ".".join(map(str, max(versions))) if versions else "none"


def _toolchain_name() -> str:
    command = native.toolchain() or ["none"]
    if "ziglang" in command:
        from importlib.metadata import version

        return f"zig cc {version('ziglang')} (PyPI's ziglang)"
    return Path(command[0]).name


def prebuild(folder: Path) -> dict:
    """Compile every prebuilt file into ``folder`` (emptied first); returns the manifest."""
    folder = Path(folder)
    if folder.exists():
        shutil.rmtree(folder)
    files, floors = {}, {}
    with tempfile.TemporaryDirectory(prefix="quadfmu-prebuild-") as cache:
        made = {"linux64/runtime": native.compile_runtime(Path(cache))}
        for platform in PLATFORMS:
            for fmi in (2, 3):
                made[f"{platform.fmi2}/fmi{fmi}_launcher"] = native.compile_launcher(Path(cache), fmi, platform)
                made[f"{platform.fmi2}/fmi{fmi}_host"] = native.compile_host(Path(cache), fmi, platform)
        for name, path in made.items():
            target = folder / name.split("/")[0] / path.name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(path, target)
            files[name] = target.relative_to(folder).as_posix()
            if name.startswith("linux64/"):
                floors[name] = _glibc_floor(target)
    manifest = {"sources": native.sources_digest(), "toolchain": _toolchain_name(),
                "files": files, "glibc": floors}
    (folder / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return manifest


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m builders.prebuild FOLDER")
    print(json.dumps(prebuild(Path(sys.argv[1])), indent=1))
