"""FMUs that travel: run on a machine that is not the one that built them, with any CPython 3.10+.

- fmusim in a mount namespace that hides the building interpreter, its virtual environments and
  the checkout, leaving only the distribution's Python (root and ``unshare`` needed);
- fmusim with the interpreter named by QUADFMU_PYTHON or the override file, for each CPython
  minor version this machine has, and the refusal of one that cannot work;
- fmpy in virtual environments of other CPython minor versions, and in one that holds nothing
  but fmpy (and what pip installs with it);
- the binaries against CPython's stable ABI; the start of Python from two threads of a C host.

Each test skips with the reason where its interpreter or tool is missing; under CI=true the
namespace tests fail instead (.ci/run installs the distribution's libpython3.11).
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import fmpy
import pytest
from fmpy import read_model_description

from builders import native
from cosim.hosts import clean_environment, run_fmusim

from .archives import edited
from .conftest import HOVER_RPM

REPO = Path(__file__).resolve().parents[1]
HOSTS = Path(__file__).resolve().parent / "hosts"
G = 9.81
OMEGAS = ("omega1", "omega2", "omega3", "omega4")
DISTRO_PYTHON = Path("/usr/bin/python3.11")
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def interpreter(minor: int) -> Path | None:
    """A CPython 3.<minor> of this machine with its shared library: pyenv's, else the distribution's."""
    root = Path(os.environ.get("PYENV_ROOT") or Path.home() / ".pyenv") / "versions"
    found = [d / "bin" / f"python3.{minor}" for d in sorted(root.glob(f"3.{minor}.*"), reverse=True)]
    found.append(Path(f"/usr/bin/python3.{minor}"))
    return next((p for p in found if p.is_file() and os.access(p, os.X_OK)), None)


def need_interpreter(minor: int) -> Path:
    exe = interpreter(minor)
    if exe is None:
        pytest.skip(f"no CPython 3.{minor} on this machine (looked under pyenv's versions and /usr/bin)")
    return exe


def needing_a_package(fmu: Path, out: Path) -> Path:
    """``fmu`` with a requirement no Python has: its refusal names the Python that was found."""
    return edited(fmu, out, "resources/requirements.txt", lambda s: s + "quadfmu-no-such-package>=1.0\n")


def column(run, name: str) -> list[float]:
    k = run.columns.index(name)
    return [row[k] for row in run.rows]


def check_mission_values(runs: dict) -> None:
    """The three FMUs' values in the paper's mission: free fall, hover command, z_d(5 s) = 2 m."""
    fall, command, reference = runs["plant"], runs["controller"], runs["trajectory"]
    for run in runs.values():
        assert run.returncode == 0, run.log
    assert column(fall, "z")[-1] == pytest.approx(-G / 2, abs=1e-9)  # z = -g t²/2 at 1 s, RK4 exact
    for w in OMEGAS:
        assert column(command, w)[-1] == pytest.approx(HOVER_RPM, abs=1e-4)
    assert column(reference, "z_d")[-1] == pytest.approx(2.0, abs=1e-9)  # half way up the 4 m climb


def fly(fmusim: Path, fmus: dict[str, Path], **kwargs) -> dict:
    return {"plant": run_fmusim(fmusim, fmus["plant"], 1.0, 0.01, start={w: 0.0 for w in OMEGAS}, **kwargs),
            "controller": run_fmusim(fmusim, fmus["controller"], 1.0, 0.01, **kwargs),
            "trajectory": run_fmusim(fmusim, fmus["trajectory"], 5.0, 0.01, **kwargs)}


# ------------------------------------------------------------------------- a machine of its own
def _namespace_needs() -> str:
    if sys.platform != "linux":
        return "mount namespaces are Linux's"
    if os.geteuid() != 0:
        return "mounting in a namespace needs root"
    if shutil.which("unshare") is None:
        return "unshare (util-linux) is not on the PATH"
    if not DISTRO_PYTHON.is_file():
        return f"the distribution's Python is not at {DISTRO_PYTHON}"
    probe = subprocess.run(["unshare", "--mount", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        return f"unshare --mount fails here: {probe.stderr.strip()}"
    return ""


@pytest.fixture(scope="module")
def namespace() -> None:
    why = _namespace_needs()
    if why and IN_CI:
        pytest.fail(f"the foreign-machine test must run in CI: {why}")
    if why:
        pytest.skip(why)


def hidden_folders() -> list[Path]:
    """The building interpreter (its whole pyenv where it has one), its virtual environment, the
    checkout and the user's build cache."""
    folders = [Path(sys.prefix), Path(sys.base_prefix), REPO, Path.home() / ".cache" / "quadrotor-fmi"]
    base = Path(sys.base_prefix)
    if base.parent.name == "versions":
        folders.append(base.parent.parent)
    folders = {f.resolve() for f in folders if f.exists()}
    return sorted(f for f in folders if not any(f != g and f.is_relative_to(g) for g in folders))  # outermost


