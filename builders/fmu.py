"""Building the FMUs: bundle the slaves with the core they were built from, describe, zip, validate.

Each FMU carries a copy of the ``fmus`` package under a build-unique name
(``quadfmu_<component>_<digest>``, the digest a hash of the bundled sources), and an entry module
``<component>_<digest>`` named in ``resources/slavemodule.txt``. pythonfmu's instances share one
interpreter and so one ``sys.modules``: with these names, two FMUs built from different sources
each run their own code in one process. Instances of one FMU share its modules, which are all
imported when the first instance is made, so removing that instance's extraction folder later
does not break the others. (A package shared by *different* components would break: the second
component would import its own slave module from the first one's folder.)

``build(..., fmi=3)`` makes the FMI 3.0 FMU of the same component with pythonfmu3: its entry module
subclasses :class:`fmus.fmi3_slave.Fmi3Adapter` around the very slave class the FMI 2.0 FMU runs,
and its bundle's digest covers the FMI version, so both FMUs of a component load in one process.

The FMU's binary ``binaries/linux64/<Model>.so`` (FMI 3.0: ``binaries/x86_64-linux/``) is the
project's launcher (``builders/native.py``), with the runtime library ``libquadfmu-python.so.1``
and pythonfmu's binary beside it; where mingw-w64 is installed, ``binaries/win64/<Model>.dll``
(FMI 3.0: ``binaries/x86_64-windows/``) is the same launcher for Windows, with the runtime linked
in, beside pythonfmu's ``pythonfmu-export.dll``: when the host is not Python it finds a CPython 3.10+ on the
machine (the one recorded in ``resources/python.cfg`` is one candidate) and starts it, checks
``resources/requirements.txt``, then forwards every FMI call to pythonfmu's binary. Without a C
compiler the Linux binary falls back to pythonfmu's alone, with a :class:`BuildWarning`: such an FMU
runs in Python hosts only. A Windows binary is built where mingw-w64 is, or refused when asked for.

The archive is written to a temporary file beside the target and renamed into place only after
validation, so a failed build leaves no FMU behind.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
import sys
import tempfile
import warnings
import zipfile
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pythonfmu
import pythonfmu3

from fmus.variables import BAKED_STARTS

from . import native
from .bundle import WindowsPython
from .errors import BuildError, BuildWarning
from .model_description import model_description
from .platforms import LINUX, WINDOWS, Platform
from .reproducible import content_digest, write_reproducible_zip
from .structure import measure

__all__ = ["COMPONENTS", "BuildError", "BuildWarning", "Component", "build", "build_all", "default_platforms",
           "platforms_of", "runtime_needs", "source_digest"]

PACKAGE_DIR = Path(__file__).resolve().parents[1] / "fmus"
PYTHONFMU_DIR = Path(pythonfmu.__file__).resolve().parent
PYTHONFMU3_DIR = Path(pythonfmu3.__file__).resolve().parent
# The launcher relies on how this pythonfmu version's binary starts Python and releases its guard
# (builders/csrc/pystart.c); another version must be checked against it before it is allowed here.
LAUNCHER_PYTHONFMU = ("0.7.0",)
LAUNCHER_PYTHONFMU3 = ("0.3.4",)
FMI_VERSIONS = (2, 3)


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
    "trajectory": Component("trajectory", "trajectory_slave", "QuadTrajectory", ()),
    "wind": Component("wind", "wind_slave", "QuadWind", ()),
}


def _in_order(paths: Iterable[Path]) -> list[Path]:
    """``paths`` in the order of their parts, with case: a POSIX system's sorting of paths, which Windows would make
    without regard to case, so that the digest and the archive's order are the same on every system."""
    return sorted(paths, key=lambda p: p.parts)


def _sources(package: Path) -> list[Path]:
    return _in_order(p for p in package.rglob("*.py") if "__pycache__" not in p.parts)


