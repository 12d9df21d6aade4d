"""Instructions per step of the mission, counted by valgrind: a measure the shared machine cannot blur.

Usage::

    python benchmarks/instructions.py [--steps 300]

Counts, under ``valgrind --tool=callgrind``, the instructions of (a) the core models stepped
in-process as the slaves step them and (b) this project's master with the three FMUs (the loops of
``cosim_speed.py``), each run twice: for 10 steps and for 10 + ``--steps`` steps of 1 ms. The
difference over ``--steps`` is the cost of one step, start-up and imports left out. Wall times on
this machine vary by 20 to 30 % within an hour and by a factor of two between days; instruction
counts do not, so they are the figure to compare between commits. Not a test.
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
BASE_STEPS = 10


def _child(which: str, steps: int) -> None:
    sys.path.insert(0, str(HERE))
    import cosim_speed

    stop = steps * 1e-3
    if which == "floor":
        cosim_speed.floor(stop, 1e-3)
        return
    from cosim.quadrotor import default_fmus

    fmus = default_fmus(report=lambda line: None)
    with tempfile.TemporaryDirectory() as tmp:
        cosim_speed.master(fmus, stop, 1e-3, Path(tmp) / "run")


def count(which: str, steps: int) -> int:
    """Instructions of one process that runs ``which`` for ``steps`` steps."""
    proc = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable,
                           __file__, "--child", which, str(steps)], capture_output=True, text=True)
    found = re.search(r"Collected\s*:\s*(\d+)", proc.stderr)
    if proc.returncode != 0 or not found:
        raise SystemExit(f"valgrind on {which} ({steps} steps) failed:\n{proc.stderr[-2000:]}")
    return int(found.group(1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--child", nargs=2, metavar=("WHICH", "STEPS"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        _child(args.child[0], int(args.child[1]))
        return
    if shutil.which("valgrind") is None:
        raise SystemExit("instructions.py needs valgrind (Debian: apt-get install valgrind)")
    if args.steps < 1:
        raise SystemExit(f"--steps must be at least 1, not {args.steps}")
    from cosim.quadrotor import default_fmus

    default_fmus()  # built outside the counts
    per_step = {}
    for which, label in (("floor", "(a) core models in-process"), ("master", "(b) this master + FMUs")):
        n = count(which, BASE_STEPS + args.steps) - count(which, BASE_STEPS)
        per_step[which] = n / args.steps
        print(f"{label:28s} {per_step[which] / 1e3:9.1f} k instructions per 1 ms step")
    print(f"(b)/(a) = {per_step['master'] / per_step['floor']:.2f}; (b) - (a) = "
          f"{(per_step['master'] - per_step['floor']) / 1e3:.1f} k instructions per step")


if __name__ == "__main__":
    main()
