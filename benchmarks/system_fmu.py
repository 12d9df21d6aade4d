"""The loop as one FMU against the master: the paper's mission in fmusim and in fmpy, and with quadfmu simulate.

Usage::

    python benchmarks/system_fmu.py [--runs 3] [--stop 70] [--step 0.001]

Builds the system FMU of the default mission (``quadfmu build --system``), then, interleaved, flies
the mission ``--runs`` times each way:

* ``fmusim``: the system FMU in fmusim, a new process with a clean environment, results every 10 ms;
* ``fmpy``: the system FMU in ``fmpy.simulate_fmu``, in this process;
* ``master``: ``cosim.simulate`` on the same system and step, results every 10 ms, no plots.

Prints the median wall time of each and the ratios to the master's. Not a test: CI does not time
anything.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from fmpy import simulate_fmu

from cosim import RunOptions, simulate
from cosim.hosts import find_fmusim, run_fmusim
from cosim.quadrotor import default_fmus
from cosim.quadrotor.system import quadrotor_system
from cosim.system.container import build_system_fmu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--stop", type=float, default=70.0)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--fmusim", type=Path, default=Path(__file__).resolve().parents[2] / "shared" / "tools"
                        / "fmusim" / "fmusim")
    args = parser.parse_args()
    system = quadrotor_system(default_fmus(report=lambda line: None))
    tmp = Path(tempfile.mkdtemp(prefix="quadfmu-system-bench-"))
    t0 = time.perf_counter()
    fmu = build_system_fmu(system, tmp / "quadrotor.fmu", step=args.step)
    print(f"built {fmu} in {time.perf_counter() - t0:.2f} s ({fmu.stat().st_size / 1e6:.2f} MB)")
    fmusim = find_fmusim(args.fmusim) if args.fmusim.is_file() else find_fmusim()
    times: dict[str, list[float]] = {"fmusim": [], "fmpy": [], "master": []}
    for k in range(args.runs):
        if fmusim:
            t0 = time.perf_counter()
            run = run_fmusim(fmusim, fmu, args.stop, 0.01, timeout=3600)
            times["fmusim"].append(time.perf_counter() - t0)
            assert run.returncode == 0, run.log[-2000:]
        t0 = time.perf_counter()
        simulate_fmu(str(fmu), stop_time=args.stop, output_interval=0.01, output=["plant.x", "plant.y", "plant.z"])
        times["fmpy"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        summary = simulate(system, tmp / f"master{k}", RunOptions(stop=args.stop, step=args.step))
        times["master"].append(time.perf_counter() - t0)
        assert summary["status"] == "completed", summary["message"]
    base = statistics.median(times["master"])
    print(f"the mission's {args.stop:g} s at {args.step:g} s, median of {args.runs} runs (wall time):")
    for name, values in times.items():
        if values:
            m = statistics.median(values)
            print(f"  {name:<7} {m:7.2f} s   {m / base:5.2f} x the master   ({args.stop / m:5.2f} x real time)")


if __name__ == "__main__":
    main()
