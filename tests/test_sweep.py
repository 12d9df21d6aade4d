"""Sweeps: specification, reproducibility, failures recorded, timeouts, pool and Dask giving one table."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cosim import write_ssp
from cosim.errors import SweepError
from cosim.quadrotor import default_system
from cosim.sweeps.spec import parse_grid, parse_sample, plan
from cosim.system import Component, Connection


def quadfmu(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=timeout)


def table(path):
    with open(path, encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_grid_and_sample_specifications():
    assert parse_grid("plant.m=0.6:1.0:5") == ("plant.m", ["0.6", "0.7", "0.8", "0.9", "1.0"])
    assert parse_grid("controller.Gamma1=7e-5,7e-3") == ("controller.Gamma1", ["7e-5", "7e-3"])
    assert parse_grid("wind.seed=1:4:4") == ("wind.seed", ["1", "2", "3", "4"])  # whole numbers for an Integer
    assert parse_grid("plant.m=1:2:3") == ("plant.m", ["1.0", "1.5", "2.0"])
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
    proc = quadfmu("sweep", "--param", "plant.m=0.8,0,-1", "--stop", "1", "--workers", "2", "--quiet",
                   "--fmu-dir", str(built_fmus["plant"].parent), "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    rows = table(tmp_path / "runs.csv")
    assert [r["status"] for r in rows] == ["completed", "refused", "refused"]  # 0 kg: the class's m > 0, first
    assert "plant.m: PlantParams.m = 0.0 kg is invalid: expected > 0 kg" in rows[1]["message"]
    assert "plant.m: value -1.0 kg is invalid: expected >= 0 kg" in rows[2]["message"]  # the model description's
    # with --strict the same sweep writes the same table and exits 1, naming what failed
    strict = quadfmu("sweep", "--param", "plant.m=0.8,0,-1", "--stop", "1", "--workers", "2", "--quiet", "--strict",
                     "--fmu-dir", str(built_fmus["plant"].parent), "--out", str(tmp_path / "strict"))
    assert strict.returncode == 1 and "2 of 3 runs failed (refused 2); --strict exits 1" in strict.stderr, strict.stderr
    assert table(tmp_path / "strict" / "runs.csv") == rows
    ok = quadfmu("sweep", "--param", "plant.m=0.8,0.9", "--stop", "0.1", "--workers", "2", "--quiet", "--strict",
                 "--no-plots", "--fmu-dir", str(built_fmus["plant"].parent), "--out", str(tmp_path / "ok"))
    assert ok.returncode == 0, ok.stderr
    assert "plot:" not in ok.stdout and not list((tmp_path / "ok").glob("*.png"))
    # both workers ran a run
    summary = json.loads((tmp_path / "ok" / "sweep.json").read_text())
    assert (summary["worker_processes"], summary["answering_processes"]) == (2, 2), summary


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
    (["--param", "plant.mass=1,2"], "quadfmu sweep: error: plant.mass: no such parameter; did you mean plant.m"),
    (["--param", "rotor.m=1,2"], "rotor.m: unknown component 'rotor'"),
    (["--param", "plant.m=0.7..1.0"], "quadfmu sweep: error: plant.m: value '0.7..1.0' is not a number"),
    (["--sample", "plant.m=beta:1:2"], "DIST one of uniform, normal, loguniform"),
])
def test_bad_sweeps_are_refused_before_any_run(built_fmus, tmp_path, args, expect):
    proc = quadfmu("sweep", *args, "--stop", "1", "--fmu-dir", str(built_fmus["plant"].parent),
                   "--out", str(tmp_path))
    assert proc.returncode == 2 and expect in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "runs.csv").exists()


def test_an_interrupted_sweep_keeps_its_runs_and_resumes(built_fmus, tmp_path):
    import signal
    import time

    spec = ["--param", "plant.m=0.7:0.9:6", "--stop", "1", "--workers", "1", "--quiet",
            "--fmu-dir", str(built_fmus["plant"].parent)]
    out = tmp_path / "cut"
    proc = subprocess.Popen([sys.executable, "-m", "cosim", "sweep", *spec, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "runs.csv").is_file() and len((out / "runs.csv").read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-2000:]
    assert "--resume runs the others" in err
    kept = table(out / "runs.csv")
    assert 2 <= len(kept) < 6 and all(r["status"] == "completed" for r in kept)
    assert json.loads((out / "sweep.json").read_text())["status"] == "interrupted"
    resumed = quadfmu("sweep", *spec, "--out", str(out), "--resume")
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert f"; {len(kept)} were done before" in resumed.stdout
    whole = quadfmu("sweep", *spec, "--out", str(tmp_path / "whole"))
    assert whole.returncode == 0, whole.stderr[-2000:]
    assert (out / "runs.csv").read_text() == (tmp_path / "whole" / "runs.csv").read_text()
    other = quadfmu("sweep", *spec[:1], "plant.m=0.7:0.9:5", *spec[2:], "--out", str(out), "--resume")
    assert other.returncode == 2 and "was planned with another plan" in other.stderr


def test_a_dask_cluster_started_by_hand_keeps_the_system_loaded_between_sweeps(built_fmus, tmp_path):
    """A scheduler and a worker on 127.0.0.1, as docs/sweeps.md starts them; the second sweep of the
    same system finds it loaded (keyed by the archive's digest), another system is loaded anew."""
    import time

    scheduler_file = tmp_path / "scheduler.json"
    bin_dir = Path(sys.executable).parent
    env = dict(os.environ)
    scheduler = subprocess.Popen([str(bin_dir / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--no-dashboard", "--scheduler-file", str(scheduler_file)],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    worker = None
    try:
        deadline, address = time.monotonic() + 60, None
        while address is None and time.monotonic() < deadline:  # the file appears before it is written
            try:
                address = json.loads(scheduler_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        assert address, f"the Dask scheduler wrote no address into {scheduler_file} within 60 s"
        worker = subprocess.Popen([str(bin_dir / "dask"), "worker", address, "--nworkers", "1", "--nthreads", "1",
                                   "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        base = ["--param", "plant.m=0.75,0.85", "--stop", "1", "--quiet", "--scheduler", address,
                "--fmu-dir", str(built_fmus["plant"].parent)]
        loads = []
        for k, extra in enumerate(([], [], ["--set", "plant.A1c=1.5"])):
            proc = quadfmu("sweep", *base, *extra, "--out", str(tmp_path / f"s{k}"))
            assert proc.returncode == 0, proc.stderr[-2000:]
            summary = json.loads((tmp_path / f"s{k}" / "sweep.json").read_text())
            assert summary["execution"] == "dask" and summary["statuses"] == {"completed": 2}
            loads.append(summary["system_loads"])
        assert loads == [1, 0, 1]
        assert (tmp_path / "s0" / "runs.csv").read_text() == (tmp_path / "s1" / "runs.csv").read_text()
    finally:
        for p in (worker, scheduler):
            if p is not None:
                p.terminate()
                p.wait(timeout=60)


def test_sweep_in_python_refuses_an_unknown_parameter_before_any_run(built_fmus, tmp_path):
    from cosim.sweeps import sweep

    ssp = write_ssp(default_system(built_fmus), tmp_path / "system.ssp")
    with pytest.raises(SweepError, match=r"^plant\.mass: no such parameter; did you mean plant\.m\b"):
        sweep(ssp, [{"plant.mass": "1"}, {"plant.mass": "2"}], tmp_path / "out", stop=0.01, step=1e-3)
    assert not (tmp_path / "out").exists()  # refused before anything was written
    with pytest.raises(SweepError, match=r"^wind\.seed: value '1\.5' is not an integer$"):
        sweep(ssp, [{"wind.seed": "1"}, {"wind.seed": "1.5"}], tmp_path / "out", stop=0.01, step=1e-3)
    assert not (tmp_path / "out").exists()
