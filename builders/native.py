"""The project's C code: the FMUs' Python launcher and a plain C FMI host, compiled with the C compiler.

``builders/csrc/`` holds the sources:

* ``pyruntime.c`` + ``pyfind.c``: ``libquadfmu-python.so.1``, shipped in every FMU and shared by all
  of them in a process (one per soname): it finds a CPython 3.10+ on the machine (``pyfind.c``)
  and starts it once per process when the host is not Python. Compiled against the stable ABI.
* ``fmi2_launcher.c`` + ``pystart.c``: the binary of every pythonfmu FMU the project builds
  (``fmi3_launcher.c`` + ``pystart.c`` for the pythonfmu3 FMUs of FMI 3.0), linked against that
  library. It has Python started, runs ``prelude.py`` (the Python's fitness, requirements), then
  forwards each FMI call to pythonfmu's own binary, shipped beside it (``docs/fmus.md``, "Taking an
  FMU to another machine").
* ``fmi_host.c``: a minimal FMI 2.0 (and, compiled with ``-DFMI3``, FMI 3.0) co-simulation host with
  no Python in it, used by
  ``quadfmu check`` and the tests.

The compiler is ``$CC`` or ``cc``/``gcc`` on the PATH. The runtime library needs Python's headers
(any CPython 3.10+; ``Py_LIMITED_API`` keeps it to the stable ABI); the launcher needs none.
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
from .platforms import LINUX

__all__ = ["CSRC", "FMI_HEADERS", "LAUNCHED_BINARY", "RUNTIME_BINARY", "NativeBuildError", "compile_host",
           "compile_launcher", "compile_runtime", "compile_shared", "compiler", "python_runtime", "runtime_config"]

CSRC = Path(__file__).resolve().parent / "csrc"
FMI_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"
LAUNCHED_BINARY = "libpythonfmu-export.so"  # the name fmi2_launcher.c loads pythonfmu's binary by
RUNTIME_BINARY = "libquadfmu-python.so.1"  # the soname of the shared runtime (pyruntime.h)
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


def compile_runtime(cache: Path | None = None) -> Path:
    """``libquadfmu-python.so.1``: the Python runtime that all the project's FMUs in a process share
    (``pyruntime.c`` and ``pyfind.c``), compiled against the stable ABI of CPython 3.10 (cached by
    sources)."""
    include = Path(sysconfig.get_paths()["include"])
    if not (include / "Python.h").is_file():
        raise NativeBuildError(f"the launcher needs Python's C headers, not found in {include} "
                               f"(on Debian: apt-get install python{sysconfig.get_python_version()}-dev)")
    key = f"{include}\0{compiler()}\0" + _sources_key("pyruntime.c", "pyfind.c", "pyruntime.h")
    return _cached("libquadfmu-python", key, cache, lambda out: compile_shared(
        [CSRC / "pyruntime.c", CSRC / "pyfind.c"], out, [CSRC, include],
        [f"-Wl,-soname,{RUNTIME_BINARY}", "-Wl,-z,nodelete", "-ldl", "-lpthread"]))


def compile_launcher(cache: Path | None = None, fmi: int = 2) -> Path:
    """The launcher of the pythonfmu FMUs (FMI 2.0) or of the pythonfmu3 FMUs (``fmi=3``), linked
    against :func:`compile_runtime`'s library, which the FMU ships beside it (cached by sources)."""
    runtime = compile_runtime(cache)
    source = f"fmi{fmi}_launcher.c"
    key = f"{compiler()}\0{runtime.name}\0" + _sources_key(source, "pystart.c", "pystart.h", "pyruntime.h")
    return _cached(f"fmi{fmi}_launcher", key, cache, lambda out: compile_shared(
        [CSRC / source, CSRC / "pystart.c"], out, [CSRC, FMI_HEADERS],
        [str(runtime), "-Wl,-rpath,$ORIGIN", "-Wl,--enable-new-dtags", "-ldl", "-lpthread"]))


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


def runtime_config(runtime: dict[str, object], binary: str, platform: str = LINUX.fmi2) -> str:
    """``resources/python.cfg``: the runtime as ``key = value`` lines (``site`` repeated)."""
    lines = [f"# The Python runtime this FMU was built with, tried by its launcher binaries/{platform}/{binary}",
             "# when the host is not Python and QUADFMU_PYTHON names none; where it is not there, the launcher",
             "# looks for the machine's own CPython 3.10+ (docs/fmus.md, \"Taking an FMU to another machine\")."]
    for key, value in runtime.items():
        for v in value if isinstance(value, list) else [value]:
            lines.append(f"{key} = {v}")
    return "\n".join(lines) + "\n"
