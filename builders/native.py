"""The project's C code: the FMUs' Python launcher and a plain C FMI host, for Linux and Windows.

``builders/csrc/`` holds the sources. The FMI logic is written once; each system has a seam of two
files, ``platform_<system>.c`` (loading libraries, files, locks) and ``pyfind_<system>.c`` (finding a
Python), named by :attr:`builders.platforms.Platform.seam`:

* ``pyruntime.c`` + ``pyfind_common.c`` + the seam: the Python runtime, which finds a CPython 3.10+ on
  the machine and starts it once per process when the host is not Python. On Linux it is
  ``libquadfmu-python.so.1``, shipped in every FMU and shared by all of them in a process (one per
  soname); on Windows it is linked into each launcher.
* ``fmi2_launcher.c`` + ``pystart.c``: the binary of every pythonfmu FMU the project builds
  (``fmi3_launcher.c`` + ``pystart.c`` for the pythonfmu3 FMUs of FMI 3.0). It has Python started,
  runs ``prelude.py`` (the Python's fitness, requirements), then forwards each FMI call to
  pythonfmu's own binary, shipped beside it (``docs/fmus.md``, "Taking an FMU to another machine").
* ``fmi_host.c``: a minimal FMI 2.0 (and, compiled with ``-DFMI3``, FMI 3.0) co-simulation host with
  no Python in it, used by ``quadfmu check`` and the tests.

Where the files come from, per platform (:func:`toolchain`):

1. **prebuilt**: a wheel carries them, compiled when the wheel was built (``builders/prebuild.py``,
   with zig), and they are used while their sources are the ones in ``csrc/``;
2. ``$CC`` (Linux) or ``$QUADFMU_MINGW_CC`` (Windows) when set;
3. ``zig cc`` from PyPI's ``ziglang`` where it is installed (``QUADFMU_TOOLCHAIN=zig`` requires it,
   ``=system`` leaves it out): one toolchain for both targets, and Linux binaries that need
   glibc 2.17 at most (``x86_64-linux-gnu.2.17``, the manylinux2014 floor);
4. ``cc``/``gcc`` on the PATH for Linux; mingw-w64's ``x86_64-w64-mingw32-gcc`` for Windows (Debian:
   ``apt-get install gcc-mingw-w64-x86-64``), libgcc linked statically.

Either way the DLLs import nothing but Windows' own libraries, and no Python headers are needed:
Python's functions are looked up at run time (``pyapi.h``). The FMI headers are in ``csrc/fmi``.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
from importlib import metadata
from pathlib import Path

from .errors import NativeBuildError
from .platforms import LINUX, PLATFORMS, WINDOWS, Platform, host

__all__ = ["CSRC", "FMI_HEADERS", "LAUNCHED_BINARY", "LINUX_HINT", "MINGW_HINT", "PREBUILT", "RUNTIME_BINARY",
           "NativeBuildError", "buildable_platforms", "compile_host", "compile_launcher", "compile_runtime",
           "compile_shared", "compiler", "launcher_binaries", "python_runtime", "runtime_config",
           "sources_digest", "toolchain", "zig"]

CSRC = Path(__file__).resolve().parent / "csrc"
FMI_HEADERS = CSRC / "fmi"
PREBUILT = Path(__file__).resolve().parent / "prebuilt"  # written into a wheel by builders/prebuild.py
LAUNCHED_BINARY = LINUX.pythonfmu_binary  # the name the Linux launcher loads pythonfmu's binary by (platform.h)
RUNTIME_BINARY = "libquadfmu-python.so.1"  # the soname of the shared runtime (pyruntime.h)
_FLAGS = ["-O2", "-Wall", "-Wextra", "-Wno-unused-parameter", "-fvisibility=hidden"]
_SYSTEM_FLAGS = {"linux": [], "windows": ["-static-libgcc", "-D__USE_MINGW_ANSI_STDIO=1"]}
_SYSTEM_LIBS = {"linux": ["-ldl", "-lpthread"], "windows": ["-ladvapi32"]}
_HOST_FLAGS = {"linux": [], "windows": ["-municode"]}  # the C host's wmain takes wide arguments on Windows
MINGW = "x86_64-w64-mingw32-gcc"
MINGW_HINT = ("install PyPI's ziglang (pip install ziglang) or MSYS2's mingw-w64 gcc, or set QUADFMU_MINGW_CC"
              if sys.platform == "win32" else
              "install mingw-w64 (Debian and Ubuntu: apt-get install gcc-mingw-w64-x86-64) or PyPI's ziglang (pip "
              "install ziglang), or set QUADFMU_MINGW_CC")
"""How to get a compiler for Windows, on this machine."""
LINUX_HINT = ("set CC, or install gcc or PyPI's ziglang" if sys.platform.startswith("linux") else
              "install PyPI's ziglang (pip install ziglang): only zig compiles for Linux on this machine")
"""How to get a compiler for Linux, on this machine."""
ZIG_TARGETS = {"linux": "x86_64-linux-gnu.2.17", "windows": "x86_64-windows-gnu"}
_EXPLICIT = {"linux": "CC", "windows": "QUADFMU_MINGW_CC"}


def compiler(platform: Platform = LINUX) -> str | None:
    """The system's C compiler for ``platform``, or ``None``: ``$CC`` (Linux) or ``$QUADFMU_MINGW_CC`` (Windows) if
    set; else for Windows mingw-w64's ``x86_64-w64-mingw32-gcc`` (on Windows itself also a ``gcc`` on the PATH,
    as MSYS2's is), and for Linux ``cc`` or ``gcc`` on the PATH of a Linux machine only: elsewhere they compile for
    their own system, and only zig crosses to Linux."""
    cc = os.environ.get(_EXPLICIT[platform.system])
    if cc:
        return shutil.which(cc)
    here = host()
    if platform.system == "windows":
        return shutil.which(MINGW) or (shutil.which("gcc") if here is WINDOWS else None)
    return (shutil.which("cc") or shutil.which("gcc")) if here is LINUX else None


def zig(platform: Platform = LINUX) -> list[str] | None:
    """``zig cc`` for ``platform``'s target, from PyPI's ``ziglang``, or ``None`` where it is not installed."""
    if importlib.util.find_spec("ziglang") is None:
        return None
    return [sys.executable, "-m", "ziglang", "cc", "-target", ZIG_TARGETS[platform.system]]


def toolchain(platform: Platform = LINUX) -> list[str] | None:
    """The command that compiles C for ``platform`` (see the module's docstring), or ``None``."""
    choice = os.environ.get("QUADFMU_TOOLCHAIN", "")
    if choice == "zig":
        command = zig(platform)
        if command is None:
            raise NativeBuildError("QUADFMU_TOOLCHAIN=zig, but PyPI's ziglang is not installed (pip install ziglang)")
        return command
    if not (os.environ.get(_EXPLICIT[platform.system]) or choice == "system"):
        command = zig(platform)
        if command:
            return command
    cc = compiler(platform)
    return [cc] if cc else None


def _prebuilt(name: str) -> Path | None:
    """The prebuilt file ``name`` (``<platform>/<what>``) of a wheel, while its sources are the ones here."""
    manifest = PREBUILT / "manifest.json"
    if not manifest.is_file():
        return None
    recorded = json.loads(manifest.read_text(encoding="utf-8"))
    path = PREBUILT / recorded["files"].get(name, "-")
    return path if recorded.get("sources") == sources_digest() and path.is_file() else None


def sources_digest() -> str:
    """A hash of every C source and header in ``csrc/`` (and ``csrc/fmi/``), the same on every system.

    The files are taken in the order of their relative POSIX paths as UTF-8 bytes (Windows would sort
    its paths without regard to case), and each file's line endings are read as ``\\n``, so that a
    checkout that turned them into ``\\r\\n`` (git's ``core.autocrlf`` on Windows) finds the prebuilt
    files of a wheel made from the same sources: a C compiler reads both alike.
    """
    h = hashlib.sha256()
    files = {p.relative_to(CSRC).as_posix().encode(): p for p in CSRC.rglob("*") if p.suffix in (".c", ".h")}
    for name in sorted(files):
        h.update(name + b"\0" + files[name].read_bytes().replace(b"\r\n", b"\n") + b"\0")
    return h.hexdigest()[:16]


def buildable_platforms() -> tuple[Platform, ...]:
    """The platforms whose binaries this machine has prebuilt or can compile."""
    return tuple(p for p in PLATFORMS if _prebuilt(f"{p.fmi2}/fmi2_launcher") or toolchain(p) is not None)


def _run(args: list[str], what: str, platform: Platform = LINUX) -> None:
    command = toolchain(platform)
    if command is None:
        how = MINGW_HINT if platform.system == "windows" else LINUX_HINT
        raise NativeBuildError(f"{what}: no C compiler for {platform.fmi2} ({how})")
    proc = subprocess.run([*command, *args], capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        name = "zig cc" if "ziglang" in command else Path(command[0]).name
        raise NativeBuildError(f"{what}: {name} failed: {(proc.stderr or proc.stdout).strip()[-2000:]}")


def compile_shared(sources: list[Path], out: Path, includes: list[Path] = (), libs: list[str] = (),
                   platform: Platform = LINUX) -> Path:
    """Compile C ``sources`` into the shared library ``out`` for ``platform`` (stripped); returns ``out``."""
    out.parent.mkdir(parents=True, exist_ok=True)
    pic = ["-fPIC"] if platform.system == "linux" else []  # a DLL is relocatable as it is
    args = ["-shared", *pic, *_SYSTEM_FLAGS[platform.system], *_FLAGS, "-s"] + [f"-I{p}" for p in includes]
    _run([*args, "-o", str(out), *map(str, sources), *libs], out.name, platform)
    return out


def _cache_folder(cache: Path | None) -> Path:
    return Path(cache) if cache else Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "quadrotor-fmi"


def _cached(name: str, key: str, cache: Path | None, make, suffix: str = "") -> Path:
    """``make(path)`` once per ``key`` into the cache folder (as ``<name>-<hash><suffix>``); concurrent builders
    each write their own file."""
    out = _cache_folder(cache) / f"{name}-{hashlib.sha256(key.encode()).hexdigest()[:12]}{suffix}"
    if not out.is_file():
        out.parent.mkdir(parents=True, exist_ok=True)
        partial = out.with_name(f"{out.stem}.{os.getpid()}.partial{out.suffix}")
        make(partial)
        os.replace(partial, out)
    return out


def _sources_key(platform: Platform, *extra: str) -> str:
    """What a compiled file depends on: the toolchain, the platform, ``extra`` and every C source and header."""
    return f"{toolchain(platform)}\0{platform}\0{extra}\0{sources_digest()}"


def _runtime_sources(platform: Platform) -> list[Path]:
    return [CSRC / n for n in ("pyruntime.c", "pyfind_common.c", *platform.seam)]


def compile_runtime(cache: Path | None = None) -> Path:
    """``libquadfmu-python.so.1``: the Python runtime that all the project's FMUs in a Linux process share
    (``pyruntime.c``, ``pyfind_common.c`` and the Linux seam): prebuilt, or compiled and cached by sources."""
    prebuilt = _prebuilt("linux64/runtime")
    if prebuilt:
        return prebuilt
    return _cached("libquadfmu-python", _sources_key(LINUX, "runtime"), cache, lambda out: compile_shared(
        _runtime_sources(LINUX), out, [CSRC],
        [f"-Wl,-soname,{RUNTIME_BINARY}", "-Wl,-z,nodelete", *_SYSTEM_LIBS["linux"]]), ".so")


def compile_launcher(cache: Path | None = None, fmi: int = 2, platform: Platform = LINUX) -> Path:
    """The launcher of the pythonfmu FMUs (FMI 2.0) or of the pythonfmu3 FMUs (``fmi=3``) for ``platform``
    (cached by sources). On Linux it is linked against :func:`compile_runtime`'s library, which the FMU
    ships beside it; on Windows the runtime is linked in."""
    prebuilt = _prebuilt(f"{platform.fmi2}/fmi{fmi}_launcher")
    if prebuilt:
        return prebuilt
    main = [CSRC / f"fmi{fmi}_launcher.c", CSRC / "pystart.c"]
    if platform.system == "windows":
        return _cached(f"fmi{fmi}_launcher-{platform.fmi2}", _sources_key(platform, "launcher", fmi), cache,
                       lambda out: compile_shared([*main, *_runtime_sources(platform)], out, [CSRC, FMI_HEADERS],
                                                  _SYSTEM_LIBS["windows"], platform), ".dll")
    runtime = compile_runtime(cache)
    return _cached(f"fmi{fmi}_launcher", _sources_key(LINUX, "launcher", fmi, runtime.name), cache,
                   lambda out: compile_shared([*main, CSRC / LINUX.seam[0]], out, [CSRC, FMI_HEADERS],
                                              [str(runtime), "-Wl,-rpath,$ORIGIN", "-Wl,--enable-new-dtags",
                                               *_SYSTEM_LIBS["linux"]]), ".so")


def launcher_binaries(fmi: int, platform: Platform, cache: Path | None = None) -> dict[str, Path]:
    """The project's files of an FMU's ``binaries/<platform>/`` folder: ``"launcher"`` (named after the model
    in the FMU), and on Linux the runtime library under its soname. Raises :class:`NativeBuildError`."""
    files = {"launcher": compile_launcher(cache, fmi, platform)}
    if platform.system == "linux":
        files[RUNTIME_BINARY] = compile_runtime(cache)
    return files


def compile_host(cache: Path | None = None, fmi: int = 2, platform: Platform = LINUX) -> Path:
    """The plain C host (``fmi_host.c``) for FMI ``fmi`` (2 or 3) and ``platform`` (on Windows an ``.exe``),
    compiled once into ``cache`` (default: a user cache)."""
    prebuilt = _prebuilt(f"{platform.fmi2}/fmi{fmi}_host")
    if prebuilt:
        return prebuilt
    name = f"fmi{fmi}_host" + ("" if platform.system == "linux" else f"-{platform.fmi2}")
    define = ["-DFMI3"] if fmi == 3 else []
    return _cached(name, _sources_key(platform, "host", fmi), cache, lambda out: _run(
        [*_SYSTEM_FLAGS[platform.system], *_HOST_FLAGS[platform.system], *_FLAGS, *define, f"-I{CSRC}",
         f"-I{FMI_HEADERS}", "-o", str(out),
         str(CSRC / "fmi_host.c"), str(CSRC / platform.seam[0]), *_SYSTEM_LIBS[platform.system]], name, platform),
        ".exe" if platform.system == "windows" else "")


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
    if sys.platform == "win32":  # python3X.dll beside python.exe, in an installed and in an embeddable Python
        libdir, soname = sys.base_prefix, f"python3{sys.version_info.minor}.dll"
    else:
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
