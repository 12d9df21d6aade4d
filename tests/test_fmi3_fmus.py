"""The project's FMUs built as FMI 3.0 with pythonfmu3 (``quadfmu build --fmi 3``): the same contract as
the FMI 2.0 builds, in fmpy, fmusim, the project's C host and the master; the mission equal to the FMI 2.0
route; pythonfmu3's traps (see fmus/fmi3_slave.py and builders/csrc/fmi3_launcher.c) worked around."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from cosim import RunOptions, Session, read_csv, read_ssp, simulate, write_ssp
from cosim.analysis.fmu_linear import linearize_fmu
from cosim.errors import FmiError
from cosim.fmi import inspect_fmu, open_fmu
from cosim.fmi.kinds import kind
from cosim.hosts import check_fmu, run_c_host, run_fmusim
from cosim.quadrotor import MISSION, default_system
from cosim.system import Component, System
from fmus.fmi3_slave import TIME_VR

from .conftest import HOVER_RPM

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("plant", "controller", "trajectory", "wind")
G, MASS = 9.81, 0.8  # the plant's default gravity [m/s²] and mass [kg] (docs/model.md)


def _results(folder: Path) -> tuple[list[str], np.ndarray]:
    return read_csv(folder / "results.csv")


@pytest.mark.parametrize("name", NAMES)
def test_the_fmi3_description_carries_the_fmi2_contract(built_fmus, built_fmus3, name):
    assert validate_fmu(str(built_fmus3[name])) == []
    md2, md3 = inspect_fmu(name, built_fmus[name]), inspect_fmu(name, built_fmus3[name])
    assert md3.fmiVersion == "3.0" and md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier
    assert md3.coSimulation.canGetAndSetFMUstate and "pythonfmu3" in md3.generationTool
    v3 = {v.name: v for v in md3.modelVariables}
    time = v3.pop("time")
    assert (time.causality, time.valueReference, time.start) == ("independent", TIME_VR, None)
    for v in md2.modelVariables:  # the same variables, references, kinds, units, limits and starts
        w = v3.pop(v.name)
        assert (w.valueReference, kind(w), w.causality, w.variability, w.initial) == (
            v.valueReference, kind(v), v.causality, v.variability, v.initial), v.name
        assert (w.unit, w.min, w.max, w.start) == (v.unit or (v.declaredType and v.declaredType.unit), v.min, v.max,
                                                   v.start), v.name
    assert not v3
    for unknowns in ("outputs", "initialUnknowns"):
        deps2 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in getattr(md2, unknowns)}
        deps3 = {u.variable.name: sorted(d.name for d in u.dependencies) for u in getattr(md3, unknowns)}
        assert deps3 == deps2 and deps2, unknowns
    units2 = {u.name: (u.baseUnit.factor, u.baseUnit.rad, u.baseUnit.s) for u in md2.unitDefinitions}
    units3 = {u.name: (u.baseUnit.factor, u.baseUnit.rad, u.baseUnit.s) for u in md3.unitDefinitions}
    assert units2.items() <= units3.items()


def test_the_fmi3_mission_equals_the_fmi2_mission(built_fmus, built_fmus3, tmp_path):
    runs = {}
    mixed = {"plant": built_fmus["plant"], "controller": built_fmus3["controller"],
             "trajectory": built_fmus3["trajectory"], "wind": built_fmus3["wind"]}
    for tag, fmus in (("fmi2", built_fmus), ("fmi3", built_fmus3), ("mixed", mixed)):
        system = default_system(fmus)
        if tag == "mixed":  # FMI 2.0 and FMI 3.0 FMUs in one SSP archive, written and read back
            system, _ = read_ssp(write_ssp(system, tmp_path / "mixed.ssp"))
        s = simulate(system, tmp_path / tag, RunOptions(stop=5.0, step=1e-3, observers=(MISSION,)))
        assert s["status"] == "completed", s["message"]
        runs[tag] = (_results(tmp_path / tag), s["mission"])
    (cols2, data2), mission2 = runs["fmi2"]
    for tag in ("fmi3", "mixed"):
        (cols, data), mission = runs[tag]
        assert cols == cols2 and data.shape == data2.shape
        assert float(np.max(np.abs(data - data2))) <= 1e-12, tag  # same core, same steps
        assert mission["max_abs_error"] == mission2["max_abs_error"]
    assert float(np.max(np.abs(data2[:, cols2.index("plant.z")]))) > 0.1  # it did climb


def test_a_session_resets_the_fmi3_fmus_between_runs(built_fmus3, tmp_path):
    system = default_system(built_fmus3)
    session = Session(system)  # fmi3Reset between runs: pythonfmu3 makes the slave anew
    try:
        first = session.run(tmp_path / "a", RunOptions(stop=1.0, step=1e-3), {"plant.m": 0.9})
        session.run(tmp_path / "b", RunOptions(stop=1.0, step=1e-3), {"trajectory.climb_height": 3.0})
        again = session.run(tmp_path / "c", RunOptions(stop=1.0, step=1e-3), {"plant.m": 0.9})
    finally:
        session.close()
    fresh = Session(system)
    try:
        fresh.run(tmp_path / "fresh", RunOptions(stop=1.0, step=1e-3), {"plant.m": 0.9})
    finally:
        fresh.close()
    assert first["status"] == again["status"] == "completed"
    for run in ("c", "fresh"):
        assert (tmp_path / "a" / "results.csv").read_bytes() == (tmp_path / run / "results.csv").read_bytes()
    assert (tmp_path / "a" / "results.csv").read_bytes() != (tmp_path / "b" / "results.csv").read_bytes()


def test_outputs_at_the_end_of_initialisation_and_the_start_time(built_fmus, built_fmus3):
    values = {}
    for tag, fmus in (("fmi2", built_fmus), ("fmi3", built_fmus3)):
        plant, traj = open_fmu("plant", fmus["plant"]), open_fmu("trajectory", fmus["trajectory"])
        try:
            for comp, start in ((plant, 0.0), (traj, 12.5)):
                comp.instantiate()
                comp.setup(start, 70.0)
                comp.exit_initialization()
            values[tag] = (plant.get_value("thrust"), traj.get_value("x_d"), traj.get_value("zdot_d"))
            traj.do_step(12.5, 0.01)  # the clock started at 12.5 s, as fmi3EnterInitializationMode said
        finally:
            plant.close()
            traj.close()
    assert values["fmi3"] == values["fmi2"]
    assert values["fmi3"][0] == pytest.approx(MASS * G, rel=1e-12)  # 4 rotors at the hover speed hold the weight
    assert values["fmi3"][1] != 0.0  # 12.5 s is in the circle


def test_fmu_state_and_the_interface_linearisation(built_fmus, built_fmus3):
    lin2 = linearize_fmu(built_fmus["plant"], inputs={f"omega{k}": HOVER_RPM for k in range(1, 5)})
    lin3 = linearize_fmu(built_fmus3["plant"], inputs={f"omega{k}": HOVER_RPM for k in range(1, 5)})
    np.testing.assert_array_equal(lin3.A, lin2.A)
    np.testing.assert_array_equal(lin3.B, lin2.B)
    comp = open_fmu("plant", built_fmus3["plant"])
    try:
        comp.instantiate()
        comp.setup(0.0, None)
        comp.set_value("z_start", 1.0)
        comp.exit_initialization()
        state = comp.get_state()  # the hidden state too: the plant's 12 states and its clock
        comp.do_step(0.0, 0.2)
        fallen = comp.get_value("z")
        comp.set_state(state)
        assert comp.get_value("z") == 1.0
        comp.do_step(0.0, 0.2)
        assert comp.get_value("z") == fallen
        comp.free_state(state)
    finally:
        comp.close()


def test_bad_parameters_and_bad_calls_are_refused_by_name(built_fmus3, tmp_path):
    comp = open_fmu("plant", built_fmus3["plant"])
    try:
        comp.instantiate()
        comp.setup(0.0, None)
        with pytest.raises(FmiError, match="cannot set z: it is an output"):
            comp.set_value("z", 1.0)
    finally:
        comp.close()  # after fmi3Fatal nothing is called, and nothing crashes
    system = System("one", {"plant": Component("plant", built_fmus3["plant"], {"m": 0.0})}, [], 0.0, 0.1, 0.01)
    s = simulate(system, tmp_path / "bad", RunOptions())
    assert s["status"] == "error"
    assert "initialisation failed: parameter m = 0.0 kg is invalid: expected > 0 kg" in s["message"]
    # FMI 3.0's logger takes messages as they are: a '%' arrives once, not escaped
    table = "0 0 0 0 0\n1 2 3 %s %d 100%"
    system = System("w", {"t": Component("t", built_fmus3["trajectory"], {"waypoints": table})}, [], 0.0, 0.1, 0.01)
    s = simulate(system, tmp_path / "percent", RunOptions())
    assert s["status"] == "error"
    assert "waypoint table row 2 (line 2): expected 5 values t x y z psi, got '1 2 3 %s %d 100%'" in s["message"]


def test_a_wrong_communication_point_is_a_discard_and_the_instance_lives(built_fmus3):
    comp = open_fmu("plant", built_fmus3["plant"])
    try:
        comp.instantiate()
        comp.setup(0.0, None)
        comp.exit_initialization()
        comp.do_step(0.0, 0.01)
        with pytest.raises(FmiError, match=r"discard.*expected the communication point t = 0\.01 s"):
            comp.do_step(0.5, 0.01)
        comp.do_step(0.01, 0.01)
    finally:
        comp.close()


# ------------------------------------------------------------------------------ hosts that are not Python
@pytest.mark.parametrize("name", NAMES)
def test_each_fmi3_fmu_runs_in_fmusim_and_in_the_c_host(built_fmus3, fmusim, name):
    for host in (fmusim, None):
        result = check_fmu(built_fmus3[name], host, stop=0.5, step=0.01)
        assert result.ok, str(result)


def test_the_fmi3_trajectory_in_fmusim_gives_the_fmi2_rows(built_fmus, built_fmus3, fmusim):
    two = run_fmusim(fmusim, built_fmus["trajectory"], 5.0, 0.01)
    three = run_fmusim(fmusim, built_fmus3["trajectory"], 5.0, 0.01)
    assert three.returncode == 0 and three.columns[1:] == two.columns[1:]
    assert three.rows == two.rows  # the spline through the same knots, z_d = 2 m at 5 s
    assert three.rows[-1][three.columns.index("z_d")] == pytest.approx(2.0, abs=1e-9)


def test_the_fmi3_plant_hovers_in_the_c_host_with_instances_alive_at_once(built_fmus3):
    run = run_c_host(built_fmus3["plant"], 0.5, 0.01, ["z", "thrust"], start={"z_start": 1.0}, rounds=2, alive=2)
    assert run.returncode == 0, run.log
    assert len(run.rows) == 2 * 2 * 50
    assert all(row[3] == pytest.approx(1.0, abs=1e-9) and row[4] == pytest.approx(MASS * G) for row in run.rows)


def test_fmusim_ends_cleanly_after_a_refused_parameter_and_five_runs(built_fmus3, fmusim):
    bad = run_fmusim(fmusim, built_fmus3["plant"], 0.1, 0.01, start={"m": -0.8})
    assert bad.returncode > 0  # an error exit, not a signal
    assert "parameter m = -0.8 kg is invalid" in bad.log
    codes = [run_fmusim(fmusim, built_fmus3["trajectory"], 0.2, 0.01).returncode for _ in range(5)]
    assert codes == [0] * 5  # Python's teardown in a host that is not Python


# ------------------------------------------------------------------------------------------ the commands
def test_the_commands_with_fmi3(built_fmus, built_fmus3, tmp_path):
    def quadfmu(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=600,
                              cwd=ROOT)

    built = quadfmu("build", "--fmi", "3", "plant", "--out", str(tmp_path / "build"))
    assert built.returncode == 0, built.stderr
    assert inspect_fmu("plant", tmp_path / "build" / "plant.fmu").fmiVersion == "3.0"
    for fmi, fmus in (("2", built_fmus), ("3", built_fmus3)):  # the session's builds, in place of the cache
        (tmp_path / f"fmus{fmi}").mkdir()
        for name, path in fmus.items():
            shutil.copy(path, tmp_path / f"fmus{fmi}" / f"{name}.fmu")
        run = quadfmu("simulate", "--fmi", fmi, "--fmu-dir", str(tmp_path / f"fmus{fmi}"), "--stop", "1",
                      "--no-plots", "--quiet", "--out", str(tmp_path / f"sim{fmi}"))
        assert run.returncode == 0, run.stderr
    assert (tmp_path / "sim3" / "results.csv").read_bytes() == (tmp_path / "sim2" / "results.csv").read_bytes()
    sweep = quadfmu("sweep", "--fmi", "3", "--fmu-dir", str(tmp_path / "fmus3"), "--param", "plant.m=0.7,0.8",
                    "--stop", "0.5", "--workers", "1", "--quiet", "--out", str(tmp_path / "sweep"))
    assert sweep.returncode == 0, sweep.stderr
    assert "runs: 2 (completed 2)" in sweep.stdout
    exported = quadfmu("export-ssp", "--fmi", "3", "--fmu-dir", str(tmp_path / "fmus3"), str(tmp_path / "m.ssp"))
    assert exported.returncode == 0, exported.stderr


def test_the_launcher_clears_the_step_flags_that_pythonfmu3_leaves(built_fmus3):
    from ctypes import byref

    from fmpy.fmi3 import fmi3Boolean, fmi3Float64

    comp = open_fmu("plant", built_fmus3["plant"])
    try:
        comp.instantiate()
        comp.setup(0.0, None)
        comp.exit_initialization()
        flags = [fmi3Boolean(True), fmi3Boolean(True), fmi3Boolean(True)]
        reached = fmi3Float64(-1.0)
        status = comp.function("DoStep")(comp.handle, 0.0, 0.01, True, *map(byref, flags), byref(reached))
        assert status == 0 and [f.value for f in flags] == [False, False, False]  # no event, no end, no early return
        assert reached.value == 0.01
    finally:
        comp.close()


AFTER_FATAL = """
import sys
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
path = sys.argv[1]
md = read_model_description(path)
m = next(v.valueReference for v in md.modelVariables if v.name == "m")
for k in range(15):
    f = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=f"i{k}")
    f.instantiate(logMessage=lambda *args: None)
    f.enterInitializationMode()
    f.setFloat64([m], [-0.8])
    try:
        f.exitInitializationMode()
    except Exception:
        pass
    else:
        raise SystemExit("a negative mass was accepted")
    try:
        f.terminate()
    except Exception:
        pass
    f.freeInstance()
