"""Running FMUs in hosts that are not Python: fmusim and the project's C host (``quadfmu check``).

Each run is a fresh process with a clean environment (``PATH``, ``HOME``, ``TMPDIR`` and ``LANG`` only),
so that a pass means the FMU needs no set-up by the user. The C host is compiled from the builder's
sources (:func:`builders.native.compile_host`); the FMU is read with the FMI layer.
"""

from __future__ import annotations

import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from builders import native, platforms
from builders.platforms import LINUX, WINDOWS, Platform

from .fmi.archive import safe_extract
from .fmi.kinds import kind, shape
from .fmi.loader import inspect_fmu
from .wine import Wine, find_wine

__all__ = ["CheckResult", "HostRun", "check_fmu", "clean_environment", "find_fmusim", "run_c_host", "run_fmusim"]


_ERROR_PREFIXES = ("[3]", "[4]", "[Error]", "[Fatal]")  # the C host's and fmusim's error lines


@dataclass(frozen=True)
class HostRun:
    """One run of a host process: its exit code, what it printed on both streams, the result rows."""

    host: str
    returncode: int
    log: str
    columns: list[str]
    rows: list[list[float]]

    @property
    def why(self) -> str:
        """The errors the FMU logged, then the host's last line."""
        lines = [line.strip() for line in self.log.splitlines() if line.strip()]
        errors = [line for line in lines if line.startswith(_ERROR_PREFIXES)]
        return " / ".join(dict.fromkeys(errors + lines[-1:])) or "no message"


@dataclass(frozen=True)
class CheckResult:
    """What :func:`check_fmu` found for one FMU."""

    fmu: Path
    host: str
    ok: bool
    detail: str
    seconds: float

    def __str__(self) -> str:
        verdict = "works" if self.ok else "does not work"
        return f"{self.fmu}: {verdict} in {self.host} ({self.seconds:.2f} s): {self.detail}"


_WINDOWS_KEPT = ("SYSTEMROOT", "SYSTEMDRIVE", "WINDIR", "COMSPEC", "TEMP", "TMP", "USERPROFILE", "APPDATA",
                 "LOCALAPPDATA", "PROGRAMDATA", "PATHEXT")  # what a Windows program needs to start at all


def clean_environment() -> dict[str, str]:
    """The environment of a user who set nothing up: no ``PYTHON*``, no ``LD_*`` variables (on Windows: the
    system's own folders on the PATH, and the variables every program needs)."""
    if sys.platform == "win32":
        root = os.environ.get("SYSTEMROOT", r"C:\Windows")
        env = {k: os.environ[k] for k in _WINDOWS_KEPT if k in os.environ}
        env["PATH"] = f"{root}\\system32;{root}"
        return env
    env = {"PATH": "/usr/local/bin:/usr/bin:/bin", "HOME": os.environ.get("HOME", "/"), "LANG": "C.UTF-8"}
    if "TMPDIR" in os.environ:
        env["TMPDIR"] = os.environ["TMPDIR"]
    return env


def find_fmusim(explicit: Path | None = None) -> Path | None:
    """``explicit`` if given (it must be an executable file), else ``fmusim`` on the PATH, else ``None``."""
    if explicit is not None:
        path = Path(explicit)
        if not (path.is_file() and os.access(path, os.X_OK)):
            raise FileNotFoundError(f"--host {explicit}: not an executable file")
        return path
    found = shutil.which("fmusim")
    return Path(found) if found else None


def _read_rows(text: str, header: bool) -> tuple[list[str], list[list[float]]]:
    lines = list(csv.reader(text.splitlines()))
    columns = [c.strip() for c in lines[0]] if header and lines else []
    return columns, [[float(v) for v in line] for line in lines[1 if header else 0:] if line]


def run_fmusim(fmusim: Path, fmu: Path, stop: float, step: float, start: dict[str, float | str] | None = None,
               timeout: float = 120.0, env: dict[str, str] | None = None, wrapper: tuple[str, ...] = ()) -> HostRun:
    """Simulate ``fmu`` (co-simulation) in fmusim from 0 to ``stop``, output every ``step``.

    ``env`` replaces :func:`clean_environment`; ``wrapper`` is a command that runs fmusim's command
    line given after it (e.g. one that enters a mount namespace first).
    """
    with tempfile.TemporaryDirectory(prefix="quadfmu-fmusim-") as tmp:
        out = Path(tmp) / "out.csv"
        args = [str(fmusim), "--interface-type", "cs", "--logging-on", "--stop-time", repr(stop),
                "--output-interval", repr(step), "--output-file", str(out)]
        for name, value in (start or {}).items():
            args += ["--start-value", name, value if isinstance(value, str) else repr(value)]
        proc = _run([*wrapper, *args, str(fmu)], timeout, env)
        columns, rows = _read_rows(out.read_text(encoding="utf-8"), True) if out.is_file() else ([], [])
    return HostRun(f"fmusim ({fmusim})", proc.returncode, proc.stdout + proc.stderr, columns, rows)


