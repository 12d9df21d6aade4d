"""The FMU's prelude: run by its launcher (pystart.c) before pythonfmu imports the slave.

Copied into each FMU as ``resources/quadfmu_prelude.py`` and executed in a namespace of its own
(it is not imported, so FMUs of different builds never share it). It must only use the standard
library: it runs before the build's site folders are on the path.

``prepare(resources, started_here)`` returns ``""`` when the FMU can run, else one message that
says what is missing and how to fix it; it never raises.
"""

from __future__ import annotations

import os
import sys


def _config(resources: str) -> list[tuple[str, str]]:
    with open(os.path.join(resources, "python.cfg"), encoding="utf-8") as f:
        return [(k.strip(), v.strip()) for k, _, v in (line.partition("=") for line in f)
                if k.strip() and not k.startswith("#")]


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


def add_site_folders(folders: list[str]) -> None:
    """Put the build's site folders first on ``sys.path``, with their ``.pth`` files."""
    import site

    present = [f for f in folders if os.path.isdir(f)]
    sys.path[0:0] = [f for f in present if f not in sys.path]
    for folder in present:
        site.addsitedir(folder)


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
    """Make this interpreter ready for the FMU in ``resources``; ``""`` or what is wrong."""
    try:
        config = _config(resources)
        folders = [v for k, v in config if k == "site"]
        if started_here:
            add_site_folders(folders)
        problems = missing_requirements(_requirements(resources))
        if not problems:
            return ""
        where = f"Python {sys.version.split()[0]} at {sys.prefix}"
        if started_here:
            where += " with the build's site folders " + (", ".join(folders) or "(none recorded)")
        specs = " ".join(p.split(" (")[0] for p in problems)
        return (f"the FMU needs {', '.join(problems)}; {where} does not provide it. Install it "
                f"({sys.executable} -m pip install '{specs}'), or rebuild the FMU with `quadfmu build` in an "
                "environment that has it")
    except Exception as exc:  # the launcher turns any answer into a log message, so never raise
        return f"the FMU's prelude failed: {type(exc).__name__}: {exc}"
