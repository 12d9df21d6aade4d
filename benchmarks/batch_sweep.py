"""The batch engine against the FMU route: vehicles in real time, memory per vehicle, compile time.

Usage::

    python benchmarks/batch_sweep.py [--stop 20] [--sizes 1,1000,4000,16000] [--repeat 3] [--fmu-runs 8]
                                     [--no-compile]

Measures, in this order and in one session (the machine is shared: compare within a session):

1. the compilation: a one-vehicle ``quadfmu sweep --engine batch`` with an empty cache (a fresh
   ``QUADFMU_CACHE``) against the same command again, with the cache it filled;
2. for each size, ``quadfmu sweep --engine batch`` of that many vehicles over ``--stop`` seconds at
   1 ms, the whole command (start to exit) with the cache warm, and its peak memory; the 4,000
   vehicles ``--repeat`` times, interleaved with the FMU route's stepping loop (the median is quoted);
3. the FMU route: the stepping loop of one ``--stop`` mission in a loaded session (its runs' own
   cost, without start-up), and ``quadfmu sweep`` of ``--fmu-runs`` runs on the machine's cores;
4. vehicles in real time (vehicles x simulated seconds / wall seconds) and the ratios.

Not a test: CI does not time anything.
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sweep_scaling import loop_time

from cosim.quadrotor import default_fmus


def sweep(n: int, stop: float, out: Path, engine: str = "batch", env: dict | None = None) -> tuple[float, float]:
    """Wall time [s] and peak memory [MB] of one ``quadfmu sweep`` of ``n`` runs, start to exit."""
    cmd = ["/usr/bin/time", "-f", "%M", sys.executable, "-m", "cosim", "sweep", "--engine", engine,
           "--sample", "plant.m=uniform:0.6:1.0", "--sample", "plant.A1c=uniform:0:3", "--runs", str(n),
           "--stop", repr(stop), "--quiet", "--out", str(out)]
    started = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - started
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    return wall, int(proc.stderr.strip().splitlines()[-1]) / 1024.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--stop", type=float, default=20.0)
    ap.add_argument("--sizes", default="1,1000,4000,16000")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fmu-runs", type=int, default=8)
    ap.add_argument("--no-compile", dest="compile", action="store_false",
                    help="skip the compilation's measurement (an empty cache compiles for about 15 s)")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    fmus = default_fmus(None, report=lambda m: None)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if args.compile:
            fresh = dict(os.environ, QUADFMU_CACHE=str(tmp / "cache"))
            cold, _ = sweep(1, 0.01, tmp / "cold", env=fresh)
            warm, _ = sweep(1, 0.01, tmp / "warm", env=fresh)  # the cache the cold run filled
        sweep(1, 0.01, tmp / "fill")  # the user's cache, which the sizes below use, filled if empty
        if args.compile:
            print(f"compilation: {cold:.1f} s for a one-vehicle sweep with an empty cache, {warm:.1f} s warm: "
                  f"{cold - warm:.1f} s to compile")
        results, loops = {}, []
        for n in sizes:
            times, memory = [], 0.0
            for _ in range(args.repeat if n == 4000 else 1):
                wall, mb = sweep(n, args.stop, tmp / f"b{n}")
                times.append(wall)
                memory = max(memory, mb)
                if n == 4000:
                    loops.append(loop_time(fmus, args.stop, 1))
            results[n] = (statistics.median(times), memory)
            each = f" (each: {', '.join(f'{n * args.stop / w:.0f}' for w in times)})" if len(times) > 1 else ""
            print(f"{n:6d} vehicles: {results[n][0]:7.1f} s, {n * args.stop / results[n][0]:6.0f} vehicles in real "
                  f"time{each}, peak {memory:6.0f} MB", flush=True)
        loop = statistics.median(loops) if loops else loop_time(fmus, args.stop, args.repeat)
        fmu_wall, _ = sweep(args.fmu_runs, args.stop, tmp / "fmu", engine="fmu")
    fmu_loop_rt = args.stop / loop
    fmu_sweep_rt = args.fmu_runs * args.stop / fmu_wall
    print(f"\nFMU route: one stepping loop of {args.stop:g} s in {loop:.2f} s ({fmu_loop_rt:.1f} vehicles in real "
          f"time); quadfmu sweep of {args.fmu_runs} runs on {os.cpu_count()} cores in {fmu_wall:.1f} s "
          f"({fmu_sweep_rt:.1f} vehicles in real time)")
    print("\n| vehicles | wall [s] | vehicles in real time | vs one FMU stepping loop | vs the FMU sweep | peak [MB] |")
    print("|---|---|---|---|---|---|")
    for n, (wall, mb) in results.items():
        rt = n * args.stop / wall
        print(f"| {n} | {wall:.1f} | {rt:.0f} | {rt / fmu_loop_rt:.0f} | {rt / fmu_sweep_rt:.0f} | {mb:.0f} |")
    if len(results) >= 2:
        (n0, (_, m0)), (n1, (_, m1)) = min(results.items()), max(results.items())
        print(f"\nmemory per vehicle: {(m1 - m0) * 1024 / (n1 - n0):.2f} kB ({n0} to {n1} vehicles)")


if __name__ == "__main__":
    main()
