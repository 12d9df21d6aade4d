"""The FMU's prelude: run by its launcher (pystart.c) before pythonfmu imports the slave.

Copied into each FMU as ``resources/quadfmu_prelude.py`` and executed in a namespace of its own
(it is not imported, so FMUs of different builds never share it). It must only use the standard
library, and run on any Python the launcher may have found (it refuses the ones the FMU cannot
run on by name); the site folders of that Python are on the path already (pyruntime.c).

``prepare(resources, started_here)`` returns ``""`` when the FMU can run, else one message that
says what is missing and how to fix it; ``running()`` says which Python it runs on, for the host's
log. Neither raises.
"""

from __future__ import annotations

import os
import sys

OLDEST = (3, 10)  # the oldest CPython the FMU's code runs on (docs/fmus.md)


def _requirements(resources: str) -> list[tuple[str, str]]:
    """``(name, minimum version)`` pairs of ``requirements.txt`` (lines ``name>=X.Y``; comments skipped)."""
    out = []
    with open(os.path.join(resources, "requirements.txt"), encoding="utf-8") as f:
        for line in f:
            spec = line.split("#", 1)[0].strip()
            if spec:
                name, _, minimum = spec.partition(">=")
                out.append((name.strip(), minimum.strip()))
    return out


def _release(version: str) -> tuple[int, ...]:
    parts = []
    for part in version.split("."):
        digits = "".join(c for c in part if c.isdigit()) if part[:1].isdigit() else ""
        if not digits:
            break
        parts.append(int(digits))
    return tuple(parts)


def unfit_python() -> str:
    """Why this interpreter cannot run the FMU, or ``""``."""
    import sysconfig

    version = sys.version.split()[0]
    if sys.implementation.name != "cpython":
        return f"this process runs {sys.implementation.name} {version}; the FMU's binary needs CPython"
    if sys.version_info[:2] < OLDEST:
        return f"this process runs Python {version}; the FMU needs CPython {OLDEST[0]}.{OLDEST[1]} or newer"
    if sysconfig.get_config_var("Py_GIL_DISABLED"):
        return (f"this process runs a free-threaded build of Python {version}, which has no stable ABI for "
                "pythonfmu's binary; use the standard build")
    return ""


def missing_requirements(requirements: list[tuple[str, str]]) -> list[str]:
    """The requirements this interpreter cannot satisfy, each with what it found."""
    from importlib import metadata

    problems = []
    for name, minimum in requirements:
        try:
            found = metadata.version(name)
        except metadata.PackageNotFoundError:
            problems.append(f"{name}>={minimum} (not installed)" if minimum else f"{name} (not installed)")
            continue
        if minimum and _release(found) < _release(minimum):
            problems.append(f"{name}>={minimum} (found {found})")
    return problems


def prepare(resources: str, started_here: bool) -> str:
    """Check that this interpreter can run the FMU in ``resources``; ``""`` or what is wrong."""
    try:
        unfit = unfit_python()
        if unfit:
            return unfit
        problems = missing_requirements(_requirements(resources))
        if not problems:
            return ""
        how = "started by the FMU's launcher" if started_here else "of the host"
        where = f"Python {sys.version.split()[0]} at {sys.prefix} ({how})"
        specs = " ".join(p.split(" (")[0] for p in problems)
        return (f"the FMU needs {', '.join(problems)}; {where} does not provide it. Install it "
                f"({sys.executable} -m pip install '{specs}'), or point the FMU at a Python that has it "
                "with QUADFMU_PYTHON")
    except Exception as exc:  # the launcher turns any answer into a log message, so never raise
        return f"the FMU's prelude failed: {type(exc).__name__}: {exc}"


def running() -> str:
    """Which Python the FMU runs on, for the host's log: its version and home (``sys.base_prefix``). FMUs that
    share a process share one interpreter, so every FMU of a process names the same one."""
    try:
        return f"the FMU runs on Python {sys.version.split()[0]} at {sys.base_prefix or sys.prefix}"
    except Exception as exc:  # never raise: see prepare
        return f"the FMU runs on a Python that does not say which ({type(exc).__name__})"
