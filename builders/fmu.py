"""Building the FMUs: bundle the slaves with the core they were built from, describe, zip, validate.

Each FMU carries a copy of the ``fmus`` package under a build-unique name
(``quadfmu_<component>_<digest>``, the digest a hash of the bundled sources), and an entry module
``<component>_<digest>`` named in ``resources/slavemodule.txt``. pythonfmu's instances share one
interpreter and so one ``sys.modules``: with these names, two FMUs built from different sources
each run their own code in one process. Instances of one FMU share its modules, which are all
imported when the first instance is made, so removing that instance's extraction folder later
does not break the others. (A package shared by *different* components would break: the second
component would import its own slave module from the first one's folder.)

The FMU's binary ``binaries/linux64/<Model>.so`` is the project's launcher (``builders/native.py``):
it starts the Python runtime recorded in ``resources/python.cfg`` when the host is not Python,
checks ``resources/requirements.txt``, then forwards every FMI call to pythonfmu's binary, shipped
beside it. Without a C compiler or Python's headers the build falls back to pythonfmu's binary
alone, with a :class:`BuildWarning`: such an FMU runs in Python hosts only.

The archive is written to a temporary file beside the target and renamed into place only after
validation, so a failed build leaves no FMU behind.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import shutil
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import pythonfmu

from . import native
from .model_description import model_description
from .reproducible import content_digest, write_reproducible_zip
from .structure import measure

__all__ = ["COMPONENTS", "BuildError", "BuildWarning", "Component", "build", "build_all", "runtime_needs",
           "source_digest"]

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "fmus"
PYTHONFMU_DIR = Path(pythonfmu.__file__).resolve().parent
PLATFORM = "linux64"
# The launcher relies on how this pythonfmu version's binary starts Python and releases its guard
# (builders/csrc/pystart.c); another version must be checked against it before it is allowed here.
LAUNCHER_PYTHONFMU = ("0.7.0",)


class BuildError(Exception):
    """A build failed; the message names the component and what went wrong."""


class BuildWarning(UserWarning):
    """A build succeeded with a limitation, named in the message."""


@dataclass(frozen=True)
class Component:
    """One buildable component."""

    name: str
    module: str  # module of the slave inside the fmus package
    cls: str  # slave class, also the model identifier
    requirements: tuple[str, ...]  # run-time Python packages besides the standard library


COMPONENTS = {
    "plant": Component("plant", "plant_slave", "QuadPlant", ()),
    "controller": Component("controller", "controller_slave", "QuadController", ()),
    "trajectory": Component("trajectory", "trajectory_slave", "QuadTrajectory", ("numpy>=1.26", "scipy>=1.11")),
}


def _sources(package: Path) -> list[Path]:
    return sorted(p for p in package.rglob("*.py") if "__pycache__" not in p.parts)


def source_digest(package: Path = PACKAGE_DIR) -> str:
    """Hash of the bundled sources, the launcher's sources, the pythonfmu version and the Python
    runtime the FMUs record (12 hex digits)."""
    h = hashlib.sha256(f"pythonfmu {pythonfmu.__version__}\n{native.python_runtime(_all_requirements())}\n".encode())
    launcher = sorted(p for p in native.CSRC.iterdir() if p.is_file())
    for root, files in ((package, _sources(package)), (native.CSRC, launcher)):
        for p in files:
            h.update(p.relative_to(root).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def _all_requirements() -> tuple[str, ...]:
    return tuple(sorted({r for c in COMPONENTS.values() for r in c.requirements}))


def _installed(spec: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(spec.split(">=")[0])
    except metadata.PackageNotFoundError:
        return "not installed"


def runtime_needs(names: list[str] | None = None) -> str:
    """What the FMUs of ``names`` (default all) need on a target machine, in a few lines."""
    runtime = native.python_runtime(_all_requirements())
    reqs = sorted({r for n in (names or COMPONENTS) for r in COMPONENTS[n].requirements})
    lines = [f"the FMUs need Python {runtime['version']} (built with {runtime['full_version']}; in a host "
             f"that is not Python they start {runtime['libpython']})"]
    if reqs:
        lines.append("and " + ", ".join(f"{r} (built with {_installed(r)})" for r in reqs)
                     + ", found in " + ", ".join(runtime["site"]))
    return "\n".join(lines)


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("quadrotor-fmi")
    except Exception:
        return "0+unknown"


# pythonfmu 0.7's loader executes this module once more for every instance it makes, with the
# module's globals, and then releases one reference to those globals that it never took. Each
# execution therefore takes one reference more (the list below), or the module's namespace is
# freed after a few instances and the host crashes.
_ENTRY = '''"""Entry point of the {name} FMU (written by quadfmu build)."""

globals().setdefault("_loader_references", []).append(globals())

from {bundle}.{module} import {cls}  # noqa: E402

__all__ = ["{cls}"]
'''


def _bundle(component: Component, digest: str) -> str:
    return f"quadfmu_{component.name}_{digest}"


def _stage(component: Component, package: Path, digest: str, resources: Path) -> str:
    """Write the resources folder; returns the entry module's name."""
    bundle = _bundle(component, digest)
    for p in _sources(package):
        dest = resources / bundle / p.relative_to(package)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(p, dest)
    entry = f"{component.name}_{digest}"
    (resources / f"{entry}.py").write_text(_ENTRY.format(name=component.name, bundle=bundle,
                                                       module=component.module, cls=component.cls),
                                          encoding="utf-8")
    (resources / "slavemodule.txt").write_text(entry, encoding="utf-8")
    shutil.copytree(PYTHONFMU_DIR, resources / "pythonfmu",
                    ignore=shutil.ignore_patterns("__pycache__", "resources", "tests", "*.pyc"))
    runtime = native.python_runtime(component.requirements)
    reqs = "\n".join(f"{r}  # built with {_installed(r)}" for r in component.requirements)
    (resources / "requirements.txt").write_text(
        f"# Run-time requirements of the {component.name} FMU (checked when it starts; `pythonfmu deploy` "
        f"installs them).\n# Python {runtime['version']} (built with {runtime['full_version']})\n"
        + (reqs or "# the standard library is enough") + "\n", encoding="utf-8")
    (resources / "python.cfg").write_text(native.runtime_config(runtime, f"{component.cls}.so"), encoding="utf-8")
    shutil.copy2(native.CSRC / "prelude.py", resources / "quadfmu_prelude.py")
    return entry


