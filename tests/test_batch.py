"""The batch engine: the core's kernels compiled as they are, and runs equal to the FMU route's, row by row.

Compiling takes about 15 s the first time on a machine (cached after: ``~/.cache/quadrotor-fmi``);
the tests of this file run in one process (``--dist loadfile``), so it is paid once.
"""

from __future__ import annotations

import csv
import json
import math
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim import write_ssp
from cosim.errors import SweepError
from cosim.quadrotor import MISSION, default_system
from cosim.quadrotor.checks import PARAMETER_BOUNDS
from cosim.sweeps.runs import columns, sweep
from fmus.core import controller, plant, rotation, wind
from fmus.core.params import ControllerParams, MissionParams, PlantParams
from fmus.core.trajectory import Mission, WaypointTrajectory

pytest.importorskip("numba")

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

FIGURE_EIGHT = (EXAMPLES / "waypoints" / "figure_eight.txt").read_text(encoding="utf-8")
TWO_ROWS = (EXAMPLES / "waypoints" / "two_rows.txt").read_text(encoding="utf-8")
VEHICLES = [
    {},
    {"plant.m": "0.2"},  # diverges: tilt beyond 80 deg at 11.84 s
    {"controller.Cf": "1e-7"},  # all four rotors stop: the plant's flapping outputs are not finite (discarded)
    {"trajectory.circle_time": "11", "trajectory.circle_ramp": "5", "controller.m": "1.2", "plant.flap_on": "false"},
    {"plant.A1c": "3.0", "controller.c1": "0.5", "trajectory.climb_height": "6"},
    {"plant.m": "-1"},  # refused by the parameter class
    {"plant.flap_omega": "mean", "plant.max_step": "2.5e-4", "controller.max_step": "5e-4", "plant.z_start": "0.5"},
    {"controller.c3": "60", "controller.c4": "0.5"},  # diverges: tilt
    {"wind.turbulence_W20": "7.72", "wind.seed": "3", "wind.airspeed": "5"},  # light turbulence
    {"wind.mean_x": "2", "wind.gust_start": "4", "wind.gust_length": "2", "wind.gust_y": "-3", "wind.mean_z": "0.5",
     "wind.turbulence_W20": "15.4", "wind.seed": "11", "controller.Gamma1": "0"},  # wind, gust, moderate turbulence
    {"trajectory.waypoints": FIGURE_EIGHT},  # the first 12 s of it: the climb, a third of the eight
    {"trajectory.waypoints": TWO_ROWS, "trajectory.climb_height": "9", "plant.m": "1.2", "wind.turbulence_W20": "7.72",
     "wind.seed": "5"},  # the table, not the mission's parameters, flies; in turbulence
]


def quadfmu(*args, timeout=900):
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=timeout)


