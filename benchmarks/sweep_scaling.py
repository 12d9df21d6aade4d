"""Speed-up of a sweep on 2 workers over 1: the same runs of the mission, measured in one session.

Usage::

    python benchmarks/sweep_scaling.py [--runs 8] [--stop 70] [--repeat 3] [--fmu-dir DIR]

1 and 2 workers alternate ``--repeat`` times (the machine is shared and noisy); prints each pair
and the median speed-up. Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from cosim.defaults import default_fmus, quadrotor_system
from cosim.ssp import write_ssp
from cosim.sweep import parse_grid, plan, sweep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--stop", type=float, default=70.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    masses = ",".join(repr(0.7 + 0.2 * k / max(1, args.runs - 1)) for k in range(args.runs))
    settings = plan([parse_grid(f"plant.m={masses}")], [])
    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(quadrotor_system(default_fmus(args.fmu_dir)), Path(tmp) / "system.ssp")
        ratios = []
        same = True
        for rep in range(args.repeat):
            wall, tables = {}, {}
            for workers in (1, 2):
                out = Path(tmp) / f"r{rep}-w{workers}"
                result = sweep(ssp, settings, out, stop=args.stop, step=1e-3, workers=workers)
                wall[workers] = result.summary["wall_time_s"]
                tables[workers] = (out / "runs.csv").read_text()
            same = same and tables[1] == tables[2]
            ratios.append(wall[1] / wall[2])
            print(f"{args.runs} runs of {args.stop:g} s: 1 worker {wall[1]:.1f} s, 2 workers {wall[2]:.1f} s, "
                  f"speed-up {ratios[-1]:.2f}", flush=True)
    print(f"median speed-up {statistics.median(ratios):.2f} over {args.repeat} pairs; identical runs.csv: {same}")


if __name__ == "__main__":
    main()
