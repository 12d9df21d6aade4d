"""The built FMUs: model description, standalone behaviour under fmpy, rollback, errors, isolation."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from builders import native
from builders.fmu import BuildError, build
from builders.platforms import WINDOWS
from fmus.core.trajectory import Mission
from fmus.plant_slave import HOVER_RPM

from .fmu_host import opened

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_fmpy_finds_no_problem(built_fmus, name):
    assert validate_fmu(str(built_fmus[name])) == []


def test_model_descriptions(built_fmus):
    md = {n: read_model_description(str(p)) for n, p in built_fmus.items()}
    for m in md.values():
        assert m.fmiVersion == "2.0" and m.coSimulation.canGetAndSetFMUstate
        assert m.coSimulation.canSerializeFMUstate
        ex = m.defaultExperiment
        assert (float(ex.startTime), float(ex.stopTime), float(ex.stepSize)) == (0.0, 70.0, 0.001)
        units = {u.name for u in m.unitDefinitions}
        for v in m.modelVariables:
            assert v.description
            if v.type == "Real":
                assert v.unit in units, v.name
        assert {u.variable.name for u in m.initialUnknowns} == {v.name for v in m.modelVariables
                                                                if v.causality == "output"}
    plant = {v.name: v for v in md["plant"].modelVariables}
    assert plant["m"].min == "0.0" and plant["m"].unit == "kg" and plant["m"].start == "0.8"
    assert plant["omega1"].unit == "rpm" and plant["omega1"].causality == "input"
    rpm = next(u for u in md["plant"].unitDefinitions if u.name == "rpm")
    assert rpm.baseUnit.factor == pytest.approx(math.pi / 30.0) and rpm.baseUnit.s == -1
    # the plant's outputs do not depend directly on its inputs, but for its state derivatives; the controller's do
    plant_deps = {u.variable.name: {d.name for d in u.dependencies} for u in md["plant"].outputs}
    assert all(not d for n, d in plant_deps.items() if not n.startswith("der_"))
    # the accelerations depend on the wind through the flapping drag
    assert plant_deps["der_xdot"] == {"omega1", "omega2", "omega3", "omega4", "w_x", "w_y", "w_z"}
    assert plant_deps["der_x"] == set()
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md["controller"].outputs}
    assert deps["e_x"] == {"x", "x_d"} and deps["beta_hat"] == set()
    assert {"phi", "theta", "psi", "z", "zdot", "z_d"} <= deps["omega1"]
    assert "x" not in deps["omega1"]  # position enters only through the command filters


def test_bundled_requirements(built_fmus):
    with zipfile.ZipFile(built_fmus["trajectory"]) as zf:
        req = zf.read("resources/requirements.txt").decode()
        assert "# the standard library is enough" in req  # the spline needs neither numpy nor scipy
        assert [line for line in req.splitlines() if not line.startswith("#")] == []
        names = zf.namelist()
    assert "binaries/linux64/QuadTrajectory.so" in names
    assert any(n.startswith("resources/quadfmu_trajectory_") and n.endswith("core/trajectory.py") for n in names)


def test_builds_are_reproducible_and_the_guid_follows_the_content(tmp_path):
    import time

    first = build("plant", tmp_path / "a")
    time.sleep(1.1)  # a build time anywhere in the archive would now differ
    again = build("plant", tmp_path / "b")
    assert first.read_bytes() == again.read_bytes()
    with zipfile.ZipFile(first) as zf:
        assert {i.date_time for i in zf.infolist()} == {(1980, 1, 1, 0, 0, 0)}
        assert [i.filename for i in zf.infolist()] == sorted(i.filename for i in zf.infolist())
    src = tmp_path / "fmus"
    shutil.copytree(ROOT / "fmus", src, ignore=shutil.ignore_patterns("__pycache__"))
    with (src / "core" / "plant.py").open("a") as f:
        f.write("\n# a changed comment changes the content\n")
    changed = build("plant", tmp_path / "c", package=src)
    guids = {read_model_description(str(p)).guid for p in (first, again, changed)}
    assert len(guids) == 2


def test_trajectory_fmu_reproduces_the_spline(built_fmus):
    r = simulate_fmu(str(built_fmus["trajectory"]), stop_time=70.0, step_size=0.01, output_interval=0.01,
                     output=["x_d", "ydot_d", "zddot_d"])
    m = Mission()
    expect = np.array([[m.reference(t)[i] for i in (0, 4, 8)] for t in r["time"]])
    got = np.column_stack([r["x_d"], r["ydot_d"], r["zddot_d"]])
    assert len(r) == 7001
    np.testing.assert_allclose(got, expect, atol=1e-9)


def test_plant_fmu_hovers_at_the_hover_speed(built_fmus):
    r = simulate_fmu(str(built_fmus["plant"]), stop_time=5.0, step_size=0.01, output_interval=0.01,
                     start_values={"z_start": 3.0})
    states = ["x", "y", "z", "phi", "theta", "psi", "xdot", "ydot", "zdot", "phidot", "thetadot", "psidot"]
    dev = max(np.max(np.abs(r[n] - (3.0 if n == "z" else 0.0))) for n in states)
    assert dev < 1e-9
    assert np.allclose(r["thrust"], 0.8 * 9.81, rtol=1e-12)


def test_plant_fmu_rolls_the_way_eq1_says(built_fmus):
    d = 10.0  # rotors 1 and 4 (left side) faster: positive roll torque, no pitch or yaw torque
    starts = {"omega1": HOVER_RPM + d, "omega2": HOVER_RPM - d, "omega3": HOVER_RPM - d, "omega4": HOVER_RPM + d}
    r = simulate_fmu(str(built_fmus["plant"]), stop_time=0.1, step_size=0.01, output_interval=0.01,
                     start_values=starts)
    cf, arm, ixx = 1.2459e-6, 0.5, 1.5e-3
    u2 = cf * 2 * ((HOVER_RPM + d) ** 2 - (HOVER_RPM - d) ** 2)
    phi_dd = arm / (math.sqrt(2) * ixx) * u2
    np.testing.assert_allclose(r["phi"], 0.5 * phi_dd * r["time"] ** 2, rtol=1e-9, atol=1e-15)
    assert np.max(np.abs(r["theta"])) < 1e-12 and np.max(np.abs(r["psi"])) < 1e-12
    assert r["phi"][-1] > 0.0 and r["ydot"][-1] < 0.0  # rolled right wing down: drifts to -y


def test_controller_fmu_commands_hover_for_a_hovering_state(built_fmus):
    r = simulate_fmu(str(built_fmus["controller"]), stop_time=1.0, step_size=0.01, output_interval=0.01,
                     output=["omega1", "omega2", "omega3", "omega4", "U1", "saturated"])
    for k in range(1, 5):
        np.testing.assert_allclose(r[f"omega{k}"], 1254.8965, atol=5e-5)
    assert np.all(r["saturated"] == 0.0)


def test_outputs_are_real_at_time_zero(built_fmus):
    with opened(built_fmus["controller"]) as c:
        c.init(z=1.0, z_d=1.0)
        assert c.get("omega1", "U1") == pytest.approx([HOVER_RPM, 0.8 * 9.81], rel=1e-12)
    with opened(built_fmus["trajectory"]) as t:
        t.init(t0=5.0)
        assert t.get("z_d", "zdot_d") == pytest.approx([2.0, 0.8], rel=1e-12)


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_fmu_state_rollback_and_serialisation(built_fmus, name):
    inputs = {"plant": {"omega1": HOVER_RPM + 20, "omega3": HOVER_RPM - 10},
              "controller": {"x_d": 0.5, "z_d": 1.0, "theta": 0.01}, "trajectory": {}}[name]
    with opened(built_fmus[name]) as a, opened(built_fmus[name], "fresh") as b:
        a.init()
        if inputs:
            a.set(**inputs)
        outs = [v.valueReference for v in a.md.modelVariables if v.causality == "output"]
        h = 0.01
        for k in range(10):
            a.fmu.doStep(k * h, h)
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)

        def run(f, t0):
            rows = []
            for k in range(20):
                f.doStep(t0 + k * h, h)
                rows.append(f.getReal(outs))
            return rows

        first = run(a.fmu, 10 * h)
        a.fmu.setFMUstate(state)
        assert run(a.fmu, 10 * h) == first  # bit-identical
        b.init()
        b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
        assert run(b.fmu, 10 * h) == first
        a.fmu.freeFMUstate(state)


def test_wrong_communication_point_is_refused_and_logged(built_fmus):
    with opened(built_fmus["plant"]) as p:
        p.init()
        p.fmu.doStep(0.0, 0.01)
        with pytest.raises(FMICallException, match="discard"):
            p.fmu.doStep(0.5, 0.01)
        assert "do_step at t = 0.5 s, expected the communication point t = 0.01 s" in p.messages()
        assert p.log[-1][0] == 3  # logged as fmi2Error
        with pytest.raises(FMICallException, match="discard"):
            p.fmu.doStep(0.01, 0.0)
        assert "step size 0.0 s" in p.messages()
        p.fmu.doStep(0.01, 0.01)  # the instance is still usable


def test_invalid_parameter_fails_initialisation_with_its_name(built_fmus):
    with opened(built_fmus["plant"]) as p:
        p.fmu.setupExperiment(startTime=0.0)
        p.fmu.enterInitializationMode()
        p.set(m=-0.8)
        with pytest.raises(FMICallException):
            p.fmu.exitInitializationMode()
        assert "initialisation failed: parameter m = -0.8 kg is invalid: expected > 0 kg" in p.messages()


def test_percent_in_a_message_does_not_break_the_default_logger(built_fmus, tmp_path):
    code = ("from fmpy import simulate_fmu\n"
            f"simulate_fmu({str(built_fmus['trajectory'])!r}, stop_time=0.1, debug_logging=True,\n"
            "             start_values={'waypoints': '0 0 0 0 0\\n1 2 3 %s %d 100%'})\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, proc.returncode  # a Python error, not a crash
    assert "waypoint table row 2 (line 2): expected 5 values t x y z psi, got '1 2 3 %s %d 100%'" in proc.stdout


def test_many_instances_in_one_process(built_fmus):
    for _ in range(12):
        r = simulate_fmu(str(built_fmus["plant"]), stop_time=0.05, step_size=0.01)
        assert len(r) > 1
    for name in ("trajectory", "controller", "plant"):
        assert len(simulate_fmu(str(built_fmus[name]), stop_time=0.02, step_size=0.01)) > 1


def test_two_builds_from_different_sources_run_their_own_code(built_fmus, tmp_path):
    src = tmp_path / "fmus"
    shutil.copytree(ROOT / "fmus", src, ignore=shutil.ignore_patterns("__pycache__"))
    core = src / "core" / "plant.py"
    text = core.read_text()
    assert "/ m - c.g," in text
    core.write_text(text.replace("/ m - c.g,", "/ m - 2.0 * c.g,"))  # doubled gravity
    other = build("plant", tmp_path / "other", package=src)
    with opened(built_fmus["plant"], "a") as a, opened(other, "b") as b:
        a.init()
        b.init()
        for k in range(100):
            a.fmu.doStep(k * 0.01, 0.01)
            b.fmu.doStep(k * 0.01, 0.01)
        assert a.get("z") == [0.0]
        assert b.get("z")[0] == pytest.approx(-0.5 * 9.81, rel=1e-9)  # net -g at hover thrust


def test_build_errors_leave_nothing_behind(tmp_path):
    src = tmp_path / "fmus"
    shutil.copytree(ROOT / "fmus", src, ignore=shutil.ignore_patterns("__pycache__"))
    (src / "core" / "plant.py").write_text("def broken(:\n")
    with pytest.raises(BuildError, match="plant: the bundled code does not import: SyntaxError"):
        build("plant", tmp_path / "out", package=src)
    assert list((tmp_path / "out").iterdir()) == []
    with pytest.raises(BuildError, match="unknown component 'rotor'; known: plant, controller, trajectory"):
        build("rotor", tmp_path / "out")
    (tmp_path / "file").write_text("")
    with pytest.raises(BuildError, match=r"plant: cannot write to .*file/sub"):
        build("plant", tmp_path / "file" / "sub")


def test_build_command(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "cosim", "build", "--out", str(tmp_path), "plant"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    path, carried, *needs = proc.stdout.strip().splitlines()
    assert path == str(tmp_path / "plant.fmu")
    assert carried.startswith("binaries for linux64")
    if native.compiler(WINDOWS):
        assert carried == "binaries for linux64, win64 in each FMU"
    else:
        assert needs.pop(0).startswith("the FMUs have no Windows binaries: install mingw-w64")
    assert needs[0].startswith("the FMUs need CPython 3.10 or newer (built with ")
    assert "QUADFMU_PYTHON" in proc.stdout and "docs/fmus.md" in proc.stdout  # the short form of the docs
    assert needs[-1] == "and nothing but the standard library"
    proc = subprocess.run([sys.executable, "-m", "cosim", "build", "--out", str(tmp_path), "rotor"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert proc.stderr.strip() == ("quadfmu build: error: unknown component 'rotor'; "
                                   "known: plant, controller, trajectory, wind")


def test_a_host_may_terminate_and_free_after_a_failed_initialisation(built_fmus):
    for _ in range(15):
        with opened(built_fmus["controller"]) as c:  # closing calls fmi2Terminate and fmi2FreeInstance
            c.fmu.setupExperiment(startTime=0.0)
            c.fmu.enterInitializationMode()
            c.set(c1=math.nan)
            with pytest.raises(FMICallException):
                c.fmu.exitInitializationMode()
    with opened(built_fmus["plant"]) as p:
        p.init()
        with pytest.raises(FMICallException):
            p.set(x=1.0)  # an output
        assert "cannot set x: it is an output" in p.messages()
        p.fmu.doStep(0.0, 0.01)  # the instance survived the refused call


def test_build_command_refuses_an_unwritable_folder(tmp_path):
    (tmp_path / "file").write_text("")
    proc = subprocess.run([sys.executable, "-m", "cosim", "build", "--out", str(tmp_path / "file" / "x")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2  # bad input, refused before anything is built
    target = tmp_path / "file" / "x"
    assert proc.stderr.strip() == f"quadfmu build: error: --out {target}: cannot create the folder (Not a directory)"
