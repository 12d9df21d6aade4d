"""Sweeps: specification, reproducibility, failures recorded, timeouts, pool and Dask giving one table."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from cosim.ssp import write_ssp
from cosim.sweep import SweepError, parse_grid, parse_sample, plan
from cosim.system import Component, Connection, default_system


def quadfmu(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=timeout)


def table(path):
    with open(path, encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_grid_and_sample_specifications():
    assert parse_grid("plant.m=0.6:1.0:5") == ("plant.m", ["0.6", "0.7", "0.8", "0.9", "1.0"])
    assert parse_grid("controller.Gamma1=7e-5,7e-3") == ("controller.Gamma1", ["7e-5", "7e-3"])
    assert parse_sample("plant.A1c=uniform:0:3") == ("plant.A1c", "uniform", (0.0, 3.0))
    for bad in ("plant.m", "plant=1", "plant.m=1:2", "plant.m=a:b:3"):
        with pytest.raises(SweepError, match="--param"):
            parse_grid(bad)
    with pytest.raises(SweepError, match="DIST one of uniform, normal, loguniform"):
        parse_sample("plant.A1c=gauss:0:1")
    grid = [parse_grid("plant.m=0.7,0.9"), parse_grid("plant.A1s=1,2")]
    assert plan(grid, []) == [{"plant.m": "0.7", "plant.A1s": "1"}, {"plant.m": "0.7", "plant.A1s": "2"},
                              {"plant.m": "0.9", "plant.A1s": "1"}, {"plant.m": "0.9", "plant.A1s": "2"}]
    samples = [parse_sample("plant.A1c=uniform:0:3")]
    a, b, c = plan(grid, samples, 3, seed=1), plan(grid, samples, 3, seed=1), plan(grid, samples, 3, seed=2)
    assert a == b and a != c and len(a) == 12
    assert all(0.0 <= float(r["plant.A1c"]) <= 3.0 for r in a)


@pytest.mark.slow
def test_the_same_sweep_serially_on_the_pool_and_on_a_local_dask_cluster(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["plant"].parent)
    spec = ["--param", "plant.m=0.75,0.85", "--sample", "plant.A1c=uniform:0.5:2.5", "--runs", "2",
            "--seed", "7", "--stop", "2", "--fmu-dir", fmu_dir, "--quiet"]
    outs = {}
    for name, extra in (("serial", ["--workers", "1"]), ("pool", ["--workers", "2"]),
                        ("dask", ["--dask-local", "--workers", "2"])):
        proc = quadfmu("sweep", *spec, *extra, "--out", str(tmp_path / name))
        assert proc.returncode == 0, proc.stderr[-3000:]
        outs[name] = (tmp_path / name / "runs.csv").read_text()
        assert f"runs: 4 (completed 4) on {'dask-local' if name == 'dask' else 'pool'}" in proc.stdout
    assert outs["serial"] == outs["pool"] == outs["dask"]
    rows = table(tmp_path / "pool" / "runs.csv")
    assert [r["plant.m"] for r in rows] == ["0.75", "0.75", "0.85", "0.85"]
    assert len({r["plant.A1c"] for r in rows}) == 4
    assert (tmp_path / "pool" / "histograms.png").is_file()
    assert (tmp_path / "pool" / "metrics_vs_plant_m.png").is_file()
    assert json.loads((tmp_path / "dask" / "sweep.json").read_text())["execution"] == "dask-local"


def test_failed_runs_are_recorded_and_do_not_stop_the_sweep(built_fmus, tmp_path):
    proc = quadfmu("sweep", "--param", "plant.m=0.8,0,abc", "--stop", "1", "--workers", "2", "--quiet",
                   "--fmu-dir", str(built_fmus["plant"].parent), "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    rows = table(tmp_path / "runs.csv")
    assert [r["status"] for r in rows] == ["completed", "error", "refused"]
    assert "parameter m = 0.0 kg is invalid" in rows[1]["message"]
    assert "plant.m: value 'abc' is not a number" in rows[2]["message"]


def test_a_hung_run_is_bounded_by_the_timeout(built_fmus, c_fmus, tmp_path):
    system = default_system(built_fmus)
    system.components["fault"] = Component("fault", c_fmus["fault"], {"fail_at": 0.2, "mode": 0.0})
    system.connections.append(Connection("plant", "z", "fault", "u"))
    ssp = write_ssp(system, tmp_path / "fault.ssp")
    proc = quadfmu("sweep", str(ssp), "--param", "fault.mode=0,4", "--stop", "1", "--timeout", "8",
                   "--workers", "2", "--quiet", "--out", str(tmp_path / "out"))
    assert proc.returncode == 0, proc.stderr
    rows = table(tmp_path / "out" / "runs.csv")
    assert [r["status"] for r in rows] == ["completed", "timeout"]
    assert rows[1]["message"] == "run exceeded the timeout of 8 s"


@pytest.mark.parametrize(("args", "expect"), [
    ([], "nothing to sweep: give --param or --sample"),
    (["--param", "plant.mass=1,2"], "plant.mass: no such parameter"),
    (["--param", "rotor.m=1,2"], "rotor.m: unknown component 'rotor'"),
    (["--sample", "plant.m=beta:1:2"], "DIST one of uniform, normal, loguniform"),
])
def test_bad_sweeps_are_refused_before_any_run(built_fmus, tmp_path, args, expect):
    proc = quadfmu("sweep", *args, "--stop", "1", "--fmu-dir", str(built_fmus["plant"].parent),
                   "--out", str(tmp_path))
    assert proc.returncode == 2 and expect in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "runs.csv").exists()
