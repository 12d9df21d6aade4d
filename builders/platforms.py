"""The platforms the FMUs carry binaries for, named as FMI 2.0 and FMI 3.0 name them: one place for the strings.

FMI 2.0 names a platform folder ``binaries/linux64``, FMI 3.0 ``binaries/x86_64-linux`` (a platform
tuple). :data:`LINUX` is the one the builders write today; another platform is one more
:class:`Platform` here.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["LINUX", "Platform", "binary_folder"]


@dataclass(frozen=True)
class Platform:
    """One platform: its folder under ``binaries/`` in FMI 2.0 and in FMI 3.0, and its shared library suffix."""

    fmi2: str
    fmi3: str
    suffix: str

    def folder(self, fmi: int | str) -> str:
        """The folder for FMI version ``fmi`` (2 or 3, or a model description's ``fmiVersion``)."""
        return self.fmi3 if str(fmi).startswith("3") else self.fmi2


LINUX = Platform("linux64", "x86_64-linux", ".so")
"""Linux on x86-64: ``binaries/linux64`` (FMI 2.0), ``binaries/x86_64-linux`` (FMI 3.0), ``.so``."""


def binary_folder(fmi: int | str) -> str:
    """The binaries folder the builders write for FMI version ``fmi`` (:data:`LINUX`)."""
    return LINUX.folder(fmi)