print("survived")
"""


def test_a_host_may_terminate_and_free_after_fmi3_fatal(built_fmus3):
    """pythonfmu3 releases the instance once when a call raises and again when it is freed. Without the
    references the slave takes first (fmus/fmi3_slave.py), this host crashes (SIGSEGV) in the first round."""
    proc = subprocess.run([sys.executable, "-c", AFTER_FATAL, str(built_fmus3["plant"])], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0 and "survived" in proc.stdout, (proc.returncode, proc.stderr[-2000:])


def test_without_a_compiler_an_fmi3_build_warns_and_runs_from_time_zero(tmp_path, monkeypatch):
    from builders import fmu as builder
    from builders import native

    def no_compiler(cache=None, fmi=2, platform=None):
        raise native.NativeBuildError(f"fmi{fmi}_launcher: no C compiler (set CC, or install gcc)")

    monkeypatch.setattr(builder.native, "compile_launcher", no_compiler)
    monkeypatch.setattr(builder.native, "buildable_platforms", lambda: ())  # no compiler for any platform
    with pytest.warns(builder.BuildWarning, match=r"pythonfmu3's binary alone .* only from t = 0"):
        path = builder.build("trajectory", tmp_path, fmi=3)
    system = System("t", {"t": Component("t", path)}, [], 0.0, 0.5, 0.01)
    assert simulate(system, tmp_path / "zero", RunOptions())["status"] == "completed"
    later = System("t", {"t": Component("t", path)}, [], 1.0, 1.5, 0.01)
    s = simulate(later, tmp_path / "later", RunOptions())
    assert s["status"] == "discarded"  # refused with the reason, not a silent shift of time
    assert "do_step at t = 1.0 s, expected the communication point t = 0.0 s" in s["message"]