def foreign_machine(tmp: Path, masked_files: tuple[Path, ...] = ()) -> tuple[str, ...]:
    """A command prefix that runs what follows it in a mount namespace where the hidden folders are
    empty and ``masked_files`` read as empty."""
    empty = tmp / "empty"
    empty.mkdir(exist_ok=True)
    mounts = [f"mount --bind '{empty}' '{f}'" for f in hidden_folders()]
    mounts += [f"mount --bind /dev/null '{f}'" for f in masked_files]
    return ("unshare", "--mount", "--propagation", "private", "sh", "-c", " && ".join(mounts) + ' && exec "$@"',
            "foreign")


@pytest.fixture(scope="module")
def carried(built_fmus, built_fmus3, fmusim, tmp_path_factory) -> tuple[Path, dict[int, dict[str, Path]]]:
    """fmusim and the FMI 2.0 and 3.0 FMUs copied to a folder the namespace leaves visible."""
    folder = tmp_path_factory.mktemp("carried")
    assert not any(folder.resolve().is_relative_to(h) for h in hidden_folders())
    host = Path(shutil.copy2(fmusim, folder / "fmusim"))
    fmus = {}
    for fmi, built in ((2, built_fmus), (3, built_fmus3)):
        (folder / str(fmi)).mkdir()
        fmus[fmi] = {name: Path(shutil.copy2(fmu, folder / str(fmi) / fmu.name)) for name, fmu in built.items()}
    return host, fmus


@pytest.mark.parametrize("fmi", [2, 3])
def test_each_fmu_flies_in_fmusim_on_a_machine_with_only_the_distributions_python(namespace, carried, tmp_path, fmi):
    host, carried_fmus = carried
    fmus = carried_fmus[fmi]
    wrapper = foreign_machine(tmp_path)
    seen = subprocess.run([*wrapper, "sh", "-c", f"test -e '{sys.base_prefix}/bin' || echo hidden"],
                          capture_output=True, text=True)
    assert seen.stdout.strip() == "hidden", seen.stderr  # the building interpreter is out of sight
    check_mission_values(fly(host, fmus, wrapper=wrapper))
    # and the Python that ran them is the distribution's
    refusal = run_fmusim(host, needing_a_package(fmus["plant"], tmp_path / "needs.fmu"), 0.1, 0.01, wrapper=wrapper)
    distro = subprocess.run([str(DISTRO_PYTHON), "-c", "import sys; print(sys.version.split()[0])"],
                            capture_output=True, text=True).stdout.strip()
    assert f"Python {distro} at /usr (started by the FMU's launcher)" in refusal.log, refusal.log


def test_where_no_python_fits_the_message_lists_what_was_tried(namespace, carried, tmp_path):
    host, fmus = carried[0], carried[1][2]
    masked = tuple(p for folder in ("/usr/lib/x86_64-linux-gnu", "/usr/lib64", "/usr/lib", "/usr/local/lib")
                   for p in sorted(Path(folder).glob("libpython3*.so*")) if p.is_file() and not p.is_symlink())
    run = run_fmusim(host, fmus["plant"], 0.1, 0.01, wrapper=foreign_machine(tmp_path, masked))
    assert run.returncode > 0, run.log  # an error exit, not a crash
    for text in ("no Python that can run this FMU was found. Tried, in order:",
                 "QUADFMU_PYTHON: not set, and no override file",
                 "recorded in python.cfg (", "is not there",
                 "python3.11 on the PATH (/usr/bin/python3.11)", "not on the PATH: python3.20",
                 "apt-get install libpython3.11", "QUADFMU_PYTHON=/path/to/python3"):
        assert text in run.log, run.log


