"""Sweeps against the time of their runs: long-lived workers, 1 and 2 of them, measured in one session.

Usage::

    python benchmarks/sweep_scaling.py [--runs 32] [--stop 10] [--repeat 3] [--long-runs 4] [--fmu-dir DIR]

Measures, on this machine and in this order (medians of ``--repeat``; the machine is shared, so
only ratios within one session mean much):

1. the stepping loop of one ``--stop`` mission in a loaded session (the runs' own cost);
2. the per-run overhead of a loaded session besides the loop, renewing the instances by
   ``fmi2Reset`` and by a new ``fmi2Instantiate``;
3. ``quadfmu sweep`` of ``--runs`` runs on 1 and on 2 workers, with plots and with ``--no-plots``, wall
   time from command to exit (alternating), against the target ``1.2 x (runs x loop / 2)`` and the
   speed-up of 2 workers over 1, and the speed-up that two independent processes get on this
   machine (the ceiling);
4. runs per hour per core for the 70 s mission at 1 ms (``--long-runs`` runs on 2 workers).

Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cosim import RunOptions, Session
from cosim.quadrotor import MISSION, default_fmus, default_system


def loop_time(fmus: dict, stop: float, repeat: int) -> float:
    """Median stepping-loop time [s] of one mission of ``stop`` seconds in a loaded session."""
    times = []
    with tempfile.TemporaryDirectory() as tmp, Session(default_system(fmus)) as session:
        options = RunOptions(stop=stop, step=1e-3, output_interval=stop, observers=(MISSION,))
        session.run(Path(tmp), options)  # warm: the first run imports the models
        for _ in range(repeat):
            times.append(session.run(Path(tmp), options)["step_loop_wall_time_s"])
    return statistics.median(times)


_LOOP = """
import sys, tempfile
from pathlib import Path
sys.path[:0] = [{root!r}]
from cosim import RunOptions, Session
from cosim.quadrotor import MISSION, default_system
fmus = {{n: Path({folder!r}) / f"{{n}}.fmu" for n in ("plant", "controller", "trajectory", "wind")}}
with tempfile.TemporaryDirectory() as tmp, Session(default_system(fmus)) as s:
    o = RunOptions(stop={stop!r}, step=1e-3, output_interval={stop!r}, observers=(MISSION,))
    s.run(Path(tmp), o)
    print(min(s.run(Path(tmp), o)["step_loop_wall_time_s"] for _ in range(3)))
"""


def ceiling(fmu_dir: Path, stop: float, repeat: int = 3) -> float:
    """The speed-up two independent processes get on this machine: 2 x (loop alone) / (loop beside another),
    the median of ``repeat`` measurements, alone and together alternating.

    No sweep can scale better than this; on a machine whose two cores share resources it is under 2.
    """
    code = _LOOP.format(root=str(Path(__file__).resolve().parents[1]), folder=str(fmu_dir), stop=stop)

    def loops(n: int) -> list[float]:
        procs = [subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True) for _ in range(n)]
        return [float(p.communicate()[0].split()[-1]) for p in procs]

    ratios = []
    for _ in range(repeat):
        alone = loops(1)[0]
        ratios.append(2.0 * alone / statistics.mean(loops(2)))
    return statistics.median(ratios)


def overhead(fmus: dict, runs: int = 30) -> dict[str, float]:
    """Median time [s] of a run besides its stepping loop, per policy (interleaved)."""
    out: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        sessions = {p: Session(default_system(fmus), policy=p) for p in ("reset", "instantiate")}
        options = RunOptions(stop=0.01, step=1e-3, output_interval=0.01, observers=(MISSION,))
        try:
            for s in sessions.values():
                s.run(Path(tmp), options)
            for _ in range(runs):
                for policy, s in sessions.items():
                    begun = time.perf_counter()
                    summary = s.run(Path(tmp), options, {"plant.m": "0.8"})
                    out.setdefault(policy, []).append(time.perf_counter() - begun - summary["step_loop_wall_time_s"])
        finally:
            for s in sessions.values():
                s.close()
    return {p: statistics.median(v) for p, v in out.items()}


def sweep_wall(fmu_dir: Path, runs: int, stop: float, workers: int, out: Path, plots: bool = True) -> float:
    """Wall time [s] of ``quadfmu sweep`` from command to exit (``plots=False``: with ``--no-plots``)."""
    args = [sys.executable, "-m", "cosim", "sweep", "--param", f"plant.m=0.7:0.9:{runs}", "--stop", repr(stop),
            "--workers", str(workers), "--quiet", "--fmu-dir", str(fmu_dir), "--out", str(out),
            *([] if plots else ["--no-plots"])]
    begun = time.perf_counter()
    proc = subprocess.run(args, capture_output=True, text=True)
    wall = time.perf_counter() - begun
    if proc.returncode != 0 or "completed" not in proc.stdout:
        raise SystemExit(f"sweep failed: {proc.stderr[-2000:]}")
    return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=32)
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--long-runs", type=int, default=4)
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    fmus = default_fmus(args.fmu_dir)
    fmu_dir = fmus["plant"].parent
    loop = loop_time(fmus, args.stop, max(3, args.repeat))
    print(f"stepping loop of one {args.stop:g} s mission: {loop:.3f} s", flush=True)
    for policy, t in overhead(fmus).items():
        print(f"per-run overhead besides the loop, {policy}: {1e3 * t:.1f} ms", flush=True)
    walls: dict[tuple[int, bool], list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(args.repeat):
            for plots in (True, False):
                for workers in (1, 2):
                    out = Path(tmp) / f"{rep}-{workers}-{plots}"
                    walls.setdefault((workers, plots), []).append(
                        sweep_wall(fmu_dir, args.runs, args.stop, workers, out, plots))
                    print(f"  {args.runs} runs on {workers} worker(s){'' if plots else ', --no-plots'}: "
                          f"{walls[workers, plots][-1]:.1f} s", flush=True)
        ideal = args.runs * loop / 2
        for plots in (True, False):
            one, two = statistics.median(walls[1, plots]), statistics.median(walls[2, plots])
            how = "with plots" if plots else "--no-plots"
            print(f"{args.runs} runs of {args.stop:g} s, {how}, medians: 1 worker {one:.1f} s, 2 workers {two:.1f} s")
            print(f"  2 workers against the runs' own time ({args.runs} x {loop:.3f} s / 2 = {ideal:.1f} s): "
                  f"{two / ideal:.2f} x (target <= 1.2); speed-up of 2 workers over 1: {one / two:.2f}")
        print(f"two independent processes on this machine (the ceiling of any speed-up, median of "
              f"{args.repeat}): {ceiling(fmu_dir, args.stop, args.repeat):.2f}")
        long_wall = sweep_wall(fmu_dir, args.long_runs, 70.0, 2, Path(tmp) / "long")
        per_core = args.long_runs / long_wall * 3600.0 / 2
        print(f"70 s mission at 1 ms: {args.long_runs} runs on 2 workers in {long_wall:.1f} s, "
              f"{per_core:.0f} runs per hour per core")


if __name__ == "__main__":
    main()
