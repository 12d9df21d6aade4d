"""Start-up time of each FMU: one step in fmusim (a host that is not Python) and one instance in fmpy.

Usage::

    python benchmarks/fmu_startup.py [--runs 11] [--fmus DIR]... [--fmusim PATH]

Each ``--fmus`` folder holds plant.fmu, controller.fmu and trajectory.fmu (default: the three FMUs
built from this checkout into a temporary folder). Give two folders, for example FMUs built before
and after a change, to compare them in the same run: the runs are interleaved. For each FMU it
prints the median wall time of

* fmusim, a new process with a clean environment: load, start Python, import the slave, one
  10 ms step, exit (``fmusim``);
* fmpy in a new Python process: ``python -c 'import fmpy'`` alone (``python``), and the same
  process instantiating, initialising and stepping the FMU once (``fmpy``); the difference is
  the FMU's own start-up there.

Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cosim.hosts import clean_environment, find_fmusim

NAMES = ("plant", "controller", "trajectory", "wind")
FMPY_ONE_STEP = """
import sys
from fmpy import simulate_fmu
simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=0.01)
"""


def _wall(args: list[str], env: dict[str, str] | None = None) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)
    elapsed = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(args[:3])}...: exit {proc.returncode}: {(proc.stdout + proc.stderr)[-500:]}")
    return elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=11)
    parser.add_argument("--fmus", type=Path, action="append", help="a folder with the three FMUs (repeatable)")
    parser.add_argument("--fmusim", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "tools"
                        / "fmusim" / "fmusim")
    args = parser.parse_args()
    folders = args.fmus
    if not folders:
        from builders.fmu import build_all

        folders = [Path(tempfile.mkdtemp(prefix="quadfmu-startup-"))]
        build_all(None, folders[0])
    fmusim = find_fmusim(args.fmusim) if args.fmusim.is_file() else find_fmusim()
    out = Path(tempfile.mkdtemp(prefix="quadfmu-startup-out-")) / "out.csv"
    times: dict[tuple[str, str, str], list[float]] = {}
    for _ in range(args.runs):
        times.setdefault(("", "python", ""), []).append(_wall([sys.executable, "-c", "import fmpy"]))
        for folder in folders:
            for name in NAMES:
                fmu = str(folder / f"{name}.fmu")
                if fmusim:
                    times.setdefault((str(folder), "fmusim", name), []).append(_wall(
                        [str(fmusim), "--interface-type", "cs", "--stop-time", "0.01", "--output-interval", "0.01",
                         "--output-file", str(out), fmu], clean_environment()))
                times.setdefault((str(folder), "fmpy", name), []).append(_wall([sys.executable, "-c", FMPY_ONE_STEP,
                                                                               fmu]))
    base = statistics.median(times[("", "python", "")])
    print(f"median of {args.runs} runs; `python -c 'import fmpy'` alone: {base * 1e3:.0f} ms")
    print(f"{'folder':<40} {'FMU':<11} {'fmusim ms':>10} {'fmpy ms':>9} {'fmpy - python ms':>17}")
    for folder in folders:
        for name in NAMES:
            sim = times.get((str(folder), "fmusim", name))
            fp = statistics.median(times[(str(folder), "fmpy", name)])
            sim_text = f"{statistics.median(sim) * 1e3:10.0f}" if sim else f"{'-':>10}"
            print(f"{str(folder)[-40:]:<40} {name:<11} {sim_text} {fp * 1e3:9.0f} {(fp - base) * 1e3:17.0f}")


if __name__ == "__main__":
    main()