def source_digest(package: Path = PACKAGE_DIR, fmi: int = 2) -> str:
    """Hash of the bundled sources, the launcher's sources, the pythonfmu version (for FMI 3.0 also
    pythonfmu3's and the version itself) and the Python runtime the FMUs record (12 hex digits)."""
    tools = f"pythonfmu {pythonfmu.__version__}"
    if fmi == 3:
        tools += f", FMI 3.0, pythonfmu3 {pythonfmu3.__version__}"
    h = hashlib.sha256(f"{tools}\n{native.python_runtime(_all_requirements())}\n".encode())
    launcher = _in_order(p for p in native.CSRC.iterdir() if p.is_file())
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


def runtime_needs(names: list[str] | None = None, carried: bool = False) -> str:
    """What the FMUs of ``names`` (default all) need on a target machine, in a few lines: the short
    form of docs/fmus.md, "Taking an FMU to another machine"; ``carried`` when they carry their own Windows
    Python (``--bundle-python``)."""
    runtime = native.python_runtime(_all_requirements())
    reqs = sorted({r for n in (names or COMPONENTS) for r in COMPONENTS[n].requirements})
    built = f"built with {runtime['full_version']}"
    if carried:
        lines = ["on Windows the FMUs need nothing more: each runs on its own Python where the host has none in its "
                 "process;",
                 f"  on Linux, CPython 3.10 or newer ({built}) with its shared library, as without --bundle-python"]
    elif sys.platform == "win32":
        lines = [f"the FMUs need CPython 3.10 or newer for x64 ({built}) in hosts that are not Python.",
                 "  On Windows they look for it in this order: QUADFMU_PYTHON (a folder or python.exe),",
                 "  %APPDATA%\\quadfmu\\python, the registry (python.org's installer registers it; `py -0p` lists",
                 "  what is there), python.exe on the PATH; on Linux, the machine's libpython3.X (docs/fmus.md)"]
    else:
        lines = [f"the FMUs need CPython 3.10 or newer ({built}), with its shared library in hosts that are not Python",
                 "  (Debian/Ubuntu: apt-get install libpython3.11). They look for it in this order: QUADFMU_PYTHON,",
                 f"  the recorded {runtime['libpython']},",
                 "  python3.X on the PATH, ldconfig -p, the usual library folders (docs/fmus.md)"]
    if reqs:
        lines.append("and " + ", ".join(f"{r} (built with {_installed(r)})" for r in reqs)
                     + ", found in " + ", ".join(runtime["site"]))
    else:
        lines.append("and nothing but the standard library")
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


_ENTRY3 = '''"""Entry point of the {name} FMU, FMI 3.0 (written by quadfmu build).

pythonfmu3 finds the slave class by a class statement whose bases name Fmi3Slave.
"""

from {bundle}.fmi3_slave import Fmi3Adapter as Fmi3Slave
from {bundle}.{module} import {cls} as _Component

__all__ = ["{cls}"]


class {cls}(Fmi3Slave):
    component = _Component
'''


def _stage(component: Component, package: Path, digest: str, resources: Path, fmi: int = 2) -> str:
    """Write the resources folder; returns the entry module's name."""
    bundle = _bundle(component, digest)
    for p in _sources(package):
        dest = resources / bundle / p.relative_to(package)
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(p, dest)
    entry = f"{component.name}_{digest}"
    (resources / f"{entry}.py").write_text((_ENTRY if fmi == 2 else _ENTRY3).format(
        name=component.name, bundle=bundle, module=component.module, cls=component.cls), encoding="utf-8")
    (resources / "slavemodule.txt").write_text(entry, encoding="utf-8")
    for tool in (PYTHONFMU_DIR, PYTHONFMU3_DIR)[:fmi - 1]:  # the slaves' bases (pythonfmu3's: the adapter's)
        shutil.copytree(tool, resources / tool.name, ignore=shutil.ignore_patterns(
            "__pycache__", "resources", "tests", "*.pyc", "pythonfmu-export"))
    runtime = native.python_runtime(component.requirements)
    reqs = "\n".join(f"{r}  # built with {_installed(r)}" for r in component.requirements)
    (resources / "requirements.txt").write_text(
        f"# Run-time requirements of the {component.name} FMU (checked when it starts; `pythonfmu deploy` "
        f"installs them).\n# CPython 3.10 or newer (built with {runtime['full_version']})\n"
        + (reqs or "# the standard library is enough") + "\n", encoding="utf-8")
    (resources / "python.cfg").write_text(native.runtime_config(runtime, f"{component.cls}.so", _platform(fmi)),
                                          encoding="utf-8")
    shutil.copy2(native.CSRC / "prelude.py", resources / "quadfmu_prelude.py")
    return entry