# ------------------------------------------------------------------------ a Python the user names
@pytest.mark.parametrize("minor", [10, 12, 13])
def test_fmusim_runs_each_fmu_with_the_python_that_quadfmu_python_names(built_fmus, fmusim, tmp_path, minor):
    exe = need_interpreter(minor)
    env = {**clean_environment(), "QUADFMU_PYTHON": str(exe)}
    check_mission_values(fly(fmusim, built_fmus, env=env))
    refusal = run_fmusim(fmusim, needing_a_package(built_fmus["plant"], tmp_path / "needs.fmu"), 0.1, 0.01, env=env)
    assert f"; Python 3.{minor}." in refusal.log, refusal.log  # the Python named is the one that ran


def test_the_override_file_names_a_python_too(built_fmus, fmusim, tmp_path):
    exe = need_interpreter(12)
    (tmp_path / "config" / "quadfmu").mkdir(parents=True)
    (tmp_path / "config" / "quadfmu" / "python").write_text(f"{exe}\n", encoding="utf-8")
    env = {**clean_environment(), "XDG_CONFIG_HOME": str(tmp_path / "config")}
    refusal = run_fmusim(fmusim, needing_a_package(built_fmus["plant"], tmp_path / "needs.fmu"), 0.1, 0.01, env=env)
    assert "; Python 3.12." in refusal.log, refusal.log


def test_a_python_the_fmu_cannot_run_on_is_refused_by_name(built_fmus, fmusim, tmp_path):
    missing = run_fmusim(fmusim, built_fmus["plant"], 0.1, 0.01,
                         env={**clean_environment(), "QUADFMU_PYTHON": str(tmp_path / "python3")})
    assert missing.returncode > 0
    assert f"the Python named for this FMU cannot run it: QUADFMU_PYTHON ({tmp_path}/python3): no such file" \
        in missing.log
    old = interpreter(9)
    if old is None:
        pytest.skip("no CPython 3.9 on this machine to be refused")
    run = run_fmusim(fmusim, built_fmus["plant"], 0.1, 0.01, env={**clean_environment(), "QUADFMU_PYTHON": str(old)})
    assert run.returncode > 0, run.log
    assert "Python 3.9 is older than 3.10, the oldest the FMU's code and pythonfmu's binary run on" in run.log


def test_a_pythonhome_meant_for_another_python_does_not_disturb_the_start(built_fmus, fmusim):
    named = {"QUADFMU_PYTHON": str(exe)} if (exe := interpreter(12)) else {}
    for env in ({}, named):
        run = run_fmusim(fmusim, built_fmus["plant"], 1.0, 0.01, start={w: 0.0 for w in OMEGAS},
                         env={**clean_environment(), "PYTHONHOME": "/nowhere", **env})
        assert run.returncode == 0, run.log
        assert column(run, "z")[-1] == pytest.approx(-G / 2, abs=1e-9)


def test_a_recorded_python_that_is_gone_is_replaced_by_the_machines_own(built_fmus, fmusim, tmp_path):
    fmu = edited(built_fmus["plant"], tmp_path / "moved.fmu", "resources/python.cfg",
                 lambda s: s.replace("libpython = ", "libpython = /nowhere"))
    run = run_fmusim(fmusim, fmu, 1.0, 0.01, start={w: 0.0 for w in OMEGAS})
    assert run.returncode == 0, run.log
    assert column(run, "z")[-1] == pytest.approx(-G / 2, abs=1e-9)


# --------------------------------------------------------------------------------- fmpy elsewhere
def _venv(minor: int, cache: Path) -> Path:
    """A virtual environment of CPython 3.<minor> holding fmpy (this suite's version) and what pip
    installs with it; kept in the user's cache between runs, made by one test process at a time."""
    exe = need_interpreter(minor)
    version = subprocess.run([str(exe), "-c", "import sys; print(sys.version.split()[0])"], capture_output=True,
                             text=True).stdout.strip()
    venv = cache / f"fmpy-{fmpy.__version__}-python{version}"
    python, ready = venv / "bin" / "python", venv / "ready"
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / f"{venv.name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)  # the xdist workers may want the same one at once
        if ready.is_file():
            return python
        shutil.rmtree(venv, ignore_errors=True)  # a venv records its own path, so it is made where it stays
        made = subprocess.run([str(exe), "-m", "venv", str(venv)], capture_output=True, text=True, timeout=300)
        if made.returncode != 0:
            shutil.rmtree(venv, ignore_errors=True)
            pytest.skip(f"CPython {version} cannot make a virtual environment: {made.stderr.strip()[-300:]}")
        pip = subprocess.run([str(python), "-m", "pip", "install", "-q", f"fmpy=={fmpy.__version__}"],
                             capture_output=True, text=True, timeout=900)
        if pip.returncode != 0:
            shutil.rmtree(venv, ignore_errors=True)
            pytest.fail(f"pip could not install fmpy {fmpy.__version__} for CPython {version}: {pip.stderr[-1000:]}")
        ready.write_text("fmpy and its dependencies, nothing else\n", encoding="utf-8")
    return python


