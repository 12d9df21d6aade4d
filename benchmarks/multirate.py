"""The mission with the controller at 1, 2, 5 and 10 ms (plant at 1 ms, trajectory at 10 ms): errors and time.

Usage::

    python benchmarks/multirate.py [--stop 70] [--algorithm gauss-seidel] [--repeat 3] [--fmu-dir DIR]

For each controller step: the mission's largest tracking errors, the largest distance of the
position from the continuous-time reference (the monolithic closed loop under RK4 at 0.5 ms, 8 µm
from DOP853 at 1 ms, docs/cosimulation.md), and the wall time of the stepping loop (the median
of ``--repeat`` runs, the cases taken round by round), against the single-rate run (everything at
1 ms) measured in the same session. Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np

from cosim import RunOptions, read_csv, simulate
from cosim.quadrotor import MISSION, default_fmus, default_system, run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission


def positions(path: Path) -> np.ndarray:
    names, data = read_csv(path)
    return data[:, [names.index(f"plant.{a}") for a in "xyz"]]


RATES = ((0.001, 0.001), (0.001, 0.01), (0.002, 0.01), (0.005, 0.01), (0.01, 0.01))  # controller, trajectory [s]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=70.0)
    parser.add_argument("--algorithm", default="gauss-seidel", choices=("gauss-seidel", "jacobi"))
    parser.add_argument("--repeat", type=int, default=3, help="interleaved runs of each case; the loop's median")
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    if args.repeat < 1:
        raise SystemExit(f"--repeat must be at least 1, not {args.repeat}")
    fmus = default_fmus(args.fmu_dir)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        loop = ClosedLoop(PlantParams(), ControllerParams(), Mission())
        run_reference(loop, tmp / "ref", method="rk4", step=5e-4, stop=args.stop, output_interval=0.01)
        ref = positions(tmp / "ref" / "results.csv")
        walls: dict[tuple[float, float], list[float]] = {rates: [] for rates in RATES}
        first: dict[tuple[float, float], tuple[dict, float]] = {}
        for _ in range(args.repeat):  # round by round, so that every case sees the same machine
            for controller, trajectory in RATES:
                out = tmp / f"c{controller}-t{trajectory}"
                s = simulate(default_system(fmus), out, RunOptions(
                    stop=args.stop, step=1e-3, algorithm=args.algorithm, observers=(MISSION,),
                    rates={"controller": controller, "trajectory": trajectory}))
                walls[controller, trajectory].append(s["step_loop_wall_time_s"])
                if (controller, trajectory) not in first:
                    dist = float(np.max(np.linalg.norm(positions(out / "results.csv") - ref, axis=1)))
                    first[controller, trajectory] = s, dist
        print(f"| controller | trajectory | max error x / y / z [mm] | from the reference [mm] | loop [s], median of "
              f"{args.repeat} | x single |")
        print("|---|---|---|---|---|---|")
        base = statistics.median(walls[RATES[0]])
        for controller, trajectory in RATES:
            s, dist = first[controller, trajectory]
            err, wall = s["mission"]["max_abs_error"], statistics.median(walls[controller, trajectory])
            print(f"| {1e3 * controller:g} ms | {1e3 * trajectory:g} ms | {s['status']}: "
                  f"{1e3 * err['x']:.2f} / {1e3 * err['y']:.2f} / {1e3 * err['z']:.2f} | {1e3 * dist:.3f} | "
                  f"{wall:.2f} | {wall / base:.2f} |", flush=True)


if __name__ == "__main__":
    main()
