"""A user's waypoint table through the FMUs: ``--waypoints`` in simulate, sweep, export-ssp and build, against the
monolithic reference run on the same table; a bad table refused before the run; a table baked into the trajectory
FMU and into the loop as one FMU, flown by fmusim and fmpy."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from cosim import read_csv, read_ssp
from cosim.cli import main
from cosim.hosts import run_fmusim
from fmus.core.layout import REFERENCE
from fmus.core.trajectory import WaypointTrajectory

TABLES = Path(__file__).resolve().parents[1] / "examples" / "waypoints"
EIGHT, TWO = TABLES / "figure_eight.txt", TABLES / "two_rows.txt"


def compact(table: Path) -> str:
    """The table as the commands hand it to the FMUs: ``t,x,y,z,psi;...``."""
    return WaypointTrajectory.from_table(table.read_text(encoding="utf-8")).table()


# The co-simulation at 1 ms against the reference run (RK4, here at 2 ms, which is 1e-11 m from DOP853 on the eight,
# as at 1 ms, in half the time):
# measured 2.5e-5 m on the figure-eight (in z, at the end of its 5 s climb) and 2.3e-5 m on the two rows (in z,
# x and y under 4e-7 m); the bound leaves a factor 4.
ACCURACY = 1e-4  # m


def quadfmu(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=timeout)


def positions(folder: Path) -> tuple[np.ndarray, np.ndarray]:
    names, data = read_csv(folder / "results.csv")
    return data[:, 0], data[:, [names.index(f"plant.{a}") for a in "xyz"]]


def fly(kind: str, table: Path, out: Path, *extra: str) -> dict:
    """``quadfmu simulate`` or ``reference`` on ``table`` at 1 ms, its summary."""
    assert main([kind, "--waypoints", str(table), "--out", str(out), "--quiet", "--no-plots", *extra]) == 0
    return json.loads((out / "summary.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("table", [EIGHT, TWO], ids=["figure-eight", "two-rows"])
def test_a_table_flown_through_the_fmus_agrees_with_the_reference_run(table, built_fmus, tmp_path):
    fmus = fly("simulate", table, tmp_path / "fmus", "--fmu-dir", str(built_fmus["plant"].parent))
    ref = fly("reference", table, tmp_path / "reference", "--step", "0.002")
    end = WaypointTrajectory.from_table(table.read_text()).duration
    assert fmus["status"] == "completed" and fmus["t_end"] == end == ref["t_end"]  # the table's last time
    (t, pos), (t_ref, pos_ref) = positions(tmp_path / "fmus"), positions(tmp_path / "reference")
    np.testing.assert_array_equal(t, t_ref)
    difference = float(np.max(np.abs(pos - pos_ref)))
    print(f"{table.name}: largest difference from the reference run {difference:.3g} m")
    assert difference < ACCURACY
    # the tracking errors in summary.json, measured from the plant and the reference as for the mission
    for axis in "xyz":
        ours, theirs = fmus["mission"]["max_abs_error"][axis], ref["mission"]["max_abs_error"][axis]
        assert 0.0 < ours < 0.05 and abs(ours - theirs) < ACCURACY, (axis, ours, theirs)
    assert fmus["mission"]["rms_error"]["x"] > 0.0 and fmus["mission"]["clipped_samples"] == 0


def test_fmi3_fmus_fly_the_same_table_to_the_bit(built_fmus, built_fmus3, tmp_path):
    for fmi, fmus in (("2", built_fmus), ("3", built_fmus3)):
        fly("simulate", TWO, tmp_path / fmi, "--fmu-dir", str(fmus["plant"].parent), "--fmi", fmi)
    np.testing.assert_array_equal(positions(tmp_path / "2")[1], positions(tmp_path / "3")[1])


def test_a_bad_table_is_refused_before_the_run_naming_its_row(built_fmus, tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("# t x y z psi\n0 0 0 0 0\n3 1 1 1 0\n3 2 1 1 0\n", encoding="utf-8")
    why = "row 3 (line 4): t = 3.0 s is not after the previous row's 3.0 s"
    fmu_dir = str(built_fmus["plant"].parent)
    out = tmp_path / "out"
    for args in (["simulate", "--waypoints", str(bad)], ["sweep", "--waypoints", str(bad), "--param", "plant.m=1,2"],
                 ["export-ssp", str(tmp_path / "s.ssp"), "--waypoints", str(bad)],
                 ["build", "trajectory", "--waypoints", str(bad), "--out", str(tmp_path / "fmus")],
                 ["build", "--system", "--waypoints", str(bad), "--out", str(tmp_path / "loop.fmu")]):
        proc = quadfmu(*args, "--fmu-dir", fmu_dir, *(["--out", str(out)] if "--out" not in args and
                                                      args[0] != "export-ssp" else []))
        assert proc.returncode == 2 and f"--waypoints {bad}: waypoint table {why}" in proc.stderr, (args, proc.stderr)
    # the same table given as the parameter's value: refused by the checks before any FMU runs
    proc = quadfmu("simulate", "--set", f"trajectory.waypoints={bad.read_text()}", "--fmu-dir", fmu_dir,
                   "--out", str(out), "--quiet")
    assert proc.returncode == 2 and f"trajectory.waypoints: waypoint table {why}" in proc.stderr, proc.stderr
    assert not (out / "results.csv").exists() and not (tmp_path / "s.ssp").exists()
    assert not list(tmp_path.glob("**/*.fmu"))
    none = tmp_path / "none.txt"
    for args, message in ((["--waypoints", str(TWO), "--set", "trajectory.climb_time=3"],
                           "--waypoints replaces the mission: --set trajectory.climb_time=3 does not apply with it"),
                          (["--waypoints", str(none)], f"--waypoints {none}: no such file")):
        proc = quadfmu("simulate", *args, "--fmu-dir", fmu_dir, "--out", str(out))
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr


def test_the_exported_ssp_carries_the_table(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["plant"].parent)
    proc = quadfmu("export-ssp", str(tmp_path / "w.ssp"), "--waypoints", str(EIGHT), "--fmu-dir", fmu_dir)
    assert proc.returncode == 0, proc.stderr
    system, extracted = read_ssp(tmp_path / "w.ssp")
    shutil.rmtree(extracted)
    assert system.components["trajectory"].parameters["waypoints"] == compact(EIGHT)
    assert system.stop == 44.0
    assert main(["simulate", str(tmp_path / "w.ssp"), "--stop", "3", "--out", str(tmp_path / "ssp"), "--quiet",
                 "--no-plots"]) == 0
    fly("simulate", EIGHT, tmp_path / "cli", "--fmu-dir", fmu_dir, "--stop", "3")
    np.testing.assert_array_equal(positions(tmp_path / "ssp")[1], positions(tmp_path / "cli")[1])


def test_a_trajectory_fmu_built_with_a_table_flies_it_in_fmusim(fmusim, tmp_path):
    proc = quadfmu("build", "trajectory", "--waypoints", str(EIGHT), "--out", str(tmp_path))
    assert proc.returncode == 0 and "flies the table" in proc.stdout, proc.stdout + proc.stderr
    fmu = tmp_path / "trajectory.fmu"
    md = read_model_description(str(fmu))
    assert next(v for v in md.modelVariables if v.name == "waypoints").start == compact(EIGHT)
    assert float(md.defaultExperiment.stopTime) == 44.0
    run = run_fmusim(fmusim, fmu, 44.0, 0.25)  # nothing set: the FMU's own default
    assert run.returncode == 0, run.log[-3000:]
    rows = np.array(run.rows)
    eight = WaypointTrajectory.from_table(EIGHT.read_text())
    expected = np.array([eight.reference(t) for t in rows[:, 0]])
    got = rows[:, [run.columns.index(n) for n in REFERENCE.names]]
    assert len(rows) == 177 and np.max(np.abs(got - expected)) < 1e-12
    # the parameter set by the host still replaces the baked table
    run = run_fmusim(fmusim, fmu, 6.0, 0.5, start={"waypoints": "0 0 0 0 0; 6 1 0.5 1.5 0.3"})
    assert run.returncode == 0 and run.rows[-1][run.columns.index("x_d")] == 1.0, run.log[-3000:]


def test_the_loop_as_one_fmu_flies_the_table(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["plant"].parent)
    out = tmp_path / "loop.fmu"
    proc = quadfmu("build", "--system", "--waypoints", str(TWO), "--fmu-dir", fmu_dir, "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    md = read_model_description(str(out))
    assert float(md.defaultExperiment.stopTime) == 6.0
    assert next(v for v in md.modelVariables if v.name == "trajectory.waypoints").start == compact(TWO)
    result = simulate_fmu(str(out), output_interval=0.01, output=["plant.x", "plant.y", "plant.z"])
    assert result["time"][-1] == pytest.approx(6.0)
    fly("simulate", TWO, tmp_path / "cli", "--fmu-dir", fmu_dir)
    t, pos = positions(tmp_path / "cli")
    got = np.column_stack([result[f"plant.{a}"] for a in "xyz"])
    common = np.searchsorted(np.round(t, 9), np.round(result["time"], 9))
    assert np.max(np.abs(got - pos[common])) <= 1e-9
    # a table with spaces, which the container cannot carry, is refused up front with the form it can
    proc = quadfmu("build", "--system", "--set", "trajectory.waypoints=0 0 0 0 0; 6 1 0.5 1.5 0.3", "--fmu-dir",
                   fmu_dir, "--out", str(tmp_path / "spaces.fmu"))
    assert proc.returncode == 2 and "String start values without spaces or line breaks only" in proc.stderr, (
        proc.stderr)