@pytest.mark.parametrize("minor", [10, 11, 12, 13])
def test_fmpy_of_another_python_runs_the_fmus(built_fmus, minor):
    """3.11 is the venv that holds nothing but fmpy: the FMUs need nothing else, scipy included."""
    python = _venv(minor, Path.home() / ".cache" / "quadrotor-fmi" / "venvs")
    proc = subprocess.run([str(python), str(HOSTS / "fmpy_run.py"), str(built_fmus["plant"]),
                           str(built_fmus["controller"]), str(built_fmus["trajectory"])],
                          capture_output=True, text=True, timeout=300, env=clean_environment(),
                          cwd=tempfile.gettempdir())
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    got = json.loads(proc.stdout.strip().splitlines()[-1])
    assert got["python"].startswith(f"3.{minor}.")
    assert got["scipy"] is False  # the venv holds fmpy and its dependencies, and scipy is none of them
    assert got["z_1s"] == pytest.approx(-G / 2, abs=1e-9)
    assert got["zdot_1s"] == pytest.approx(-G, abs=1e-9)
    assert got["omegas"] == pytest.approx([HOVER_RPM] * 4, abs=1e-4)
    assert (got["t_end"], got["z_d_5s"]) == (pytest.approx(5.0), pytest.approx(2.0, abs=1e-9))


