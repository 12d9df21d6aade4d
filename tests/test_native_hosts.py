"""The FMUs in hosts that are not Python, with no environment set up: fmusim and the project's C host.

fmusim is the Modelica Association's reference FMI simulator, a C program; its build lies in
``../shared/tools/fmusim/`` beside the repository. Where that folder is missing (a user's clone) the
fmusim tests skip with the reason; in CI (``CI`` set) they fail instead.
Each host runs in a fresh process whose environment holds only PATH, HOME, LANG (and TMPDIR).
"""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from builders import native
from cosim.hosts import check_fmu, clean_environment, run_c_host, run_fmusim

from .archives import edited
from .conftest import HOVER_RPM

G = 9.81  # m/s², the plant's default gravity (docs/model.md)
MASS = 0.8  # kg, the plant's default mass
OMEGAS = ("omega1", "omega2", "omega3", "omega4")


@pytest.fixture(scope="module")
def c_host() -> Path:
    if native.compiler() is None:
        pytest.skip("a C compiler is needed for the project's C host")
    return native.compile_host()


def _column(run, name: str) -> list[float]:
    k = run.columns.index(name)
    return [row[k] for row in run.rows]


# ------------------------------------------------------------------------------------------ fmusim
def test_plant_falls_freely_in_fmusim(built_fmus, fmusim):
    run = run_fmusim(fmusim, built_fmus["plant"], 1.0, 0.01, start={w: 0.0 for w in OMEGAS})
    assert run.returncode == 0, run.log
    assert run.rows[-1][0] == pytest.approx(1.0)
    # with no thrust the plant falls as a point mass: z = -g t²/2 (RK4 is exact on a constant acceleration)
    assert _column(run, "z")[-1] == pytest.approx(-G / 2, abs=1e-9)
    assert _column(run, "zdot")[-1] == pytest.approx(-G, abs=1e-9)
    assert max(abs(v) for v in _column(run, "x") + _column(run, "y")) < 1e-12


def test_plant_hovers_at_the_hover_speed_in_fmusim(built_fmus, fmusim):
    run = run_fmusim(fmusim, built_fmus["plant"], 5.0, 0.01, start={w: HOVER_RPM for w in OMEGAS})
    assert run.returncode == 0, run.log
    assert all(t == pytest.approx(MASS * G, rel=1e-7) for t in _column(run, "thrust"))
    # 1254.8965 rpm is the hover speed rounded to 0.05 mrpm: a relative thrust error below 1e-7 gives < 2 µm in 5 s
    assert max(abs(z) for z in _column(run, "z")) < 2e-6


def test_controller_commands_the_hover_speed_for_a_hovering_state_in_fmusim(built_fmus, fmusim):
    run = run_fmusim(fmusim, built_fmus["controller"], 1.0, 0.01)  # every input starts at 0: at rest on target
    assert run.returncode == 0, run.log
    for w in OMEGAS:
        assert all(v == pytest.approx(HOVER_RPM, abs=1e-4) for v in _column(run, w))


def test_trajectory_passes_its_climb_knot_in_fmusim(built_fmus, fmusim):
    run = run_fmusim(fmusim, built_fmus["trajectory"], 5.0, 0.01)
    assert run.returncode == 0, run.log
    assert run.rows[-1][0] == pytest.approx(5.0)
    assert _column(run, "z_d")[-1] == pytest.approx(2.0, abs=1e-9)  # half way up the 4 m climb of 10 s


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_each_fmu_tears_down_cleanly_in_fmusim_fifty_times(built_fmus, fmusim, name):
    """When it loaded numpy and scipy, the trajectory FMU crashed after its last call in about 60 % of runs;
    the launcher never finalises the Python it starts, in a runtime library all FMUs share."""
    codes = [run_fmusim(fmusim, built_fmus[name], 0.2, 0.01).returncode for _ in range(50)]
    assert codes == [0] * 50


