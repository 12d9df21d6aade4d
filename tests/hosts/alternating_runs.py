"""One process through many runs that alternate an fmi2Fatal failure (a zero mass) with good runs.

Usage: python alternating_runs.py FMU_DIR RUNS OUT_DIR

Good runs reuse one session (instances reset between runs, as in a sweep worker); a fatal
failure leaves its session unusable, so the next run loads a new one, as a replaced worker does.
Prints one line per 20 runs with the process's peak memory, then the statuses; exits 0.
"""

from __future__ import annotations

import resource
import sys
from pathlib import Path

from cosim import RunOptions, Session
from cosim.quadrotor import MISSION, default_system


def main(fmu_dir: Path, runs: int, out: Path) -> int:
    fmus = {n: fmu_dir / f"{n}.fmu" for n in ("plant", "controller", "trajectory", "wind")}
    options = RunOptions(stop=0.004, step=1e-3, output_interval=0.004, observers=(MISSION,))
    statuses: dict[str, int] = {}
    session = Session(default_system(fmus))
    for k in range(runs):
        if not session.usable:
            session.close()
            session = Session(default_system(fmus))
        s = session.run(out, options, {"plant.m": "0" if k % 2 == 0 else "0.8"})
        statuses[s["status"]] = statuses.get(s["status"], 0) + 1
        if k % 20 == 19:
            print(f"run {k + 1}: peak {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024} MB", flush=True)
    session.close()
    print("statuses", " ".join(f"{k}={v}" for k, v in sorted(statuses.items())), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])))
