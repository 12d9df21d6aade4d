"""Error-controlled communication steps against fixed steps: accuracy and wall time, on two systems.

Usage::

    python benchmarks/step_control.py [--stop 70] [--fmu-dir DIR] [--skip-mission]

1. The paper's mission (Gauss-Seidel): fixed steps of 1, 2, 5 and 10 ms, and tolerances from 1e-5
   to 1e-7 (steps between 0.1 and 10 ms); the largest distance of the position from the
   continuous-time reference (the monolithic closed loop under DOP853, rtol 1e-10).
2. A stiff two-mass oscillator split into two C FMUs (examples/c_fmus/mass: 1 kg each, 10 N/m to
   the walls, a 1000 N/m coupling with 1 N s/m of damping; 2 s from A at 1 m): fixed steps of 1, 0.1
   and 0.01 ms, and tolerances from 1e-4 to 1e-8 (steps from 0.01 ms); the largest error of the two
   positions against the exact solution (matrix exponential).

Times are of the stepping loop. Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from builders.c_fmu import build_c_fmu
from cosim import RunOptions, read_csv, simulate
from cosim.quadrotor import MISSION, default_fmus, default_system, run_reference
from cosim.system import Component, Connection, System
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission


def columns(path: Path, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    header, data = read_csv(path)
    return data[:, 0], data[:, [header.index(n) for n in names]]


def row(label: str, s: dict, err: float, unit: str, scale: float) -> str:
    c = s.get("step_control") or {}
    steps = f"{c['steps_taken']} ({c['steps_rejected']} rejected)" if c else str(s["steps"])
    span = (f"{1e3 * c['smallest_step']:.3g} to {1e3 * c['largest_step']:.3g}" if c else f"{1e3 * s['step']:g}")
    return (f"| {label} | {s['status']} | {scale * err:.3g} {unit} | {steps} | {span} | "
            f"{s['step_loop_wall_time_s']:.2f} |")


def mission(fmus: dict, stop: float, tmp: Path) -> None:
    loop = ClosedLoop(PlantParams(), ControllerParams(), Mission())
    run_reference(loop, tmp / "dop", method="DOP853", step=1e-3, stop=stop, output_interval=0.01)
    t_ref, ref = columns(tmp / "dop" / "results.csv", ["plant.x", "plant.y", "plant.z"])
    print(f"\nThe mission, {stop:g} s, against DOP853\n")
    print("| steps | status | largest distance from DOP853 | steps taken | step [ms] | loop [s] |")
    print("|---|---|---|---|---|---|")
    cases = [(f"fixed {1e3 * h:g} ms", {"step": h}) for h in (1e-3, 2e-3, 5e-3, 1e-2)]
    cases += [(f"tolerance {tol:g}", {"step": 1e-3, "tolerance": tol, "min_step": 1e-4, "max_step": 1e-2})
              for tol in (1e-5, 1e-6, 1e-7)]
    for label, opts in cases:
        out = tmp / label.replace(" ", "_")
        s = simulate(default_system(fmus), out, RunOptions(stop=stop, output_interval=0.01, observers=(MISSION,),
                                                           **opts))
        t, pos = columns(out / "results.csv", ["plant.x", "plant.y", "plant.z"])
        assert np.allclose(t, t_ref[: len(t)]), label  # rows on the same grid
        err = float(np.max(np.linalg.norm(pos - ref[: len(pos)], axis=1)))
        print(row(label, s, err, "mm", 1e3), flush=True)


def two_masses(tmp: Path) -> None:
    ka = kb = 10.0
    kc, dc = 1000.0, 1.0
    fmu = build_c_fmu("mass", tmp)
    comps = {"A": Component("A", fmu, {"k": ka, "x0": 1.0}), "B": Component("B", fmu, {"k": kb, "kc": kc, "dc": dc})}
    conns = [Connection("A", "x", "B", "x_in"), Connection("A", "v", "B", "v_in"),
             Connection("B", "F_out", "A", "F_ext")]
    system = System("two masses", comps, conns, 0.0, 2.0, 1e-3)
    m = np.array([[0, 1, 0, 0], [-(ka + kc), -dc, kc, dc], [0, 0, 0, 1], [kc, dc, -(kb + kc), -dc]], dtype=float)
    print("\nThe two-mass oscillator split in two, 2 s, against the exact solution\n")
    print("| steps | status | largest error | steps taken | step [ms] | loop [s] |")
    print("|---|---|---|---|---|---|")
    cases = [(f"fixed {1e3 * h:g} ms", {"step": h}) for h in (1e-3, 1e-4, 1e-5)]
    cases += [(f"tolerance {tol:g}", {"step": 1e-3, "tolerance": tol, "min_step": 1e-5}) for tol in (1e-4, 1e-6, 1e-8)]
    for label, opts in cases:
        out = tmp / ("masses-" + label.replace(" ", "_"))
        s = simulate(system, out, RunOptions(output_interval=0.01, **opts))
        t, pos = columns(out / "results.csv", ["A.x", "B.x"])
        exact = np.array([(expm(m * ti) @ [1.0, 0.0, 0.0, 0.0])[[0, 2]] for ti in t])
        print(row(label, s, float(np.max(np.abs(pos - exact))), "mm", 1e3), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stop", type=float, default=70.0)
    parser.add_argument("--fmu-dir", type=Path, default=None)
    parser.add_argument("--skip-mission", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        two_masses(Path(tmp))
        if not args.skip_mission:
            mission(default_fmus(args.fmu_dir), args.stop, Path(tmp))


if __name__ == "__main__":
    main()