def run_c_host(fmu: Path, stop: float, step: float, outputs: list[str], start: dict[str, float | str] | None = None,
               rounds: int = 1, alive: int = 1, timeout: float = 120.0, host: Path | None = None,
               env: dict[str, str] | None = None, platform: Platform = LINUX, preload: Path | None = None,
               under: Path | None = None) -> HostRun:
    """Run ``fmu`` in the project's C host (``builders/csrc/fmi_host.c``, of the FMU's FMI version).

    ``rounds`` times, ``alive`` instances at once; rows are ``round, instance, time, *outputs``.
    ``env`` replaces :func:`clean_environment`. With ``platform=WINDOWS`` the Windows host runs the FMU's
    Windows binary under wine (:mod:`cosim.wine`). ``preload`` is a library the host loads first (a Python
    library, as a host that embeds Python has). ``under`` is the folder the FMU is unpacked in (default the
    system's temporary folder).
    """
    md = inspect_fmu(Path(fmu).stem, Path(fmu))
    refs = {v.name: v.valueReference for v in md.modelVariables}
    unknown = [n for n in [*outputs, *(start or {})] if n not in refs]
    if unknown:
        raise KeyError(f"{fmu}: no variable {unknown[0]!r}")
    fmi3 = md.fmiVersion.startswith("3.")
    host = host or native.compile_host(fmi=3 if fmi3 else 2, platform=platform)
    wine = None
    if platform is WINDOWS and platforms.host() is not WINDOWS:  # Windows' binary on Linux: under wine
        wine = find_wine()
        if wine is None:
            raise FileNotFoundError("wine is not installed (Debian: apt-get install wine wine64); the Windows host "
                                    "runs under it")
        wine.start()
    with tempfile.TemporaryDirectory(prefix="quadfmu-chost-", dir=under) as tmp:
        safe_extract(fmu, Path(tmp), str(fmu))
        binary = Path(tmp, "binaries", platform.folder(md.fmiVersion),
                      md.coSimulation.modelIdentifier + platform.suffix)
        if not binary.is_file():
            raise FileNotFoundError(f"no binary for {platform.folder(md.fmiVersion)} (binaries/"
                                    f"{platform.folder(md.fmiVersion)}/{binary.name} is missing)")
        folder = Path(tmp, "resources")
        if wine:
            resources = Wine.path(folder) + "\\" if fmi3 else Wine.uri(folder)
        else:
            resources = str(folder) + "/" if fmi3 else folder.as_uri()
        args = ["-l", "-r", str(rounds), "-a", str(alive)]
        if preload is not None:
            args += ["-p", Wine.path(preload) if wine else str(preload)]
        for name, value in (start or {}).items():
            args += ["-s", f"{refs[name]}={value!r}"]
        args += [Wine.path(binary) if wine else str(binary), resources, md.guid, repr(stop), repr(step)]
        args += [str(refs[n]) for n in outputs]
        if wine:
            proc = wine.run([str(host), *args], env if env is not None else clean_environment(), timeout)
        else:
            proc = _run([str(host), *args], timeout, env)
    _, rows = _read_rows(proc.stdout, False)
    name = f"the Windows C host under wine ({host})" if wine else f"the C host ({host})"
    return HostRun(name, proc.returncode, proc.stderr, ["round", "instance", "time", *outputs], rows)


def _run(args: list[str], timeout: float, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(args, capture_output=True, text=True, timeout=timeout,
                              env=env if env is not None else clean_environment())
    except subprocess.TimeoutExpired as exc:
        out = (exc.stdout or b"").decode(errors="replace") if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        return subprocess.CompletedProcess(args, -9, out, f"timed out after {timeout:g} s")


def check_fmu(fmu: Path, fmusim: Path | None = None, stop: float = 1.0, step: float = 0.01,
              platform: Platform = LINUX, env: dict[str, str] | None = None) -> CheckResult:
    """Run ``fmu`` once in a fresh non-Python host: fmusim when given, else the project's C host of
    ``platform`` (Windows: under wine), with ``env`` (default :func:`clean_environment`).

    It works when the host exits 0 having written a finite row for every step.
    """
    fmu = Path(fmu)
    started = time.perf_counter()
    if fmusim is not None:
        run = run_fmusim(fmusim, fmu, stop, step)
    else:
        md = inspect_fmu(fmu.stem, fmu)
        outputs = [v.name for v in md.modelVariables if v.causality == "output" and kind(v) == "Real"
                   and not shape(v)][:8]
        run = run_c_host(fmu, stop, step, outputs, env=env, platform=platform)
    seconds = time.perf_counter() - started
    steps = round(stop / step)
    values = [v for row in run.rows for v in row]
    if run.returncode == 0 and len(run.rows) >= steps and all(math.isfinite(v) for v in values):
        return CheckResult(fmu, run.host, True, f"{steps} steps of {step:g} s, exit 0", seconds)
    why = run.why
    if run.returncode == 0:
        why = f"{len(run.rows)} of {steps} rows, or a non-finite value; {why}"
    return CheckResult(fmu, run.host, False, f"exit {run.returncode}: {why}", seconds)
