"""``quadfmu simulate`` and ``quadfmu export-ssp`` from the command line."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from cosim import read_csv


def quadfmu(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def fmu_dir(built_fmus):
    return str(built_fmus["plant"].parent)


def test_simulate_writes_results_summary_and_plots(fmu_dir, tmp_path):
    proc = quadfmu("simulate", "--fmu-dir", fmu_dir, "--stop", "3", "--out", str(tmp_path), "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert f"using FMUs in {fmu_dir}" in proc.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "completed" and s["algorithm"] == "gauss-seidel" and s["steps"] == 3000
    assert set(s["fmus"]) == {"plant", "controller", "trajectory", "wind"}
    names, data = read_csv(tmp_path / "results.csv")
    assert data.shape[0] == 301 and "controller.omega1" in names and "plant.phi" in names
    for png in ("path3d", "tracking", "errors", "attitude", "rotors", "flapping"):
        assert (tmp_path / f"{png}.png").is_file()


def test_simulate_with_settings_and_recording_choice(fmu_dir, tmp_path):
    proc = quadfmu("simulate", "--fmu-dir", fmu_dir, "--stop", "12", "--out", str(tmp_path), "--quiet",
                   "--no-plots", "--set", "trajectory.climb_height=2", "--set", "plant.A1c=0",
                   "--record", "plant.z,trajectory.z_d,plant.beta", "--output-interval", "0.1",
                   "--algorithm", "jacobi")
    assert proc.returncode == 0, proc.stderr
    names, data = read_csv(tmp_path / "results.csv")
    assert names[:4] == ["time", "trajectory.z_d", "plant.z", "plant.beta"]
    assert data.shape[0] == 121 and data[-1, 1] == pytest.approx(2.0)
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["algorithm"] == "jacobi" and s["parameters"]["plant"] == {"A1c": "0"}


def test_export_then_simulate_the_archive(fmu_dir, tmp_path):
    proc = quadfmu("export-ssp", str(tmp_path / "q.ssp"), "--fmu-dir", fmu_dir)
    assert proc.returncode == 0 and proc.stdout.strip() == str(tmp_path / "q.ssp")
    proc = quadfmu("simulate", str(tmp_path / "q.ssp"), "--stop", "1", "--out", str(tmp_path / "o"), "--quiet",
                   "--no-plots", "--set", "controller.Gamma1=7e-3")
    assert proc.returncode == 0, proc.stderr
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["parameters"]["controller"]["Gamma1"] == "7e-3" and s["parameters"]["plant"]["m"] == 0.8


@pytest.mark.parametrize(("args", "expect"), [
    (["--set", "plant.mass=1"], "quadfmu simulate: error: plant.mass: no such parameter; did you mean plant.m"),
    (["--set", "plant.m=abc"], "quadfmu simulate: error: plant.m: value 'abc' is not a number"),
    (["--set", "plant.m=-1"], "quadfmu simulate: error: plant.m: value -1.0 kg is invalid: expected >= 0 kg"),
    (["--set", "rotor.m=1"], "unknown component 'rotor'; known: trajectory, wind, plant, controller"),
    (["--set", "plant.m"], "expected component.parameter=value"),
    (["--stop", "1.0003"], "stop = 1.0003 s is not a whole number of steps of 0.001 s from 0.0 s"),
    (["--step", "0"], "step = 0.0 s is invalid: expected > 0 s"),
    (["--fmu", "plant=no/such.fmu"], "plant: no/such.fmu: no such file"),
    (["--fmu", "rotor=x.fmu"], "no component 'rotor' in system 'quadrotor'"),
    (["--record", "plant.altitude"], "plant.altitude: cannot record: no such variable"),
])
def test_bad_input_stops_before_the_first_step(fmu_dir, tmp_path, args, expect):
    proc = quadfmu("simulate", "--fmu-dir", fmu_dir, "--out", str(tmp_path / "o"), "--quiet", *args)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert expect in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "o" / "results.csv").exists() or expect.endswith("no such variable")


def test_corrupt_fmu_and_system_files(fmu_dir, tmp_path):
    (tmp_path / "junk.fmu").write_text("not a zip")
    proc = quadfmu("simulate", "--fmu-dir", fmu_dir, "--fmu", f"controller={tmp_path / 'junk.fmu'}",
                   "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    assert f"controller: {tmp_path / 'junk.fmu'}: not an FMU (not a zip archive)" in proc.stderr
    proc = quadfmu("simulate", str(tmp_path / "missing.ssp"), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "missing.ssp: no such file" in proc.stderr


def test_a_diverging_run_exits_non_zero_with_its_status(fmu_dir, tmp_path):
    proc = quadfmu("simulate", "--fmu-dir", fmu_dir, "--out", str(tmp_path), "--quiet", "--no-plots",
                   "--stop", "30", "--set", "controller.filter_wn=50")
    assert proc.returncode == 1
    assert "status: diverged" in proc.stdout
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "diverged" and s["t_end"] == pytest.approx(21.7, abs=1.5)  # docs/model.md §3.1


@pytest.mark.parametrize("fmi", ["2", "3"])
def test_a_step_the_plant_cannot_complete_is_a_failure_with_the_results_kept(fmu_dir, tmp_path, fmi):
    """All four rotors stopped (the controller's Cf ten times too small): at t = 10.282 s the plant's flapping
    outputs are not finite. The plant discards the step, as FMI intends, and the run ends discarded, exit 1."""
    args = ["--fmu-dir", fmu_dir] if fmi == "2" else ["--fmi", "3"]
    proc = quadfmu("simulate", *args, "--set", "controller.Cf=1e-7", "--stop", "12", "--no-plots", "--quiet",
                   "--out", str(tmp_path))
    assert proc.returncode == 1, proc.stderr
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["status"] == "discarded" and s["failed_component"] == "plant" and s["t_end"] == pytest.approx(10.282)
    assert s["message"] == (f"plant: fmi{fmi}DoStep returned discard at t = 10.282 s: plant: non-finite values after "
                            "the step from t = 10.282 s: beta, beta_perp, mu")
    _, data = read_csv(tmp_path / "results.csv")
    assert data[-1, 0] == pytest.approx(10.282)  # the results so far, to the last step completed


def test_runs_and_sweeps_that_would_never_end_are_refused_up_front(fmu_dir, tmp_path):
    never = quadfmu("simulate", "--fmu-dir", str(fmu_dir), "--step", "1e-12", "--stop", "70", "--out",
                    str(tmp_path / "never"))
    assert never.returncode == 2, never.stderr
    assert "is 7e+13 steps, over the limit of 1e+09: about 288 years" in never.stderr  # 7e13 x 0.13 ms, never.stderr
    assert not (tmp_path / "never" / "results.csv").exists()
    many = quadfmu("sweep", "--fmu-dir", str(fmu_dir), "--sample", "plant.m=uniform:0.6:1", "--runs", "1000000000",
                   "--out", str(tmp_path / "many"))
    assert many.returncode == 2 and "1e+09 runs, over the limit of --max-runs 1e+06" in many.stderr, many.stderr
    raised = quadfmu("sweep", "--fmu-dir", str(fmu_dir), "--param", "plant.m=0.8,0.9", "--max-runs", "1",
                     "--out", str(tmp_path / "raised"))
    assert raised.returncode == 2 and "2 runs, over the limit of --max-runs 1" in raised.stderr, raised.stderr