def test_quadfmu_check_with_fmusim(built_fmus, fmusim):
    proc = subprocess.run([sys.executable, "-m", "cosim", "check", "--host", str(fmusim),
                           *map(str, built_fmus.values())], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("works in fmusim") == len(built_fmus) == 4


# ---------------------------------------------------------------------------------------- C host
@pytest.mark.parametrize("name", ["plant", "trajectory"])
def test_two_instances_one_after_the_other_and_alive_at_once(built_fmus, c_host, name):
    outputs = ["z", "thrust"] if name == "plant" else ["z_d", "x_d"]
    start = {w: 0.0 for w in OMEGAS} if name == "plant" else None
    run = run_c_host(built_fmus[name], 0.5, 0.01, outputs, start=start, rounds=2, alive=2, host=c_host)
    assert run.returncode == 0, run.log
    assert len(run.rows) == 2 * 2 * 50
    by_instance = {}
    for r, i, t, *values in run.rows:
        by_instance.setdefault((r, i), []).append((t, *values))
    first = by_instance[(0, 0)]
    assert all(rows == first for rows in by_instance.values())  # every instance computes the same run
    if name == "plant":
        assert first[-1][1] == pytest.approx(-G * 0.5**2 / 2, abs=1e-9)


def test_the_c_host_runs_every_fmu(built_fmus, c_host):
    for fmu in built_fmus.values():
        result = check_fmu(fmu)
        assert result.ok, str(result)


# ------------------------------------------------------------------------- Python cannot start
@pytest.mark.parametrize(("case", "member", "edit", "env", "expected"), [
    ("a named Python that is not there", None, None, {"QUADFMU_PYTHON": "/nowhere/python3"},
     ["the Python named for this FMU cannot run it", "QUADFMU_PYTHON (/nowhere/python3): no such file"]),
    ("a named library that is not there", None, None, {"QUADFMU_PYTHON": "/nowhere/libpython3.12.so.1.0"},
     ["QUADFMU_PYTHON (/nowhere/libpython3.12.so.1.0): Python 3.12, but its shared library", "is not there"]),
    ("missing package", "resources/requirements.txt",
     lambda s: s + "quadfmu-no-such-package>=1.0\n", {}, ["needs quadfmu-no-such-package>=1.0 (not installed)",
                                                         "-m pip install", "started by the FMU's launcher"]),
    ("too old a package", "resources/requirements.txt",
     lambda s: s + "numpy>=999.0\n", {}, ["numpy>=999.0 (found ", "-m pip install"]),
])
def test_a_python_that_cannot_start_is_a_message_and_a_null_instance(built_fmus, c_host, tmp_path, case, member, edit,
                                                                    env, expected):
    fmu = built_fmus["trajectory"]
    if member:
        fmu = edited(fmu, tmp_path / "broken.fmu", member, edit)
    run = run_c_host(fmu, 0.1, 0.01, ["z_d"], host=c_host, env={**clean_environment(), **env})
    assert run.returncode == 1, run.log  # not a crash (negative) and not a load failure (2)
    assert "fmi2Instantiate returned NULL" in run.log
    for text in expected:
        assert text in run.log, run.log
    # the message is logged as an error whatever loggingOn says, and names the instance
    assert "[3] fmi2_host0: " in run.log


def test_a_missing_python_in_fmusim(built_fmus, fmusim, tmp_path):
    env = {**clean_environment(), "QUADFMU_PYTHON": "/nowhere/python3"}
    run = run_fmusim(fmusim, built_fmus["plant"], 0.1, 0.01, env=env)
    assert run.returncode not in (0, 139, -11), run.log
    assert "QUADFMU_PYTHON (/nowhere/python3): no such file" in run.log and "docs/fmus.md" in run.log


def test_quadfmu_check_says_why_an_fmu_does_not_work(built_fmus, c_host, tmp_path):
    broken = edited(built_fmus["plant"], tmp_path / "broken.fmu", "resources/requirements.txt",
                     lambda s: s + "quadfmu-no-such-package>=1.0\n")
    proc = subprocess.run([sys.executable, "-m", "cosim", "check", str(built_fmus["plant"]), str(broken)],
                          capture_output=True, text=True, timeout=300, env={**os.environ, "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 1, proc.stdout + proc.stderr
    good, bad = proc.stdout.splitlines()
    assert "works in the C host" in good
    assert "does not work in the C host" in bad and "needs quadfmu-no-such-package>=1.0 (not installed)" in bad
    missing = subprocess.run([sys.executable, "-m", "cosim", "check", str(tmp_path / "none.fmu")],
                             capture_output=True, text=True, timeout=60)
    assert missing.returncode == 2 and "none.fmu: no such file" in missing.stderr


# ------------------------------------------------------------------------- what an FMU records
def test_each_fmu_says_what_it_needs(built_fmus):
    for fmu in built_fmus.values():
        with zipfile.ZipFile(fmu) as zf:
            names = set(zf.namelist())
            cfg = dict(line.split(" = ", 1) for line in zf.read("resources/python.cfg").decode().splitlines()
                       if " = " in line and not line.startswith("#"))
            reqs = zf.read("resources/requirements.txt").decode()
        assert {"binaries/linux64/" + native.LAUNCHED_BINARY, "binaries/linux64/" + native.RUNTIME_BINARY,
                "resources/quadfmu_prelude.py"} <= names
        assert cfg["version"] == f"{sys.version_info.major}.{sys.version_info.minor}"
        assert Path(cfg["libpython"]).is_file() and Path(cfg["stdlib"], "os.py").is_file()
        assert f"# CPython 3.10 or newer (built with {cfg['full_version']})" in reqs
        assert "# the standard library is enough" in reqs  # the three FMUs need nothing but Python


def test_without_a_compiler_the_build_warns_and_ships_pythonfmus_binary(tmp_path, monkeypatch):
    from builders import fmu as builder

    def no_compiler(cache=None, fmi=2, platform=None):
        raise native.NativeBuildError("fmi2_launcher: no C compiler (set CC, or install gcc)")

    monkeypatch.setattr(builder.native, "compile_launcher", no_compiler)
    monkeypatch.setattr(builder.native, "buildable_platforms", lambda: ())  # no compiler for any platform
    with pytest.warns(builder.BuildWarning, match="runs in Python hosts only"):
        path = builder.build("plant", tmp_path)
    with zipfile.ZipFile(path) as zf:
        binaries = sorted(n for n in zf.namelist() if n.startswith("binaries/"))
    assert binaries == ["binaries/linux64/QuadPlant.so"]


def test_in_a_python_host_the_launcher_leaves_the_interpreter_alone(built_fmus):
    """Under fmpy the process's own Python runs the FMU: no second runtime, sys.path unchanged."""
    code = (
        "import sys, json\n"
        "from fmpy import simulate_fmu\n"
        "before = list(sys.path)\n"
        f"r = simulate_fmu({str(built_fmus['plant'])!r}, stop_time=0.5, output_interval=0.01,\n"
        "                 start_values={'omega1': 0, 'omega2': 0, 'omega3': 0, 'omega4': 0})\n"
        "print(json.dumps([float(r['z'][-1]), [p for p in sys.path if p not in before]]))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    import json

    z, added = json.loads(proc.stdout.strip().splitlines()[-1])
    assert z == pytest.approx(-G * 0.25 / 2, abs=1e-9)
    assert len(added) == 1 and added[0].endswith("resources")  # pythonfmu's own entry: the FMU's resources


# ------------------------------------------------------------------------------- libcosim in C
def test_libcosim_with_no_python_flies_the_climb(built_fmus, c_host, tmp_path):
    """libcosim's C API (the libcosimc.so that libcosimpy ships) in a C program runs the mission's SSP."""
    libcosimpy = pytest.importorskip("libcosimpy")
    from cosim import write_ssp
    from cosim.quadrotor import quadrotor_system

    lib = Path(libcosimpy.__file__).resolve().parent / "libcosimc"
    host = tmp_path / "cosim_host"
    subprocess.run([native.compiler(), "-O1", "-o", str(host), str(Path(__file__).parent / "hosts" / "cosim_host.c"),
                    f"-L{lib}", "-lcosimc", f"-Wl,-rpath,{lib}"], check=True, timeout=120)
    folder = tmp_path / "system"
    with zipfile.ZipFile(write_ssp(quadrotor_system(built_fmus), tmp_path / "mission.ssp")) as zf:
        zf.extractall(folder)
    proc = subprocess.run([str(host), str(folder), "6", "0.001", "0.5", "plant", "x", "y", "z"],
                          capture_output=True, text=True, timeout=300, env=clean_environment())
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows = {round(float(t), 3): (float(x), float(y), float(z))
            for t, x, y, z in (line.split(",") for line in proc.stdout.splitlines())}
    assert sorted(rows) == [0.5 * k for k in range(1, 13)]
    # the climb: the reference spline passes 2 m at 5 s; the controller tracks z within 2 cm, x and y stay 0
    assert rows[5.0][2] == pytest.approx(2.0, abs=0.02)
    assert all(abs(x) < 1e-9 and abs(y) < 1e-9 for x, y, _ in rows.values())