def _extracted(fmu: Path, folder: Path) -> list[str]:
    """``BINARY RESOURCE_URI GUID`` of an FMI 2.0 FMU extracted into ``folder``."""
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(folder)
    md = read_model_description(str(fmu))
    return [str(folder / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"),
            (folder / "resources").as_uri(), md.guid]


@pytest.mark.parametrize("minor", [9, 12])
def test_a_python_host_of_any_version_uses_its_own_interpreter_or_is_refused_by_name(built_fmus, tmp_path, minor):
    python = need_interpreter(minor)
    proc = subprocess.run([str(python), str(HOSTS / "ctypes_host.py"), *_extracted(built_fmus["plant"], tmp_path)],
                          capture_output=True, text=True, timeout=120, env=clean_environment())
    assert proc.returncode == 0, proc.stdout + proc.stderr
    if minor >= 10:
        assert proc.stdout.strip().splitlines()[-1] == "instantiated", proc.stdout
    else:
        assert proc.stdout.strip().splitlines()[-1] == "NULL", proc.stdout
        assert f"this process runs Python 3.{minor}." in proc.stdout
        assert "but the FMU needs CPython 3.10 or newer" in proc.stdout


def test_a_virtual_environment_named_by_quadfmu_python_brings_its_packages(built_fmus, fmusim, tmp_path):
    python = _venv(12, Path.home() / ".cache" / "quadrotor-fmi" / "venvs")
    fmu = edited(built_fmus["plant"], tmp_path / "needs_fmpy.fmu", "resources/requirements.txt",
                 lambda s: s + "fmpy>=0.3\n")  # installed in that venv only
    base = subprocess.run([str(python), "-c", "import sys; print(sys.base_prefix)"], capture_output=True,
                          text=True).stdout.strip()
    with_venv = run_fmusim(fmusim, fmu, 0.1, 0.01, env={**clean_environment(), "QUADFMU_PYTHON": str(python)})
    assert with_venv.returncode == 0, with_venv.log
    without = run_fmusim(fmusim, fmu, 0.1, 0.01,
                         env={**clean_environment(), "QUADFMU_PYTHON": str(Path(base, "bin", "python3.12"))})
    assert "the FMU needs fmpy>=0.3 (not installed)" in without.log, without.log


# ------------------------------------------------------------------------------------ the binaries
def _python_imports(binary: Path) -> set[str]:
    out = subprocess.run(["nm", "-D", "--undefined-only", str(binary)], capture_output=True, text=True, check=True)
    return {line.split()[-1] for line in out.stdout.splitlines() if line.split()[-1].lstrip("_").startswith("Py")}


def test_the_binaries_use_only_cpythons_stable_abi(built_fmus, built_fmus3, tmp_path):
    if shutil.which("nm") is None or native.compiler() is None:
        pytest.skip("nm and a C compiler are needed")
    binaries = {}
    for fmus, folder in ((built_fmus, "linux64"), (built_fmus3, "x86_64-linux")):
        with zipfile.ZipFile(fmus["plant"]) as zf:
            for name in (native.LAUNCHED_BINARY, native.RUNTIME_BINARY, "QuadPlant.so"):
                out = tmp_path / folder / name
                out.parent.mkdir(exist_ok=True)
                out.write_bytes(zf.read(f"binaries/{folder}/{name}"))
                binaries[f"{folder}/{name}"] = out
    imports = {name: _python_imports(path) for name, path in binaries.items()}
    for folder in ("linux64", "x86_64-linux"):  # the launcher and its runtime look Python up at run time
        assert imports[f"{folder}/QuadPlant.so"] == set() and imports[f"{folder}/{native.RUNTIME_BINARY}"] == set()
    assert imports["linux64/libpythonfmu-export.so"]  # pythonfmu's binary calls Python; the runtime looks it up
    used = sorted(set().union(*imports.values()) - {"_Py_NoneStruct"})
    # the limited API of 3.10, in the headers of each CPython here: any symbol outside it fails to compile
    probe = tmp_path / "abi.c"
    probe.write_text("#define Py_LIMITED_API 0x030A0000\n#include <Python.h>\nvoid *refs[] = {"
                     + "".join(f"(void *)&{s}, " for s in used) + "(void *)&_Py_NoneStruct};\n", encoding="utf-8")
    checked = []
    for minor in (10, 11, 12, 13):
        exe = interpreter(minor)
        if exe is None:
            continue
        paths = json.loads(subprocess.run([str(exe), "-c", "import json, sysconfig; print(json.dumps("
                                           "[sysconfig.get_paths()['include'], sysconfig.get_config_var('LIBDIR'),"
                                           " sysconfig.get_config_var('INSTSONAME')]))"],
                                          capture_output=True, text=True, check=True).stdout)
        include, libdir, soname = paths
        if not Path(include, "Python.h").is_file() or not Path(libdir, soname).is_file():
            continue
        cc = subprocess.run([native.compiler(), "-c", "-Wall", "-Wno-deprecated-declarations", "-Werror",
                             f"-I{include}", str(probe), "-o", str(tmp_path / "abi.o")], capture_output=True, text=True)
        assert cc.returncode == 0, f"3.{minor}: {cc.stderr}"
        exported = subprocess.run(["nm", "-D", "--defined-only", str(Path(libdir, soname))], capture_output=True,
                                  text=True, check=True).stdout.split()
        assert set(used) <= set(exported), f"3.{minor} lacks {sorted(set(used) - set(exported))}"
        checked.append(minor)
    if not checked:
        pytest.skip("no CPython with headers and a shared library on this machine")


# ------------------------------------------------------------------------- one start per process
def test_two_fmus_instantiated_from_two_threads_at_once_start_one_python(built_fmus, tmp_path):
    """Each run's two threads call fmi2Instantiate of the plant and of the trajectory at the same moment."""
    if native.compiler() is None:
        pytest.skip("a C compiler is needed for the threaded C host")
    host = tmp_path / "two_threads"
    native._run([f"-I{native.FMI_HEADERS}", "-O2", "-o", str(host), str(HOSTS / "two_threads.c"), "-ldl",
                 "-lpthread"], "two_threads")
    args = [str(host), "5.0", "0.05"]
    for name, output in (("plant", "z"), ("trajectory", "z_d")):
        md = read_model_description(str(built_fmus[name]))
        vr = next(v.valueReference for v in md.modelVariables if v.name == output)
        args += [*_extracted(built_fmus[name], tmp_path / name), str(vr)]
    outcomes = []
    for _ in range(50):
        proc = subprocess.run(args, capture_output=True, text=True, timeout=120, env=clean_environment())
        outcomes.append((proc.returncode, proc.stdout.split(), proc.stderr[-500:]))
    assert [o[0] for o in outcomes] == [0] * 50, next(o for o in outcomes if o[0])
    for _, values, _ in outcomes:
        assert abs(float(values[1])) < 2e-6  # the plant hovers at its default rotor speeds
        assert float(values[3]) == pytest.approx(2.0, abs=1e-9)  # z_d(5 s)
