"""Where the time of a co-simulation goes: a profile of this project's master with the built FMUs.

Usage::

    python benchmarks/profile_master.py [--stop 10] [--step 0.001] [--fmu-dir DIR] [--cprofile]

Runs the paper's mission under pyinstrument (``pip install -e ".[bench]"``) and prints its call
tree, FMU code included (pythonfmu runs it in this interpreter); ``--cprofile`` (or pyinstrument
missing) prints the standard library's profile sorted by own time instead. A profiler slows
small calls down more than large ones, so read the shares, not the absolute times; the timings
of record are those of ``cosim_speed.py``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import tempfile
from pathlib import Path

from cosim import RunOptions, simulate
from cosim.quadrotor import default_fmus, default_system


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--fmu-dir", type=Path, default=None)
    parser.add_argument("--cprofile", action="store_true", help="use cProfile even if pyinstrument is installed")
    args = parser.parse_args()
    system = default_system(default_fmus(args.fmu_dir))
    options = RunOptions(stop=args.stop, step=args.step)
    try:
        if args.cprofile:
            raise ImportError
        from pyinstrument import Profiler
    except ImportError:
        Profiler = None
    with tempfile.TemporaryDirectory() as tmp:
        if Profiler is not None:
            profiler = Profiler(interval=0.0002)
            profiler.start()
            summary = simulate(system, Path(tmp), options)
            profiler.stop()
            print(profiler.output_text(unicode=False, color=False))
        else:
            profile = cProfile.Profile()
            summary = profile.runcall(simulate, system, Path(tmp), options)
            out = io.StringIO()
            pstats.Stats(profile, stream=out).sort_stats("tottime").print_stats(30)
            print(out.getvalue())
    print(f"status {summary['status']}; stepping loop {summary['step_loop_wall_time_s']:.2f} s under the profiler")


if __name__ == "__main__":
    main()
