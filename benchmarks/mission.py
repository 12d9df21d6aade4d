"""Wall time of the co-simulated 70 s mission (the main job), medians of N runs.

Usage::

    python benchmarks/mission.py [--runs 5] [--step 0.001] [--fmu-dir DIR]

The baseline, measured in the same run, is the monolithic reference run (RK4, same step): the
ratio is what co-simulation through FMI costs over the core models integrated in-process.
Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from cosim import RunOptions, simulate
from cosim.quadrotor import default_fmus, default_system, run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    fmus = default_fmus(args.fmu_dir)
    loop = ClosedLoop(PlantParams(), ControllerParams(), Mission())
    times: dict[str, list[float]] = {"reference (RK4, in-process)": [], "gauss-seidel": [], "jacobi": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.runs):  # interleaved so that load on the machine affects all alike
            times["reference (RK4, in-process)"].append(
                run_reference(loop, Path(tmp) / "ref", step=args.step)["wall_time_s"])
            for alg in ("gauss-seidel", "jacobi"):
                s = simulate(default_system(fmus), Path(tmp) / alg, RunOptions(step=args.step, algorithm=alg))
                times[alg].append(s["wall_time_s"])
    base = statistics.median(times["reference (RK4, in-process)"])
    print(f"70 s mission at {args.step * 1e3:g} ms, medians of {args.runs} runs")
    print(f"{'run':<30} {'median [s]':>10} {'min [s]':>8} {'ratio':>6} {'x real time':>12}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:<30} {med:>10.2f} {min(ts):>8.2f} {med / base:>6.2f} {70.0 / med:>12.1f}")


if __name__ == "__main__":
    main()