def table(path):
    with open(path, encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def kernels():
    from cosim.batch.compiled import compiled_kernels

    return compiled_kernels(callable_from_python=True)


def _twin(record):
    """A record of the core as the compiled kernels take it (its named-tuple twin)."""
    return type(record).compiled(*record.values())


def test_the_compiled_kernels_return_the_cores_bits(kernels):
    """Each compiled kernel against the Python function it was compiled from, on random valid inputs."""
    rng = random.Random(3)
    eight = WaypointTrajectory.from_table(FIGURE_EIGHT)
    for mode in ("rms", "mean", "per_rotor"):
        pp = PlantParams(m=rng.uniform(0.5, 1.5), A1c=rng.uniform(0, 3), flap_omega=mode, flap_on=mode != "mean")
        cp = ControllerParams(c1=rng.uniform(1, 5), K_ux=rng.uniform(0.2, 2), Ixx=rng.uniform(1e-3, 3e-3))
        mission = Mission(MissionParams(circle_time=rng.uniform(20, 60), counter_clockwise=mode != "rms"))
        pc, cc = plant.constants(pp), controller.constants(cp)
        pc_, cc_ = _twin(pc), _twin(cc)
        for _ in range(200):
            x = np.array([rng.gauss(0, 0.5) for _ in range(12)])
            xc = np.array([rng.gauss(0, 0.05) for _ in range(14)])
            w = [rng.uniform(-100, 2000) for _ in range(4)] + [rng.gauss(0, 3) for _ in range(3)]  # speeds, wind
            hd = plant.hold(pc, *w)
            assert kernels.plant_hold(pc_, *w) == hd
            assert kernels.plant_rates(pc_, hd, x) == plant.rates(pc, hd, list(x))
            assert kernels.plant_diagnostics(pc_, x, *w) == plant.diagnostics(pc, list(x), *w)
            t = rng.uniform(-1, 75)
            ref = mission.reference(t)
            c, a = mission.climb_spline, mission.angle_spline
            assert kernels.trajectory_mission_reference(
                t, _twin(mission.geometry), np.array(c.breaks), np.array(c.coeffs), c.last, np.array(a.breaks),
                np.array(a.coeffs), a.last) == ref
            assert kernels.trajectory_waypoint_reference(t, np.array(eight.breaks), np.array(eight.coeffs),
                                                         eight.last) == eight.reference(t)
            code, value, held = controller.hold(cc, list(x), ref)
            compiled_hold = kernels.controller_hold(cc_, x, np.array(ref))
            assert compiled_hold[:2] == (code, value) and tuple(compiled_hold[2]) == held.values()
            # the loop hands the controller the plant's alpha: the same bits as its own
            s = rotation.trig(x[3], x[4], x[5])
            alpha = plant.diagnostics(pc, list(x), *w[:4], 0.0, 0.0, 0.0)[3]  # in still air
            assert kernels.controller_hold_from(cc_, x, np.array(ref), s, rotation.matrix(s), alpha) == compiled_hold
            rates = controller.law_rates(cc, held, list(xc))
            compiled = kernels.controller_law_rates(cc_, compiled_hold[2], xc)
            assert compiled[:3] == rates[:3] or math.isnan(rates[2])
            assert compiled[3] == rates[3] or rates[0] != 0
            if rates[0] == 0:
                assert kernels.controller_law_outputs(cc_, compiled_hold[2], xc, rates[2]) == controller.law_outputs(
                    cc, held, list(xc), rates[2])


def test_the_compiled_wind_returns_the_cores_bits(kernels):
    """The noise's integer hash, the Box-Muller normals and the filters, compiled, against Python."""
    rng = random.Random(8)
    for _ in range(20):
        p = wind.WindParams(turbulence_W20=rng.uniform(0, 25), altitude=rng.uniform(1, 400),
                            airspeed=rng.uniform(0, 30), seed=rng.randrange(2**31), gust_x=rng.uniform(-5, 5),
                            gust_start=rng.uniform(0, 1), mean_y=rng.uniform(-5, 5))
        h = rng.choice((1e-3, 0.01, 0.25))
        c = wind.constants(p, h)
        c_ = _twin(c)
        s = wind.initial_state(c)
        assert kernels.wind_initial_state(c_) == s
        for k in range(1, 200):
            t = k * h
            assert kernels.wind_velocity(c_, t, s) == wind.velocity(c, t, s)
            assert kernels.wind_advance(c_, s, k) == (s := wind.advance(c, s, k))
        n = rng.randrange(2**30)
        assert kernels.wind_normal_pair(int(c.key), n) == wind.normal_pair(int(c.key), n)
        assert kernels.wind_mix32(n * 7919) == wind.mix32(n * 7919)


def _numeric(row):
    return {k: row[k] for k in columns((MISSION,)) if k not in ("status", "message")}


def test_each_vehicle_equals_its_fmu_route_run(built_fmus, tmp_path):
    """Parameters of all four components varied; two runs diverge, one plant step is discarded, one run refused."""
    ssp = write_ssp(default_system(built_fmus), tmp_path / "system.ssp")
    results = {}
    for engine in ("fmu", "batch"):
        out = tmp_path / engine
        res = sweep(ssp, VEHICLES, out, stop=12.0, step=1e-3, workers=2, sampled=(), engine=engine,
                    observers=(MISSION,), checks=(PARAMETER_BOUNDS,))
        assert res.summary["engine"] == engine
        results[engine] = table(res.runs)
    statuses = [r["status"] for r in results["fmu"]]
    assert statuses == ["completed", "diverged", "discarded", "completed", "completed", "refused", "completed",
                        "diverged", "completed", "completed", "completed", "completed"], [
        r["message"] for r in results["fmu"]]
    worst = 0.0
    for a, b in zip(results["fmu"], results["batch"], strict=True):
        assert (a["status"], a["message"]) == (b["status"], b["message"])
        for k, va in _numeric(a).items():
            vb = b[k]
            assert (va == "") == (vb == ""), (k, va, vb)
            if va:
                x, y = float(va), float(vb)
                # relative, and absolute for the yaw error, which rounding alone makes (1e-18 rad): in turbulence
                # the wind FMU's filters are those of each step passed, which differ from h in the last bits
                assert abs(x - y) <= 1e-9 * max(abs(x), abs(y)) + 1e-15, (a["index"], k, x, y)
                worst = max(worst, abs(x - y) / max(abs(x), abs(y), 1e-300))
    print(f"largest relative difference from the FMU route: {worst:.3g}")


def test_the_command_line_refuses_what_the_batch_engine_cannot_fly(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["plant"].parent)
    base = ["sweep", "--engine", "batch", "--param", "plant.m=0.8,0.9", "--stop", "0.1", "--fmu-dir", fmu_dir,
            "--out", str(tmp_path / "out"), "--quiet"]
    cases = {
        ("--fmu", f"plant={built_fmus['plant']}"): "without --fmu: use --engine fmu",
        ("--rate", "controller=0.002"): "without --rate: use --engine fmu",
        ("--algorithm", "jacobi"): "runs gauss-seidel only, not jacobi: use --engine fmu",
        ("--set", "plant.omega1=100"): "cannot set plant.omega1: use --engine fmu",
        ("--keep-results",): "without --keep-results: use --engine fmu",
        ("--stop", "0.1005"): "not a whole number of steps",
    }
    for extra, message in cases.items():
        proc = quadfmu(*base, *extra)
        assert proc.returncode == 2 and message in proc.stderr, (extra, proc.stderr[-2000:])
    proc = quadfmu(*base[:-3], str(tmp_path / "system.ssp"), "--out", str(tmp_path / "o2"))
    assert proc.returncode == 2
    # without numba: the extra to install, not a traceback
    blocked = "import sys; sys.modules['numba'] = None; from cosim.cli import main; sys.exit(main(sys.argv[1:]))"
    proc = subprocess.run([sys.executable, "-c", blocked, *base], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "need the batch extra: pip install 'quadrotor-fmi[batch]'" in proc.stderr, (
        proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr


def test_a_system_of_fmi3_fmus_is_refused_before_anything_is_written(built_fmus3, tmp_path):
    ssp = write_ssp(default_system(built_fmus3), tmp_path / "system.ssp")
    with pytest.raises(SweepError, match=r"this system has FMI 3\.0 ones: drop --fmi 3: use --engine fmu"):
        sweep(ssp, [{}], tmp_path / "out", stop=0.01, step=1e-3, engine="batch")
    assert not (tmp_path / "out" / "runs.csv").exists()


def test_a_batch_sweep_from_the_command_line_resumes_and_runs_on_dask(built_fmus, tmp_path):
    fmu_dir = str(built_fmus["plant"].parent)
    spec = ["sweep", "--engine", "batch", "--sample", "plant.m=uniform:0.6:1.0", "--sample",
            "trajectory.climb_height=uniform:2:6", "--param", "controller.c3=4,8", "--runs", "5", "--seed", "3",
            "--stop", "3", "--fmu-dir", fmu_dir, "--quiet"]
    proc = quadfmu(*spec, "--out", str(tmp_path / "local"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "runs: 10 (completed 10) on the batch engine" in proc.stdout
    local = tmp_path / "local"
    summary = json.loads((local / "sweep.json").read_text())
    assert summary["engine"] == "batch" and summary["statuses"] == {"completed": 10}
    assert {p.name for p in local.glob("*.png")} >= {"histograms.png"}
    full = (local / "runs.csv").read_text()
    rows = full.splitlines()
    (local / "runs.csv").write_text("\n".join(rows[:5]) + "\n")  # four runs done, as an interrupted sweep leaves it
    proc = quadfmu(*spec, "--out", str(local), "--resume")
    assert proc.returncode == 0 and "4 were done before" in proc.stdout, proc.stdout + proc.stderr[-2000:]
    assert (local / "runs.csv").read_text() == full
    proc = quadfmu(*spec, "--out", str(tmp_path / "dask"), "--dask-local", "--workers", "2")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "dask" / "runs.csv").read_text() == full
    assert json.loads((tmp_path / "dask" / "sweep.json").read_text())["chunks"] == 2


def test_hovering_in_a_breeze_the_monte_carlo_meets_the_linear_prediction():
    """24 seeds hovering 150 s in W20 = 0.5 m/s, where the loop is nearly linear: the horizontal RMS error of the
    nonlinear loop within 15 % below and 20 % above the linearised loop's prediction (the seeds' scatter)."""
    from cosim.batch.turbulence import hover_monte_carlo
    from cosim.quadrotor.gusts import predicted_rms

    p = wind.WindParams(turbulence_W20=0.5)
    linear = predicted_rms(p).lyapunov
    rms = np.sqrt((hover_monte_carlo(p, range(1, 25), duration=150.0) ** 2).mean(axis=0))
    ratio = [rms[i] / linear[a] for i, a in enumerate("xy")]
    print(f"Monte Carlo over linear, x and y: {ratio[0]:.3f}, {ratio[1]:.3f}")
    assert all(0.85 <= r <= 1.2 for r in ratio)
    assert linear["z"] < 1e-9 * linear["x"]  # at hover the wind has no linear path to the height


def test_the_threads_take_every_vehicle_once_and_the_count_changes_no_bit():
    """The spans of the shared loop cover 0..n-1 once each, on any number of threads; 1 and 3 threads fly the same
    rows to the bit."""
    from cosim.batch.engine import GRAB, _shared, fly_vehicles

    for n, threads in ((0, 2), (1, 3), (GRAB * 5 + 1, 3), (37, 1)):
        seen = np.zeros(n, dtype=int)

        def mark(lo, hi, out):
            out[lo:hi] += 1

        _shared(mark, n, threads, seen)
        assert (seen == 1).all(), (n, threads, seen)
    vehicles = [{"plant.m": str(0.6 + 0.05 * i), "wind.turbulence_W20": "7.7", "wind.seed": str(i)} for i in range(9)]
    one = fly_vehicles(vehicles, 0.0, 1e-3, 500, threads=1)
    three = fly_vehicles(vehicles, 0.0, 1e-3, 500, threads=3)
    assert one == three and {r["status"] for r in one} == {"completed"}


def test_a_compile_is_announced_once_per_version_with_the_last_compiles_time(tmp_path, monkeypatch):
    from cosim.batch.compiled import cache_folder, compiling

    monkeypatch.setenv("QUADFMU_CACHE", str(tmp_path))
    notes = []
    with compiling(notes.append):
        pass
    assert notes == ["compiling the batch engine's kernels, once for this version (about 15 s on a 2-core machine)"]
    assert json.loads((cache_folder() / "compiled.json").read_text())["seconds"] >= 0.0
    with compiling(notes.append):  # compiled: no word
        pass
    assert len(notes) == 1
    (tmp_path / "batch-compile.json").write_text(json.dumps({"seconds": 14.6}))
    (cache_folder() / "compiled.json").unlink()  # as a new version of the kernels finds it
    with compiling(notes.append):
        pass
    assert notes[-1].endswith("(the last compile on this machine took 15 s)")


_HITS = """
import sys
sys.path[:0] = [{root!r}]
from cosim.batch import engine, kernel
from cosim.batch.compiled import cache_folder
assert kernel.__file__.startswith({root!r}), kernel.__file__
rows = engine.fly_vehicles([{{}}], 0.0, 1e-3, 10, threads=1)
print(rows[0]["status"], cache_folder().name, sum(kernel.fly.stats.cache_hits.values()),
      sum(kernel.fly.stats.cache_misses.values()))
"""


def test_a_copy_of_the_sources_elsewhere_finds_the_compiled_kernels(tmp_path):
    """numba's own cache path holds the sources' folder; the kernels' does not, so a second clone, a new
    environment or another install prefix with the same sources loads what the first compiled."""
    import shutil

    from cosim.batch import engine
    from cosim.batch.compiled import cache_folder

    assert engine.fly_vehicles([{}], 0.0, 1e-3, 10, threads=1)[0]["status"] == "completed"  # compiled here, once
    root = Path(__file__).resolve().parents[1]
    copy = tmp_path / "elsewhere"
    for package in ("fmus", "cosim", "builders"):
        shutil.copytree(root / package, copy / package, ignore=shutil.ignore_patterns("__pycache__"))
    proc = subprocess.run([sys.executable, "-c", _HITS.format(root=str(copy))], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    status, folder, hits, misses = proc.stdout.split()
    assert (status, folder) == ("completed", cache_folder().name)
    assert (int(hits), int(misses)) == (1, 0), "the copy compiled the flight loop again"


def test_one_process_compiles_a_version_while_the_others_wait_and_load_it(tmp_path, monkeypatch):
    """Two first runs at once (a Dask cluster's workers, two sweeps): the second waits for the first's compile
    and keeps its time, rather than compiling the same code beside it."""
    import threading
    import time

    from cosim.batch.compiled import cache_folder, compiling

    monkeypatch.setenv("QUADFMU_CACHE", str(tmp_path))
    order, inside = [], threading.Event()

    def first() -> None:
        with compiling(None):
            order.append("first compiles")
            inside.set()
            time.sleep(0.5)
            order.append("first done")

    def second() -> None:
        inside.wait()
        with compiling(None):
            order.append("second loads")

    threads = [threading.Thread(target=first), threading.Thread(target=second)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    assert order == ["first compiles", "first done", "second loads"]
    assert json.loads((cache_folder() / "compiled.json").read_text())["seconds"] >= 0.5  # the first's, kept


def test_a_cache_folder_that_cannot_be_written_is_named_with_the_way_out(tmp_path):
    """numba would refuse each kernel with "no locator available"; the command says which folder and what to set."""
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    proc = subprocess.run([sys.executable, "-m", "cosim", "sweep", "--engine", "batch", "--param", "plant.m=0.8:0.8:1",
                           "--stop", "1", "--quiet", "--out", str(tmp_path / "out")], capture_output=True, text=True,
                          timeout=300, env={**os.environ, "QUADFMU_CACHE": str(blocker)})
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert f"the batch engine's compile cache {blocker}/numba-" in proc.stderr
    assert "(Not a directory); set QUADFMU_CACHE to a folder that can be" in proc.stderr
    assert "Traceback" not in proc.stderr
