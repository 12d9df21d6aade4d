"""What the FMUs' C launcher costs in a Python host: the mission with and without it, same master.

Usage::

    python benchmarks/launcher_overhead.py [--runs 5] [--stop 10]

Builds the three FMUs twice into temporary folders: as ``quadfmu build`` does (the launcher
forwards every FMI call to pythonfmu's binary) and with pythonfmu's binary alone (what a build
without a C compiler ships). Then flies the mission with the project's master on each, the runs
interleaved, and prints the medians of the stepping loop's wall time and their ratio. Not a test:
CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import warnings
from pathlib import Path
from unittest import mock

from builders import fmu as builder
from builders import native
from cosim import RunOptions, simulate
from cosim.quadrotor import default_system


def _build(folder: Path, launcher: bool) -> dict[str, Path]:
    if launcher:
        return {p.stem: p for p in builder.build_all(None, folder)}

    def none(cache=None, fmi=2, platform=None):
        raise native.NativeBuildError("left out for the comparison")

    with mock.patch.object(builder.native, "compile_launcher", none), \
            mock.patch.object(builder.native, "buildable_platforms", lambda: ()), warnings.catch_warnings():
        warnings.simplefilter("ignore", builder.BuildWarning)
        return {p.stem: p for p in builder.build_all(None, folder)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--stop", type=float, default=10.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        variants = {"launcher": _build(Path(tmp, "launcher"), True),
                    "pythonfmu alone": _build(Path(tmp, "plain"), False)}
        times: dict[str, list[float]] = {name: [] for name in variants}
        for k in range(args.runs):
            for name, fmus in variants.items():
                s = simulate(default_system(fmus), Path(tmp, f"run-{k}-{name}"), RunOptions(stop=args.stop, step=1e-3))
                assert s["status"] == "completed", s["message"]
                times[name].append(s["step_loop_wall_time_s"])
    med = {name: statistics.median(t) for name, t in times.items()}
    steps = round(args.stop / 1e-3)
    for name, m in med.items():
        print(f"{name:>16}: {m:.3f} s for {steps} steps ({1e6 * m / steps:.1f} us per step), runs {times[name]}")
    print(f"ratio launcher / pythonfmu alone: {med['launcher'] / med['pythonfmu alone']:.3f}")


if __name__ == "__main__":
    main()
