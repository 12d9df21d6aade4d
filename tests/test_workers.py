"""Long-lived sweep workers: reuse gives the results of a fresh process, and a worker that dies,
hangs or fails fatally is replaced without losing the sweep."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cosim import RunOptions, Session, write_ssp
from cosim.quadrotor import MISSION, default_system
from cosim.quadrotor.checks import PARAMETER_BOUNDS
from cosim.sweeps.pool import run_local, started_workers
from cosim.sweeps.workers import Job, WorkerProcess
from cosim.system import Component, Connection

HOSTS = Path(__file__).resolve().parent / "hosts"
STOP = 0.5
# one parameter of each component of the mission, and the fault injector's switch
GOOD = {"plant.m": "0.85", "controller.Gamma1": "0.0002", "trajectory.circle_radius": "2.5", "fault.mode": "0"}


def quadfmu(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def faulty_ssp(built_fmus, c_fmus, tmp_path_factory):
    """The mission with the C fault injector reading plant.z (it fails as its ``mode`` says at 0.2 s)."""
    system = default_system(built_fmus)
    system.components["fault"] = Component("fault", c_fmus["fault"], {"fail_at": 0.2, "mode": 0.0})
    system.connections.append(Connection("plant", "z", "fault", "u"))
    ssp = write_ssp(system, tmp_path_factory.mktemp("faulty") / "faulty.ssp")
    return ssp, hashlib.sha256(ssp.read_bytes()).hexdigest()


def _fresh(ssp: Path, settings: dict, out: Path) -> dict:
    """The same run as ``quadfmu simulate`` in a process of its own."""
    sets = [a for name, value in settings.items() for a in ("--set", f"{name}={value}")]
    proc = quadfmu("simulate", str(ssp), *sets, "--stop", repr(STOP), "--step", "0.001", "--out", str(out),
                   "--quiet", "--no-plots")
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads((out / "summary.json").read_text())


def _same(a: dict, b: dict) -> None:
    for key in ("status", "message", "failed_component", "steps", "t_end", "rows", "parameters", "mission"):
        assert a[key] == b[key], key


def test_a_reused_worker_gives_the_results_of_a_fresh_process(faulty_ssp, tmp_path):
    """Bit-identical results.csv after runs that ended in error, divergence, timeout and fmi2Fatal,
    for a change of a parameter of every component."""
    ssp, digest = faulty_ssp
    worker = WorkerProcess()
    try:
        def run(k, settings, keep=None, timeout=120.0):
            job = Job(k, str(ssp), digest, settings, stop=STOP, step=1e-3, keep=str(keep) if keep else None,
                      observers=(MISSION,), checks=(PARAMETER_BOUNDS,))
            return worker.run(job, timeout)

        assert run(0, {"plant.m": "0.75"})["status"] == "completed"
        pid = worker.pid
        assert run(1, {"fault.mode": "2"})["status"] == "error"  # fmi2Error: the instances are freed cleanly
        assert run(2, {"fault.mode": "3"})["status"] == "diverged"
        assert run(3, {"plant.m": "abc"})["status"] == "refused"
        assert worker.pid == pid  # still the first process: nothing above made it unusable
        reused = run(4, GOOD, keep=tmp_path / "reused")
        assert reused["status"] == "completed" and worker.pid == pid
        assert run(5, {"fault.mode": "4"}, timeout=3.0) == {"status": "timeout",
                                                           "message": "run exceeded the timeout of 3 s"}
        fatal = run(6, {"plant.max_step": "0"})  # passes min="0"; the slave wants > 0 and fails fatally
        assert fatal["status"] == "error" and "fatal" in fatal["message"]
        after = run(7, GOOD, keep=tmp_path / "after")
        assert after["status"] == "completed" and worker.started == 3  # replaced after the hang and the fmi2Fatal
        for key, value in GOOD.items():  # one component's parameter at a time, after a run with all of them
            one = run(8, {key: value}, keep=tmp_path / key)
            assert one["status"] == "completed"
    finally:
        worker.close()
    fresh = _fresh(ssp, GOOD, tmp_path / "fresh")
    for label in ("reused", "after"):
        assert (tmp_path / label / "results.csv").read_bytes() == (tmp_path / "fresh" / "results.csv").read_bytes()
        _same(json.loads((tmp_path / label / "summary.json").read_text()), fresh)
    key = "trajectory.circle_radius"
    _same(json.loads((tmp_path / key / "summary.json").read_text()), _fresh(ssp, {key: GOOD[key]}, tmp_path / "one"))
    assert (tmp_path / key / "results.csv").read_bytes() == (tmp_path / "one" / "results.csv").read_bytes()


def test_a_crash_and_a_hang_are_recorded_and_the_sweep_goes_on(faulty_ssp, tmp_path):
    ssp, _ = faulty_ssp
    proc = quadfmu("sweep", str(ssp), "--param", "fault.mode=0,5,4,0", "--stop", "1", "--timeout", "8",
                   "--workers", "2", "--quiet", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr[-2000:]
    with open(tmp_path / "runs.csv", encoding="utf-8") as fh:
        rows = [line.split(",") for line in fh.read().splitlines()[1:]]
    assert [r[2] for r in rows] == ["completed", "crashed", "timeout", "completed"]
    assert "the worker process died during run 1 (killed by SIGSEGV)" in rows[1][3]
    assert rows[2][3] == "run exceeded the timeout of 8 s"
    assert rows[0][4:] == rows[3][4:]  # the same run before and after the replacements
    summary = json.loads((tmp_path / "sweep.json").read_text())
    assert summary["statuses"] == {"completed": 2, "crashed": 1, "timeout": 1}
    assert summary["worker_processes"] in (3, 4)  # 2, and a new one for a lost one that had runs left


def test_a_session_reset_between_runs_holds_its_memory(built_fmus, tmp_path):
    """Good runs in one session: the instances are reset, nothing is loaded again."""
    import resource

    options = RunOptions(stop=0.01, step=1e-3, output_interval=0.01)
    with Session(default_system(built_fmus)) as session:
        for _ in range(20):
            session.run(tmp_path, options)
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        maps = Path(f"/proc/{os.getpid()}/maps").read_text().count("\n")
        for _ in range(100):
            assert session.run(tmp_path, options)["status"] == "completed"
        grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
        assert Path(f"/proc/{os.getpid()}/maps").read_text().count("\n") <= maps + 8  # no binary loaded again
    assert grown < 4096, f"{grown} kB more after 100 runs"


def test_two_hundred_alternating_fatal_and_good_runs_under_a_memory_checker(built_fmus, tmp_path):
    """The zero-mass fmi2Fatal path, then a good run, 100 times in one process, with Python's debug
    allocator (freed memory is overwritten, buffer ends are guarded) and glibc's heap checks (any
    inconsistency aborts): the process exits cleanly and every run ends as it should."""
    env = dict(os.environ, PYTHONMALLOC="debug", MALLOC_CHECK_="3", MALLOC_PERTURB_="165")
    proc = subprocess.run([sys.executable, str(HOSTS / "alternating_runs.py"), str(built_fmus["plant"].parent),
                           "200", str(tmp_path)], capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "statuses completed=100 error=100" in proc.stdout
    for bad in ("corrupted", "Fatal Python error", "double free", "malloc()", "free()"):
        assert bad not in proc.stderr


def test_the_workers_started_before_the_plan_are_the_ones_that_run_it(built_fmus, tmp_path):
    """run_local takes the processes started_workers started (as quadfmu sweep starts them before its plan), and
    started_workers closes them all when its block ends."""
    ssp = write_ssp(default_system(built_fmus), tmp_path / "system.ssp")
    digest = hashlib.sha256(ssp.read_bytes()).hexdigest()
    jobs = [Job(i, str(ssp), digest, {"plant.m": str(0.8 + 0.01 * i)}, 0.05, 1e-3) for i in range(4)]
    answered = []
    with started_workers(2) as procs:
        pids = {p.pid for p in procs}
        assert len(pids) == 2 and None not in pids
        count = run_local(jobs, 2, 120.0, lambda job, summary: answered.append(summary["worker"]["pid"]), procs)
        assert count == 2 and set(answered) == pids, (pids, answered)
        assert all(p.pid is None for p in procs)  # run_local closed them; the block's end closes them again
    assert len(answered) == 4
