"""Every error of the builders, on one base class, and the warning of a build with a limitation.

The builders cannot import :mod:`cosim` (the engine and the command line build on them), so their
errors have a module of their own; :mod:`cosim.errors` is the engine's.
"""

from __future__ import annotations

__all__ = ["BuildError", "BuildWarning", "BundleError", "NativeBuildError"]


class BuildError(Exception):
    """A build failed; the message names the component and what went wrong."""


class NativeBuildError(BuildError):
    """C code could not be compiled: no compiler, no Python headers, or a compiler error."""


class BundleError(BuildError):
    """The Windows Python an FMU would carry (``--bundle-python``) is neither in the cache nor downloadable, or its
    release is not one the FMUs run on."""


class BuildWarning(UserWarning):
    """A build succeeded with a limitation, named in the message."""
