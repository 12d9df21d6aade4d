"""Speed-up of a sweep on 2 workers over 1: the same runs of the mission, measured in one session.

Usage::

    python benchmarks/sweep_scaling.py [--runs 8] [--stop 70] [--fmu-dir DIR]

Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

from cosim.defaults import default_fmus, quadrotor_system
from cosim.ssp import write_ssp
from cosim.sweep import parse_grid, plan, sweep


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=8)
    parser.add_argument("--stop", type=float, default=70.0)
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    masses = ",".join(repr(0.7 + 0.2 * k / max(1, args.runs - 1)) for k in range(args.runs))
    settings = plan([parse_grid(f"plant.m={masses}")], [])
    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(quadrotor_system(default_fmus(args.fmu_dir)), Path(tmp) / "system.ssp")
        wall = {}
        tables = {}
        for workers in (1, 2):
            out = Path(tmp) / f"w{workers}"
            result = sweep(ssp, settings, out, stop=args.stop, step=1e-3, workers=workers)
            wall[workers] = result.summary["wall_time_s"]
            tables[workers] = (out / "runs.csv").read_text()
    print(f"{args.runs} runs of {args.stop:g} s: 1 worker {wall[1]:.1f} s, 2 workers {wall[2]:.1f} s, "
          f"speed-up {wall[1] / wall[2]:.2f}; identical runs.csv: {tables[1] == tables[2]}")


if __name__ == "__main__":
    main()
