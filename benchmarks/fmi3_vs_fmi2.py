"""FMI 3.0 against FMI 2.0: the cost of one step of each of the project's FMUs, and of the mission.

Usage::

    python benchmarks/fmi3_vs_fmi2.py [--steps 5000] [--missions 3] [--out build/bench-fmi]

Builds the three FMUs for both versions (into ``--out``), loads each with the master's component
(``cosim.fmi.open_fmu``), and times ``doStep`` and the batched get of the outputs and set of the
inputs through the same ports the master uses: medians over blocks of 500 calls, the two versions
alternating block by block so that both see the same machine. Then flies the mission for 5 s with
each version (medians of ``--missions`` runs, alternating) and compares the results. Not a test.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from builders.fmu import COMPONENTS, build
from cosim import RunOptions, read_csv, simulate
from cosim.fmi import open_fmu
from cosim.fmi.kinds import kind
from cosim.quadrotor import default_system

BLOCK = 500


def _component(path: Path, name: str):
    comp = open_fmu(name, path)
    comp.instantiate()
    comp.setup(0.0, None)
    comp.exit_initialization()
    real = [v for v in comp.md.modelVariables if kind(v) == "Real"]
    outs = comp.port([v.name for v in real if v.causality == "output"], "Real", "get")
    ins = comp.port([v.name for v in real if v.causality == "input"], "Real", "set")
    ins.transfer()  # the inputs' start values are in the FMU already; read them into the port
    return comp, outs, ins


def step_costs(paths: dict[int, Path], name: str, n: int, h: float) -> dict[int, dict[str, float]]:
    """Median cost [s] of doStep, get(outputs) and set(inputs) for each FMI version, alternating blocks."""
    comps = {fmi: _component(p, name) for fmi, p in paths.items()}
    clock = dict.fromkeys(paths, 0)
    times: dict[int, dict[str, list[float]]] = {fmi: {"doStep": [], "get outputs": [], "set inputs": []}
                                                for fmi in paths}
    try:
        for _ in range(max(1, n // BLOCK)):
            for fmi, (comp, outs, ins) in comps.items():
                t0 = time.perf_counter()
                for _ in range(BLOCK):
                    comp.do_step(clock[fmi] * h, h)
                    clock[fmi] += 1
                t1 = time.perf_counter()
                for _ in range(BLOCK):
                    outs.transfer()
                t2 = time.perf_counter()
                if ins.n:
                    for _ in range(BLOCK):
                        ins.transfer()
                t3 = time.perf_counter()
                times[fmi]["doStep"].append((t1 - t0) / BLOCK)
                times[fmi]["get outputs"].append((t2 - t1) / BLOCK)
                times[fmi]["set inputs"].append((t3 - t2) / BLOCK if ins.n else float("nan"))
    finally:
        for comp, _, _ in comps.values():
            comp.close()
    return {fmi: {call: statistics.median(ts) for call, ts in calls.items()} for fmi, calls in times.items()}


def missions(fmus: dict[int, dict[str, Path]], runs: int) -> tuple[dict[int, float], float]:
    """Median wall time of the 5 s mission's stepping loop for each version, and the largest difference."""
    loops: dict[int, list[float]] = {fmi: [] for fmi in fmus}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(runs):
            for fmi, paths in fmus.items():
                s = simulate(default_system(paths), Path(tmp, f"{fmi}-{k}"), RunOptions(stop=5.0, step=1e-3))
                loops[fmi].append(s["step_loop_wall_time_s"])
        data = {fmi: read_csv(Path(tmp, f"{fmi}-0", "results.csv"))[1] for fmi in fmus}
    return {fmi: statistics.median(v) for fmi, v in loops.items()}, float(np.max(np.abs(data[3] - data[2])))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--missions", type=int, default=3)
    parser.add_argument("--out", type=Path, default=Path("build/bench-fmi"))
    args = parser.parse_args()
    fmus = {fmi: {name: build(name, args.out / f"fmi{fmi}", fmi=fmi) for name in COMPONENTS} for fmi in (2, 3)}
    print(f"communication step {args.step:g} s, medians over blocks of {BLOCK} calls, versions alternating")
    print(f"{'FMU':<12} {'call':<13} {'FMI 2 [us]':>11} {'FMI 3 [us]':>11} {'3 / 2':>7}")
    for name in COMPONENTS:
        costs = step_costs({fmi: fmus[fmi][name] for fmi in fmus}, name, args.steps, args.step)
        for call in costs[2]:
            a, b = costs[2][call], costs[3][call]
            if a == a:  # no inputs: nothing to set
                print(f"{name:<12} {call:<13} {a * 1e6:>11.2f} {b * 1e6:>11.2f} {b / a:>7.2f}")
    loops, diff = missions(fmus, args.missions)
    print(f"mission 5 s at 1 ms: FMI 2 {loops[2]:.3f} s, FMI 3 {loops[3]:.3f} s, ratio {loops[3] / loops[2]:.2f}; "
          f"largest difference of the results {diff:.3g}")


if __name__ == "__main__":
    main()
