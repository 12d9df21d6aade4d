"""Wall time of the reference run: RK4 at 1 ms and solve_ivp (DOP853), medians of N runs.

Usage::

    python benchmarks/reference_run.py [--runs 5]

The baseline, measured in the same process, is the bare RK4 loop over the closed loop with no
recording or metrics; the ratios say what recording, metrics and the adaptive integrator cost.
Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from cosim.quadrotor import run_reference
from fmus.core.closed_loop import ClosedLoop
from fmus.core.integrators import rk4_step
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission


def bare_rk4(loop: ClosedLoop, step: float) -> float:
    z = loop.initial_state()
    n = round(loop.trajectory.duration / step)
    start = time.perf_counter()
    for k in range(n):
        z = rk4_step(loop.derivatives, k * step, z, step)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    loop = ClosedLoop(PlantParams(), ControllerParams(), Mission())
    times: dict[str, list[float]] = {"bare RK4 loop, 1 ms": [], "reference rk4, 1 ms": [],
                                     "reference DOP853, rtol 1e-10": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.runs):  # interleaved, so that machine load affects all alike
            times["bare RK4 loop, 1 ms"].append(bare_rk4(loop, 1e-3))
            times["reference rk4, 1 ms"].append(run_reference(loop, Path(tmp), method="rk4")["wall_time_s"])
            times["reference DOP853, rtol 1e-10"].append(
                run_reference(loop, Path(tmp), method="DOP853")["wall_time_s"])
    base = statistics.median(times["bare RK4 loop, 1 ms"])
    print(f"70 s mission, medians of {args.runs} runs")
    print(f"{'case':<32} {'median [s]':>10} {'min [s]':>9} {'ratio':>7} {'x real time':>12}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:<32} {med:>10.3f} {min(ts):>9.3f} {med / base:>7.2f} {70.0 / med:>12.1f}")


if __name__ == "__main__":
    main()
