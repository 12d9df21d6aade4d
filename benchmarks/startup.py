"""The commands' start-up: whole commands of small work, start to exit, against ``simulate`` in the same run.

Usage::

    python benchmarks/startup.py [--repeat 9] [--tree DIR]...

Each ``--tree`` is a checkout of this project (default: this one); give two, for example a clone of an
older commit and this one, to compare them in one session: the commands run interleaved, tree after
tree. The project's FMUs are taken from the cache (built first if missing, outside the timing), and
every command that needs them gets the same folder (``--fmu-dir``). Measured, as medians:

* ``quadfmu simulate --stop 1 --no-plots`` (the baseline: a 1 s mission through the FMUs);
* ``quadfmu sweep`` of one 1 s run on the FMU route, without plots (``--no-plots``, where the tree has
  it) and with them;
* ``quadfmu sweep --engine batch`` of one 1 s vehicle with the compile cache warm, without plots;
* ``quadfmu params plant`` and ``quadfmu build plant`` (the latter builds an FMU: pythonfmu's export).

A command a tree does not have is shown as ``-``. Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cosim.quadrotor import default_fmus

SAMPLE = ["--sample", "plant.m=uniform:0.6:1.0", "--runs", "1", "--stop", "1", "--quiet"]


def commands(fmu_dir: Path, out: Path) -> dict[str, list[str]]:
    """The commands measured, by label; ``out`` is a scratch folder."""
    fmus = ["--fmu-dir", str(fmu_dir)]
    return {
        "simulate --stop 1 --no-plots": ["simulate", "--stop", "1", "--no-plots", "--quiet", *fmus,
                                         "--out", str(out / "simulate")],
        "sweep, 1 run of 1 s, --no-plots": ["sweep", *SAMPLE, "--no-plots", *fmus, "--out", str(out / "sweep")],
        "sweep, 1 run of 1 s, with plots": ["sweep", *SAMPLE, *fmus, "--out", str(out / "sweep-plots")],
        "sweep --engine batch, warm, --no-plots": ["sweep", "--engine", "batch", *SAMPLE, "--no-plots", *fmus,
                                                   "--out", str(out / "batch")],
        "params plant": ["params", "plant"],
        "build plant": ["build", "plant", "--out", str(out / "build")],
    }


def wall(tree: Path, args: list[str]) -> float | None:
    """Wall time [s] of ``quadfmu ARGS`` run from ``tree``, or None if the command fails there."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    begun = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "cosim", *args], cwd=tree, env=env, capture_output=True, text=True)
    took = time.perf_counter() - begun
    return took if proc.returncode == 0 else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9)
    ap.add_argument("--tree", type=Path, action="append", default=[])
    args = ap.parse_args()
    trees = [t.resolve() for t in args.tree] or [Path(__file__).resolve().parents[1]]
    fmu_dir = default_fmus(None, report=lambda m: None)["plant"].parent
    with tempfile.TemporaryDirectory() as tmp:
        times: dict[tuple[Path, str], list[float | None]] = {}
        for tree in trees:  # warm: the batch engine's compile cache, the trees' bytecode
            for cmd in commands(fmu_dir, Path(tmp) / "warm").values():
                wall(tree, cmd)
        for rep in range(args.repeat):
            for label in commands(fmu_dir, Path(tmp)):
                for k, tree in enumerate(trees):
                    cmd = commands(fmu_dir, Path(tmp) / f"{k}-{rep}")[label]
                    times.setdefault((tree, label), []).append(wall(tree, cmd))
            print(f"round {rep + 1} of {args.repeat}", file=sys.stderr, flush=True)
    labels = list(commands(fmu_dir, Path(".")))
    print(f"\nmedians of {args.repeat}, start to exit [s]; in brackets the difference from simulate in the same tree\n")
    print("| command | " + " | ".join(str(t) for t in trees) + " |")
    print("|---|" + "---|" * len(trees))
    for label in labels:
        cells = []
        for tree in trees:
            got = times[(tree, label)]
            if any(v is None for v in got):
                cells.append("-")
                continue
            median = statistics.median(got)
            base = statistics.median(times[(tree, labels[0])])
            cells.append(f"{median:.2f}" + ("" if label == labels[0] else f" ({median - base:+.2f})"))
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