def _binaries(component: Component) -> dict[str, Path]:
    """Archive name to file of the FMU's binaries: the launcher and pythonfmu's binary, or the latter alone."""
    pythonfmu_binary = PYTHONFMU_DIR / "resources" / "binaries" / PLATFORM / "libpythonfmu-export.so"
    if pythonfmu.__version__ not in LAUNCHER_PYTHONFMU:
        raise BuildError(f"{component.name}: the launcher is made for pythonfmu {', '.join(LAUNCHER_PYTHONFMU)}, "
                         f"not {pythonfmu.__version__}; install the version that pyproject.toml pins")
    main = f"binaries/{PLATFORM}/{component.cls}.so"
    try:
        launcher = native.compile_launcher()
    except native.NativeBuildError as exc:
        warnings.warn(f"{component.name}: {exc}; the FMU gets pythonfmu's binary alone and runs in Python hosts "
                      "only (fmpy, libcosimpy), not in fmusim or other native hosts", BuildWarning, stacklevel=3)
        return {main: pythonfmu_binary}
    return {main: launcher, f"binaries/{PLATFORM}/{native.LAUNCHED_BINARY}": pythonfmu_binary}


def _load_slave_class(component: Component, resources: Path, entry: str, digest: str) -> type:
    """Import the staged slave class (the very code the FMU will run), then forget the import."""
    sys.path.insert(0, str(resources))
    try:
        module = importlib.import_module(entry)
        return getattr(module, component.cls)
    except Exception as exc:
        raise BuildError(f"{component.name}: the bundled code does not import: {type(exc).__name__}: {exc}") from exc
    finally:
        sys.path.remove(str(resources))
        bundle = _bundle(component, digest)
        for name in [m for m in sys.modules if m == entry or m == bundle or m.startswith(bundle + ".")]:
            del sys.modules[name]


def build(name: str, out_dir: Path, *, package: Path = PACKAGE_DIR, validate: bool = True) -> Path:
    """Build one component into ``out_dir/<name>.fmu`` and return its path.

    Parameters
    ----------
    name : str
        ``plant``, ``controller`` or ``trajectory``.
    out_dir : Path
        Output folder, created if needed.
    package : Path
        The ``fmus`` package to bundle (default: the one next to this builder).
    validate : bool
        Run fmpy's validation on the result; any problem fails the build.

    Raises
    ------
    BuildError
        Unknown component, unwritable output folder, sources that do not import, or an FMU
        with validation problems. Nothing is left at the target path.
    """
    if name not in COMPONENTS:
        raise BuildError(f"unknown component {name!r}; known: {', '.join(COMPONENTS)}")
    component = COMPONENTS[name]
    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = tempfile.NamedTemporaryFile(dir=out_dir, prefix=f".{name}.", suffix=".partial", delete=False)
    except OSError as exc:
        raise BuildError(f"{name}: cannot write to {out_dir}: {exc.strerror or exc}") from None
    partial = Path(probe.name)
    probe.close()
    target = out_dir / f"{name}.fmu"
    try:
        digest = source_digest(package)
        with tempfile.TemporaryDirectory(prefix="quadfmu-build-") as tmp:
            resources = Path(tmp) / "resources"
            resources.mkdir()
            entry = _stage(component, package, digest, resources)
            cls = _load_slave_class(component, resources, entry, digest)
            try:
                slave = cls(instance_name="build")
                outputs, initial = measure(lambda: cls(instance_name="build"))
            except Exception as exc:
                raise BuildError(f"{name}: the slave fails in-process: {type(exc).__name__}: {exc}") from exc
            members = {arcname: binary.read_bytes() for arcname, binary in _binaries(component).items()}
            for f in sorted(resources.rglob("*")):
                if f.is_file() and "__pycache__" not in f.parts:  # the import above may leave bytecode
                    members[f"resources/{f.relative_to(resources).as_posix()}"] = f.read_bytes()
            xml = model_description(slave, component.cls, content_digest(members), outputs, initial,
                                    version=_version())
            members["modelDescription.xml"] = xml
            write_reproducible_zip(partial, members)
        if validate:
            from fmpy.validation import validate_fmu

            problems = validate_fmu(str(partial))
            if problems:
                raise BuildError(f"{name}: the FMU fails validation: " + "; ".join(problems))
        os.replace(partial, target)
    except OSError as exc:
        raise BuildError(f"{name}: cannot write {target}: {exc.strerror or exc}") from None
    finally:
        partial.unlink(missing_ok=True)
    return target


def build_all(names: list[str] | None, out_dir: Path, **kwargs) -> list[Path]:
    """Build several components (default all); checks every name before building any."""
    names = list(names) if names else list(COMPONENTS)
    unknown = [n for n in names if n not in COMPONENTS]
    if unknown:
        raise BuildError(f"unknown component {unknown[0]!r}; known: {', '.join(COMPONENTS)}")
    return [build(n, out_dir, **kwargs) for n in names]
