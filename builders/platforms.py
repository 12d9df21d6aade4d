"""The platforms the FMUs carry binaries for, named as FMI 2.0 and FMI 3.0 name them: one place for the strings.

FMI 2.0 names a platform folder ``binaries/linux64``, FMI 3.0 ``binaries/x86_64-linux`` (a platform
tuple). :data:`LINUX` and :data:`WINDOWS` are the ones the builders write; another platform
(aarch64-linux, darwin) is one more :class:`Platform` here, a ``platform_*.c`` and a ``pyfind_*.c``
in ``builders/csrc``.
"""

from __future__ import annotations

import platform as _platform
import sys
from dataclasses import dataclass

__all__ = ["LINUX", "PLATFORMS", "WINDOWS", "Platform", "binary_folder", "host", "host_name", "platform_named"]


@dataclass(frozen=True)
class Platform:
    """One platform: its folder under ``binaries/`` in FMI 2.0 and in FMI 3.0, its shared library suffix,
    the C files of its seam (``builders/csrc``) and the name of pythonfmu's binary there."""

    fmi2: str
    fmi3: str
    suffix: str
    system: str  # "linux" or "windows": picks the seam's C files and the compiler flags
    pythonfmu_binary: str

    def folder(self, fmi: int | str) -> str:
        """The folder for FMI version ``fmi`` (2 or 3, or a model description's ``fmiVersion``)."""
        return self.fmi3 if str(fmi).startswith("3") else self.fmi2

    @property
    def title(self) -> str:
        """The platform as a person names it: ``Linux x86-64``, ``Windows x86-64``."""
        return {"linux": "Linux", "windows": "Windows"}[self.system] + " x86-64"

    @property
    def seam(self) -> tuple[str, str]:
        """The C files of this system's seam: how it loads libraries, and how it finds a Python."""
        return {"linux": ("platform_posix.c", "pyfind_posix.c"),
                "windows": ("platform_windows.c", "pyfind_windows.c")}[self.system]


LINUX = Platform("linux64", "x86_64-linux", ".so", "linux", "libpythonfmu-export.so")
"""Linux on x86-64: ``binaries/linux64`` (FMI 2.0), ``binaries/x86_64-linux`` (FMI 3.0), ``.so``."""

WINDOWS = Platform("win64", "x86_64-windows", ".dll", "windows", "pythonfmu-export.dll")
"""Windows on x86-64: ``binaries/win64`` (FMI 2.0), ``binaries/x86_64-windows`` (FMI 3.0), ``.dll``."""

PLATFORMS = (LINUX, WINDOWS)


def platform_named(name: str) -> Platform:
    """The platform of an FMI 2.0 or 3.0 folder name (``linux64``, ``x86_64-windows``...); ``ValueError``."""
    for p in PLATFORMS:
        if name in (p.fmi2, p.fmi3):
            return p
    raise ValueError(f"unknown platform {name!r}; known: {', '.join(p.fmi2 for p in PLATFORMS)} (FMI 2.0 names) "
                     f"or {', '.join(p.fmi3 for p in PLATFORMS)} (FMI 3.0 names)")


_X86_64 = ("x86_64", "amd64")  # platform.machine() on Linux, on Windows


def host(system: str | None = None, machine: str | None = None) -> Platform | None:
    """The platform of this machine (or of ``system``, as :data:`sys.platform` names it, and ``machine``, as
    :func:`platform.machine` does), or ``None`` where the FMUs carry no binaries for it (macOS, aarch64)."""
    system = sys.platform if system is None else system
    machine = (_platform.machine() if machine is None else machine).lower()
    if machine not in _X86_64:
        return None
    return {"linux": LINUX, "win32": WINDOWS}.get(system)


def host_name() -> str:
    """This machine's system and processor, as a person reads them (``Windows AMD64``, ``Darwin arm64``)."""
    return f"{_platform.system() or sys.platform} {_platform.machine() or 'unknown processor'}"


def binary_folder(fmi: int | str) -> str:
    """The binaries folder of this machine's platform for FMI version ``fmi``; ``ValueError`` on a machine the
    project has no binaries for."""
    here = host()
    if here is None:
        raise ValueError(f"this machine ({host_name()}) is not one the FMUs carry binaries for: "
                         f"{', '.join(p.fmi2 for p in PLATFORMS)}")
    return here.folder(fmi)
