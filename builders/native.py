"""The project's C code: the FMUs' Python launcher and a plain C FMI host, compiled with the C compiler.

``builders/csrc/`` holds the sources:

* ``fmi2_launcher.c`` + ``pystart.c``: the binary of every pythonfmu FMU the project builds
  (``fmi3_launcher.c`` + ``pystart.c`` for the pythonfmu3 FMUs of FMI 3.0). It
  starts the Python runtime recorded in the FMU's ``resources/python.cfg`` when the host is not
  Python, runs ``prelude.py`` (site folders, requirements), then forwards each FMI call to
  pythonfmu's own binary, shipped beside it (``docs/fmus.md``, "What a host needs").
* ``fmi_host.c``: a minimal FMI 2.0 (and, compiled with ``-DFMI3``, FMI 3.0) co-simulation host with
  no Python in it, used by
  ``quadfmu check`` and the tests.

The compiler is ``$CC`` or ``cc``/``gcc`` on the PATH. The launcher is compiled against the headers
of the Python that builds the FMU (its ``PyConfig`` layout is that version's).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import site
import subprocess
import sys
import sysconfig
from importlib import metadata
from pathlib import Path

import fmpy

from .errors import NativeBuildError

__all__ = ["CSRC", "FMI_HEADERS", "LAUNCHED_BINARY", "NativeBuildError", "compile_host", "compile_launcher",
           "compile_shared", "compiler", "python_runtime", "runtime_config"]

CSRC = Path(__file__).resolve().parent / "csrc"
FMI_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"
LAUNCHED_BINARY = "libpythonfmu-export.so"  # the name fmi2_launcher.c loads pythonfmu's binary by
_FLAGS = ["-O2", "-Wall", "-Wextra", "-Wno-unused-parameter", "-fvisibility=hidden"]


def compiler() -> str | None:
    """The C compiler: ``$CC`` if set, else ``cc`` or ``gcc`` on the PATH, else ``None``."""
    cc = os.environ.get("CC")
    return shutil.which(cc) if cc else (shutil.which("cc") or shutil.which("gcc"))


def _run(args: list[str], what: str) -> None:
    cc = compiler()
    if cc is None:
        raise NativeBuildError(f"{what}: no C compiler (set CC, or install gcc)")
    proc = subprocess.run([cc, *args], capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        raise NativeBuildError(f"{what}: {Path(cc).name} failed: {(proc.stderr or proc.stdout).strip()[-2000:]}")


def compile_shared(sources: list[Path], out: Path, includes: list[Path] = (), libs: list[str] = ()) -> Path:
    """Compile C ``sources`` into the shared library ``out`` (stripped); returns ``out``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    args = ["-shared", "-fPIC", *_FLAGS, "-s"] + [f"-I{p}" for p in includes]
    _run([*args, "-o", str(out), *map(str, sources), *libs], out.name)
    return out


def _cache_folder(cache: Path | None) -> Path:
    return Path(cache) if cache else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "quadrotor-fmi"


def _cached(name: str, key: str, cache: Path | None, make) -> Path:
    """``make(path)`` once per ``key`` into the cache folder; concurrent builders each write their own file."""
    out = _cache_folder(cache) / f"{name}-{hashlib.sha256(key.encode()).hexdigest()[:12]}"
    if not out.is_file():
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_name(f"{out.name}.{os.getpid()}.partial")
        make(partial)
        os.replace(partial, out)
    return out


def _sources_key(*names: str) -> str:
    return "".join(f"{n}\0{(CSRC / n).read_text(encoding='utf-8')}\0" for n in names)


def compile_launcher(cache: Path | None = None, fmi: int = 2) -> Path:
    """The launcher of the pythonfmu FMUs (FMI 2.0) or of the pythonfmu3 FMUs (``fmi=3``), compiled for
    this Python (cached by sources and Python)."""
    include = Path(sysconfig.get_paths()["include"])
    if not (include / "Python.h").is_file():
        raise NativeBuildError(f"the launcher needs Python's C headers, not found in {include} "
                               f"(on Debian: apt-get install python{sysconfig.get_python_version()}-dev)")
    source = f"fmi{fmi}_launcher.c"
    key = f"{sys.version}\0{include}\0{compiler()}\0" + _sources_key(source, "pystart.c", "pystart.h")
    return _cached(f"fmi{fmi}_launcher", key, cache, lambda out: compile_shared(
        [CSRC / source, CSRC / "pystart.c"], out, [CSRC, FMI_HEADERS, include], ["-ldl", "-lpthread"]))


def compile_host(cache: Path | None = None, fmi: int = 2) -> Path:
    """The plain C host (``fmi_host.c``) for FMI ``fmi`` (2 or 3), compiled once into ``cache`` (default: a
    user cache)."""
    name, define = f"fmi{fmi}_host", ["-DFMI3"] if fmi == 3 else []
    return _cached(name, f"{compiler()}\0{fmi}\0" + _sources_key("fmi_host.c"), cache, lambda out: _run(
        [*_FLAGS, *define, f"-I{FMI_HEADERS}", "-o", str(out), str(CSRC / "fmi_host.c"), "-ldl"], name))


def _site_folders(requirements: tuple[str, ...]) -> list[str]:
    """The build's site folders: this interpreter's, then wherever a requirement was found."""
    folders = list(site.getsitepackages())
    if site.ENABLE_USER_SITE:
        folders.append(site.getusersitepackages())
    for spec in requirements:
        name = spec.split(">=")[0].strip()
        try:
            folders.append(str(metadata.distribution(name).locate_file("")))
        except metadata.PackageNotFoundError:
            pass
    seen = []
    for f in map(os.path.abspath, folders):
        if os.path.isdir(f) and f not in seen:
            seen.append(f)
    return seen


def python_runtime(requirements: tuple[str, ...] = ()) -> dict[str, object]:
    """What an FMU built by this interpreter needs to start it in a host that is not Python."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    soname = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or ""
    return {
        "version": sysconfig.get_python_version(),
        "full_version": ".".join(map(str, sys.version_info[:3])),
        "libpython": os.path.join(libdir, soname),
        "home": sys.base_prefix,
        "stdlib": sysconfig.get_path("stdlib"),
        "executable": getattr(sys, "_base_executable", sys.executable),
        "site": _site_folders(requirements),
    }


def runtime_config(runtime: dict[str, object], binary: str, platform: str = "linux64") -> str:
    """``resources/python.cfg``: the runtime as ``key = value`` lines (``site`` repeated)."""
    lines = [f"# The Python runtime this FMU was built with, read by its launcher binaries/{platform}/{binary}",
             "# when the host is not Python. On another machine: the same Python at these paths, or rebuild",
             "# the FMU there with `quadfmu build`."]
    for key, value in runtime.items():
        for v in value if isinstance(value, list) else [value]:
            lines.append(f"{key} = {v}")
    return "\n".join(lines) + "\n"
