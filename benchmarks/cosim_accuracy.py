"""Accuracy of the co-simulated mission against the continuous-time reference, per step and algorithm.

Usage::

    python benchmarks/cosim_accuracy.py [--steps 0.004,0.002,0.001,0.0005] [--fmu-dir DIR]

The reference is the monolithic closed loop integrated by DOP853 (rtol 1e-10), sampled every
20 ms; each co-simulation records every 20 ms too. Prints the largest position difference over
all samples, and the wall time of each run.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from cosim import RunOptions, read_csv, simulate
from cosim.quadrotor import default_fmus, default_system, run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission


def positions(path: Path) -> np.ndarray:
    names, data = read_csv(path)
    return data[:, [names.index(f"plant.{a}") for a in "xyz"]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", default="0.004,0.002,0.001,0.0005")
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    steps = [float(s) for s in args.steps.split(",")]
    fmus = default_fmus(args.fmu_dir)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        run_reference(ClosedLoop(PlantParams(), ControllerParams(), Mission()), tmp / "ref", method="DOP853",
                      step=5e-4, output_interval=0.02)
        ref = positions(tmp / "ref" / "results.csv")
        print("| step [ms] | algorithm | max position error [m] | status | wall time [s] |")
        print("|---|---|---|---|---|")
        for h in steps:
            for alg in ("gauss-seidel", "jacobi"):
                out = tmp / f"{alg}-{h}"
                s = simulate(default_system(fmus), out, RunOptions(step=h, algorithm=alg, output_interval=0.02))
                pos = positions(out / "results.csv")
                err = float(np.max(np.abs(pos - ref[: len(pos)])))
                print(f"| {h * 1e3:g} | {alg} | {err:.3g} | {s['status']} | {s['wall_time_s']:.1f} |")


if __name__ == "__main__":
    main()