def _platform(fmi: int) -> str:
    """The folder of the launcher that reads ``python.cfg``: Linux's (the Windows launcher searches by rules)."""
    return LINUX.folder(fmi)


def _binaries(component: Component, fmi: int, platforms: tuple[Platform, ...]) -> dict[str, Path]:
    """Archive name to file of the FMU's binaries, per platform: the launcher, its runtime (Linux) and
    pythonfmu's binary; on Linux without a C compiler, pythonfmu's binary alone (with a warning)."""
    tool, folder, made_for = ((pythonfmu, PYTHONFMU_DIR, LAUNCHER_PYTHONFMU) if fmi == 2
                              else (pythonfmu3, PYTHONFMU3_DIR, LAUNCHER_PYTHONFMU3))
    if tool.__version__ not in made_for:
        raise BuildError(f"{component.name}: the launcher is made for {folder.name} {', '.join(made_for)}, "
                         f"not {tool.__version__}; install the version that pyproject.toml pins")
    members = {}
    for platform in platforms:
        where = f"binaries/{platform.folder(fmi)}"
        pythonfmu_binary = folder / "resources" / where / platform.pythonfmu_binary
        main = f"{where}/{component.cls}{platform.suffix}"
        try:
            files = native.launcher_binaries(fmi, platform)
        except native.NativeBuildError as exc:
            if platform is not LINUX:
                raise BuildError(f"{component.name}: {exc}") from None
            limits = "" if fmi == 2 else ", and only from t = 0 (pythonfmu3 does not pass the start time on)"
            warnings.warn(f"{component.name}: {exc}; the FMU gets {folder.name}'s binary alone and runs in Python "
                          f"hosts only (fmpy, libcosimpy), not in fmusim or other native hosts{limits}", BuildWarning,
                          stacklevel=4)
            members[main] = pythonfmu_binary
            continue
        members[main] = files.pop("launcher")
        members.update({f"{where}/{name}": path for name, path in files.items()})
        members[f"{where}/{platform.pythonfmu_binary}"] = pythonfmu_binary
    return members


def _load_slave_class(component: Component, resources: Path, entry: str, digest: str, fmi: int = 2) -> type:
    """Import the staged slave class (the very code the FMU will run), then forget the import."""
    sys.path.insert(0, str(resources))
    if fmi == 3:  # what pythonfmu3's binary checks: a class statement naming Fmi3Slave in the entry module
        import re

        text = (resources / f"{entry}.py").read_text(encoding="utf-8")
        if not re.search(r"^class (\w+)\(([^)]*\bFmi3Slave(?:Base)?\b[^)]*)\)\s*:", text, re.M):
            raise BuildError(f"{component.name}: the entry module has no class statement that pythonfmu3 finds")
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


def _carried_python(component: Component, python: WindowsPython, fmi: int, platforms: tuple[Platform, ...],
                    members: Mapping[str, bytes]) -> dict[str, bytes]:
    """The members an FMU with its own Windows Python gains (:meth:`builders.bundle.WindowsPython.members`)."""
    if WINDOWS not in platforms:
        raise BuildError(f"{component.name}: --bundle-python carries a Python for Windows, and the FMU has no Windows "
                         f"binaries ({native.MINGW_HINT})")
    folder = f"binaries/{WINDOWS.folder(fmi)}"
    binaries = {n.rsplit("/", 1)[1]: d for n, d in members.items() if n.startswith(f"{folder}/")}
    try:
        return python.members(folder, binaries)
    except BuildError as exc:
        raise BuildError(f"{component.name}: {exc}") from None


