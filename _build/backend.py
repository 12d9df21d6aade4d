"""The package's build backend: setuptools', and for a wheel the prebuilt binaries first.

A wheel carries the FMUs' launchers, runtime and C hosts for Linux and Windows, compiled here with
zig from PyPI's ziglang (``builders/prebuild.py``), so that ``pip install`` of the wheel and ``quadfmu
build`` write FMUs for both platforms on a machine with no compiler. An editable install or an sdist
does not need ziglang: it compiles on first use, as ``builders/native.py`` says.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import build_meta as _setuptools
from setuptools.build_meta import *  # noqa: F403 (every other hook is setuptools')

ZIGLANG = "ziglang==0.17.0"  # the toolchain of the prebuilt binaries (builders/prebuild.py says why)
ROOT = Path(__file__).resolve().parents[1]


def get_requires_for_build_wheel(config_settings=None):
    return [*_setuptools.get_requires_for_build_wheel(config_settings), ZIGLANG]


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    prebuilt = ROOT / "builders" / "prebuilt"
    env = {**os.environ, "QUADFMU_TOOLCHAIN": "zig"}  # run from ROOT: -m finds builders there
    try:
        subprocess.run([sys.executable, "-m", "builders.prebuild", str(prebuilt)], cwd=ROOT, env=env, check=True,
                       stdout=subprocess.DEVNULL)
        return _setuptools.build_wheel(wheel_directory, config_settings, metadata_directory)
    finally:  # the source tree stays as it was: an editable install compiles for itself
        shutil.rmtree(prebuilt, ignore_errors=True)
