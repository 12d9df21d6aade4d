"""The ``quadfmu`` command line: reference runs, bad input, divergence and interruption."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cosim import read_csv
from cosim.cli import main
from cosim.quadrotor import run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission


def quadfmu(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=300)


def test_reference_run_writes_results_summary_and_plots(tmp_path):
    assert main(["reference", "--out", str(tmp_path), "--stop", "12", "--quiet"]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["t_end"] == 12.0
    _, data = read_csv(tmp_path / "results.csv")
    assert data.shape[0] == 1201 and data[-1, 0] == pytest.approx(12.0)
    for png in ("path3d", "tracking", "errors", "attitude", "rotors", "flapping"):
        assert (tmp_path / f"{png}.png").stat().st_size > 10_000


def test_settings_reach_the_models(tmp_path):
    assert main(["reference", "--out", str(tmp_path), "--stop", "12", "--quiet", "--no-plots",
                 "--set", "plant.A1c=0", "--set", "plant.A1s=0", "--set", "trajectory.climb_height=2"]) == 0
    names, data = read_csv(tmp_path / "results.csv")
    assert abs(data[-1, names.index("trajectory.z_d")] - 2.0) < 1e-12
    assert abs(data[:, names.index("plant.beta")]).max() == 0.0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["parameters"]["plant"]["A1c"] == 0.0
    assert summary["parameters"]["trajectory"]["climb_height"] == 2.0  # every parameter the run used
    assert summary["parameters"]["trajectory"]["circle_radius"] == 5.0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--set", "plant.m=-1"], "PlantParams.m = -1.0 kg is invalid: expected > 0 kg"),
        (["--set", "plant.Cf=nan"], "PlantParams.Cf = nan N/rpm2 is invalid: expected a finite number"),
        (["--set", "rotor.m=1"], "unknown component 'rotor'; known: plant, controller, trajectory"),
        (["--set", "plant.mass=1"], "PlantParams has no parameter 'mass'"),
        (["--set", "wind.mean_x=5"], "--set wind.mean_x: the reference run flies the loop in still air"),
        (["--set", "plant.m"], "expected component.parameter=value"),
        (["--set", "controller.c1=fast"], "ControllerParams.c1: 'fast' is not a number (unit 1/s)"),
        (["--waypoints", "no/such/file.txt"], "--waypoints no/such/file.txt: no such file"),
        (["--stop", "1.0005"], "stop = 1.0005 s is not a whole number of steps of 0.001 s"),
        (["--step", "-1"], "step = -1.0 s is invalid"),
    ],
)
def test_bad_input_is_refused_without_traceback(tmp_path, args, message):
    proc = quadfmu("reference", "--out", str(tmp_path / "out"), "--quiet", *args)
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr


def test_waypoint_run(tmp_path):
    table = tmp_path / "wp.txt"
    table.write_text("# t x y z psi\n0 0 0 0 0\n4 1 0 2 0\n8 1 1 2 0\n")
    assert main(["reference", "--out", str(tmp_path / "o"), "--waypoints", str(table), "--quiet",
                 "--no-plots"]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["status"] == "completed" and s["t_end"] == 8.0
    assert s["mission"]["max_abs_error"]["z"] < 0.05
    assert s["parameters"]["trajectory"] == {"waypoints": "0,0,0,0,0;4,1,0,2,0;8,1,1,2,0"}  # as the FMU takes it


def test_slow_command_filters_diverge_and_keep_results(tmp_path):
    """docs/model.md §3.1: wn = 50 rad/s (zeta 0.9) diverges at t = 21.7 s."""
    proc = quadfmu("reference", "--out", str(tmp_path), "--quiet", "--no-plots",
                   "--set", "controller.filter_wn=50")
    assert proc.returncode == 1, proc.stderr
    assert "status: diverged" in proc.stdout
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "diverged" and "tilt" in s["message"]
    assert s["t_end"] == pytest.approx(21.7, abs=1.5)
    _, data = read_csv(tmp_path / "results.csv")
    assert data[-1, 0] == pytest.approx(s["t_end"], abs=0.01)


class _InterruptAt:
    def __init__(self, t_stop: float) -> None:
        self._m, self._t = Mission(), t_stop
        self.duration, self.knots = self._m.duration, self._m.knots

    def reference(self, t: float):
        if t >= self._t:
            raise KeyboardInterrupt
        return self._m.reference(t)


def test_interrupted_run_keeps_results_and_says_so(tmp_path):
    loop = ClosedLoop(PlantParams(), ControllerParams(), _InterruptAt(0.5))
    s = run_reference(loop, tmp_path, step=1e-3)
    assert s["status"] == "interrupted"
    assert json.loads((tmp_path / "summary.json").read_text())["status"] == "interrupted"
    _, data = read_csv(tmp_path / "results.csv")
    assert data[-1, 0] == pytest.approx(0.49, abs=1e-9) and data.shape[0] == 50


def test_params_listing():
    proc = quadfmu("params", "plant")
    assert proc.returncode == 0
    assert "plant.m" in proc.stdout and "kg" in proc.stdout and "vehicle mass" in proc.stdout


def test_mission_figure_example(tmp_path):
    proc = subprocess.run([sys.executable, "examples/plot_mission.py", str(tmp_path / "m.png")],
                          capture_output=True, text=True, timeout=120, cwd=Path(__file__).resolve().parents[1])
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "m.png").stat().st_size > 20_000


def _bad_paths(tmp: Path) -> list[tuple[list[str], str]]:
    afile = tmp / "a file.txt"
    afile.write_text("")
    locked = "/proc/1/quadfmu-out"  # no one, not even root, can create a folder there
    return [
        (["simulate", "--out", str(afile)], f"quadfmu simulate: error: --out {afile}: exists and is not a folder"),
        (["reference", "--out", str(afile)], f"quadfmu reference: error: --out {afile}: exists and is not a folder"),
        (["reference", "--out", locked], f"--out {locked}: cannot create the folder ("),
        (["sweep", "--out", str(afile), "--param", "plant.m=1,2"], f"--out {afile}: exists and is not a folder"),
        (["build", "--out", str(afile)], f"quadfmu build: error: --out {afile}: exists and is not a folder"),
        (["build", "--out", f"{locked}/fmus"], f"--out {locked}/fmus: cannot create the folder ("),
        (["export-ssp", str(tmp)], f"quadfmu export-ssp: error: OUT {tmp}: is a folder, expected a file name"),
        (["export-ssp", f"{locked}/x.ssp"], f"OUT {locked}/x.ssp: its folder {locked}: cannot create the folder"),
        (["linearize", "--out", str(tmp)], f"--out {tmp}: is a folder, expected a file name"),
        (["linearize", "--fmu", str(tmp / "none.fmu")], f"--fmu {tmp / 'none.fmu'}: no such file"),
        (["simulate", str(tmp / "none.ssp")], f"quadfmu simulate: error: SYSTEM {tmp / 'none.ssp'}: no such file"),
        (["simulate", "--fmu-dir", str(afile)], f"--fmu-dir {afile}: exists and is not a folder"),
        (["reference", "--waypoints", str(tmp)], f"--waypoints {tmp}: is not a file"),
        (["check", str(tmp / "none.fmu")], f"quadfmu check: error: FMU {tmp / 'none.fmu'}: no such file"),
        (["check", "--host", str(afile), str(afile)], f"--host {afile}: not an executable file"),
        (["simulate", "--step", "-1e-3"], "quadfmu simulate: error: step = -0.001 s is invalid: expected > 0 s"),
        (["reference", "--stop", "-5"], "quadfmu reference: error: stop = -5.0 s is invalid: expected > 0 s"),
        (["sweep", "--timeout", "0", "--param", "plant.m=1"], "timeout = 0.0 s is invalid: expected > 0 s"),
    ]


def test_bad_paths_and_times_get_one_line_and_exit_2(tmp_path, capsys):
    for args, expected in _bad_paths(tmp_path):
        code = main(args)
        err = capsys.readouterr().err
        assert code == 2, (args, err)
        assert expected in err and len(err.strip().splitlines()) == 1, (args, err)
        assert "Traceback" not in err


def test_missing_parents_and_spaces_in_paths_are_fine(tmp_path):
    out = tmp_path / "a new folder" / "with spaces"
    assert main(["reference", "--out", str(out), "--stop", "0.1", "--quiet", "--no-plots"]) == 0
    assert (out / "results.csv").is_file()