def build(name: str, out_dir: Path, *, package: Path = PACKAGE_DIR, validate: bool = True, fmi: int = 2,
          platforms: tuple[Platform, ...] | None = None, starts: Mapping[str, object] | None = None,
          python: WindowsPython | None = None) -> Path:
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
    fmi : int
        2 (pythonfmu) or 3 (pythonfmu3).
    platforms : tuple of Platform, optional
        The platforms to carry binaries for (default :func:`default_platforms`: Linux, and Windows where
        mingw-w64 is installed).
    starts : mapping, optional
        Start values to bake in, by parameter name (``{"waypoints": table}``): written to
        ``resources/starts.json``, which the FMU reads when an instance is made (:data:`fmus.slave.BAKED_STARTS`),
        and stated in the model description.
    python : WindowsPython, optional
        A Windows CPython for the FMU to carry (:func:`builders.bundle.windows_python`): its Windows binaries
        folder then holds it and the Visual C++ runtime its binaries import, for hosts on machines with no Python
        (docs/fmus.md, "An FMU with its own Python").

    Raises
    ------
    BuildError
        Unknown component, unwritable output folder, sources that do not import, a platform that cannot
        be compiled for, a Python to carry and no Windows binaries, or an FMU with validation problems.
        Nothing is left at the target path.
    """
    if name not in COMPONENTS:
        raise BuildError(f"unknown component {name!r}; known: {', '.join(COMPONENTS)}")
    if fmi not in FMI_VERSIONS:
        raise BuildError(f"{name}: FMI version {fmi!r} cannot be built; choose 2 or 3")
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
        digest = source_digest(package, fmi)
        with tempfile.TemporaryDirectory(prefix="quadfmu-build-") as tmp:
            resources = Path(tmp) / "resources"
            resources.mkdir()
            entry = _stage(component, package, digest, resources, fmi)
            if starts:
                (resources / BAKED_STARTS).write_text(json.dumps(dict(starts), indent=1) + "\n", encoding="utf-8")
            entry_cls = _load_slave_class(component, resources, entry, digest, fmi)
            cls = entry_cls if fmi == 2 else entry_cls.component  # the definition the adapter wraps
            where = {"instance_name": "build", "resources": str(resources)}
            try:
                entry_cls(**where)
                slave = cls(**where)
                outputs, initial = measure(lambda: cls(**where))
            except Exception as exc:
                raise BuildError(f"{name}: the slave fails in-process: {type(exc).__name__}: {exc}") from exc
            chosen = default_platforms() if platforms is None else tuple(platforms)
            members = {arcname: binary.read_bytes() for arcname, binary in _binaries(component, fmi, chosen).items()}
            if python is not None:
                members.update(_carried_python(component, python, fmi, chosen, members))
            for f in _in_order(resources.rglob("*")):
                if f.is_file() and "__pycache__" not in f.parts:  # the import above may leave bytecode
                    members[f"resources/{f.relative_to(resources).as_posix()}"] = f.read_bytes()
            xml = model_description(slave, component.cls, content_digest(members), outputs, initial,
                                    version=_version(), fmi=fmi)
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


def default_platforms() -> tuple[Platform, ...]:
    """Linux (with pythonfmu's binary alone where there is no C compiler), and every other platform this
    machine can compile for (:func:`builders.native.buildable_platforms`)."""
    return (LINUX, *(p for p in native.buildable_platforms() if p is not LINUX))


def platforms_of(fmu: Path) -> list[str]:
    """The folders under ``binaries/`` of an FMU file."""
    with zipfile.ZipFile(fmu) as zf:
        return sorted({n.split("/")[1] for n in zf.namelist() if n.startswith("binaries/") and n.count("/") >= 2})


def build_all(names: list[str] | None, out_dir: Path, starts: Mapping[str, Mapping[str, object]] | None = None,
              **kwargs) -> list[Path]:
    """Build several components (default all), with the start values ``starts[name]`` baked into each
    (see :func:`build`); checks every name before building any."""
    names = list(names) if names else list(COMPONENTS)
    unknown = [n for n in names if n not in COMPONENTS]
    if unknown:
        raise BuildError(f"unknown component {unknown[0]!r}; known: {', '.join(COMPONENTS)}")
    return [build(n, out_dir, starts=(starts or {}).get(n), **kwargs) for n in names]
