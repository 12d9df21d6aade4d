"""Four ways of running the same 70 s mission with the same models and step, timed in one session.

Usage::

    python benchmarks/cosim_speed.py [--runs 5] [--step 0.001] [--coarse-step 0.01] [--stop 70] [--scaling]
                                     [--fmu-dir DIR]

(a) the floor: the core models stepped in-process, Gauss-Seidel with the same step, the same
    RK4 sub-steps and the same input hold as the FMUs, no FMI;
(b) this project's master with the built FMUs (Gauss-Seidel, recording every 10 ms, metrics and
    the divergence guard every step);
(c) a naive master as fmpy's examples write it: one getReal/setReal call per variable per step;
(d) the libcosim engine (libcosimpy) running the exported SSP (fixed-step, its own algorithm).

Every time is that of the stepping loop alone (instantiation and initialisation excluded).
Medians of ``--runs`` interleaved repetitions and the ratios between them, at ``--step`` for all
four and at ``--coarse-step`` for (a) and (b); ``--scaling`` adds (b) at 35, 70 and 140 s and at 2,
1 and 0.5 ms. Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cosim import RunOptions, simulate, write_ssp
from cosim.quadrotor import default_fmus, default_system, quadrotor_system
from fmus.core import controller, plant
from fmus.core.integrators import rk4
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission
from fmus.slave import ComponentSlave

HOST = Path(__file__).resolve().parents[1] / "tests" / "hosts" / "libcosim_ssp.py"


def floor(stop: float, h: float, max_step: float = 1e-3) -> float:
    """(a): the FMUs' arithmetic without FMI: the same core calls the slaves make, in the same order.

    Gauss-Seidel like the master; each communication step ``h`` is split into the same RK4
    sub-steps (of at most ``max_step``, the FMUs' default) with the inputs held. As in the slaves,
    the parameters are bound once (``bind``), the inputs once per step.
    """
    pp, cp, m = PlantParams(), ControllerParams(), Mission()
    plant_of, law_of, pc = plant.bind(pp), controller.bind(cp), plant.constants(pp)
    still = [0.0, 0.0, 0.0]  # the wind component's outputs in still air
    x, xc = [0.0] * 12, controller.initial_state()
    omega = list(law_of(x + list(m.reference(0.0)))(0.0, xc, True)[1][:4])
    n = round(stop / h)
    sub = ComponentSlave.substeps(h, max_step)[0]
    start = time.perf_counter()
    for k in range(n):
        t = k * h
        ref = list(m.reference(t + h))  # trajectory
        u = omega + still
        x = rk4(plant_of(u), t, x, h, sub)  # plant: state, then its diagnostics
        plant.diagnostics(pc, x, *u)
        law = law_of(x + ref)  # controller: state, then its outputs
        xc = rk4(law, t, xc, h, sub)
        omega = list(law(t + h, xc, True)[1][:4])
    return time.perf_counter() - start


def naive(fmus: dict[str, Path], stop: float, h: float) -> float:
    """(c): fmpy's FMU2Slave with one getReal/setReal call per variable and step."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from cosim.quadrotor import default_system as system_of

    slaves, vrs, dirs = {}, {}, []
    for name, path in fmus.items():
        d = extract(str(path))
        dirs.append(d)
        md = read_model_description(d)
        vrs[name] = {v.name: v.valueReference for v in md.modelVariables}
        s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=name)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves[name] = s
    conns = [(c.src, vrs[c.src][c.src_var], c.dst, vrs[c.dst][c.dst_var]) for c in system_of(fmus).connections]
    order = ("trajectory", "plant", "controller")
    n = round(stop / h)
    start = time.perf_counter()
    for k in range(n):
        t = k * h
        for name in order:
            for src, svr, dst, dvr in conns:
                if dst == name:
                    slaves[dst].setReal([dvr], slaves[src].getReal([svr]))
            slaves[name].doStep(currentCommunicationPoint=t, communicationStepSize=h)
    elapsed = time.perf_counter() - start
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return elapsed


def master(fmus: dict[str, Path], stop: float, h: float, out: Path) -> float:
    """(b): this project's master; the stepping loop alone, as for (c) and (d)."""
    return simulate(default_system(fmus), out, RunOptions(stop=stop, step=h))["step_loop_wall_time_s"]


def libcosim(ssp: Path, stop: float, h: float) -> float:
    """(d): libcosim running the exported SSP, in its own process; wall time of the run alone."""
    code = ("import sys, time\nfrom libcosimpy.CosimExecution import CosimExecution\n"
            "from libcosimpy.CosimLogging import CosimLogLevel, log_output_level\n"
            "log_output_level(CosimLogLevel.WARNING)\n"
            f"ex = CosimExecution.from_ssp_file(ssp_path={str(ssp)!r}, step_size={round(h * 1e9)})\n"
            f"t = time.perf_counter(); ok = ex.simulate_until(target_time={round(stop * 1e9)})\n"
            "print(time.perf_counter() - t, ok)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=3600)
    words = proc.stdout.split()
    if proc.returncode != 0 or len(words) != 2 or words[1] != "True":
        raise RuntimeError(f"(d) libcosim on {ssp} failed (exit {proc.returncode}): "
                           f"{(proc.stderr or proc.stdout).strip()[-500:]}")
    return float(words[0])


def _table(title: str, times: dict[str, list[float]], stop: float) -> dict[str, float]:
    labels = {"a": "(a) core models in-process", "b": "(b) this master + FMUs", "c": "(c) naive fmpy master",
              "d": "(d) libcosim on the SSP"}
    med = {k: statistics.median(v) for k, v in times.items()}
    print(title)
    print(f"{'run':<30} {'median [s]':>10} {'min [s]':>8} {'x real time':>12}")
    for k, v in times.items():
        print(f"{labels[k]:<30} {med[k]:>10.2f} {min(v):>8.2f} {stop / med[k]:>12.1f}")
    return med


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--coarse-step", type=float, default=1e-2, help="second step for (a) and (b) [s]")
    parser.add_argument("--stop", type=float, default=70.0)
    parser.add_argument("--scaling", action="store_true")
    parser.add_argument("--fmu-dir", type=Path, default=None)
    args = parser.parse_args()
    fmus = default_fmus(args.fmu_dir)
    times: dict[str, list[float]] = {"a": [], "b": [], "c": [], "d": []}
    if importlib.util.find_spec("libcosimpy") is None:
        print("(d) left out: libcosimpy is not installed (pip install -e \".[bench]\")")
        del times["d"]
    coarse: dict[str, list[float]] = {"a": [], "b": []}
    with tempfile.TemporaryDirectory() as tmp:
        ssp = write_ssp(quadrotor_system(fmus), Path(tmp) / "q.ssp")
        for _ in range(args.runs):
            times["a"].append(floor(args.stop, args.step))
            times["b"].append(master(fmus, args.stop, args.step, Path(tmp) / "b"))
            times["c"].append(naive(fmus, args.stop, args.step))
            if "d" in times:
                times["d"].append(libcosim(ssp, args.stop, args.step))
            coarse["a"].append(floor(args.stop, args.coarse_step))
            coarse["b"].append(master(fmus, args.stop, args.coarse_step, Path(tmp) / "b"))
        med = _table(f"{args.stop:g} s mission at {args.step * 1e3:g} ms, medians of {args.runs} interleaved runs",
                     times, args.stop)
        print(f"(b)/(a) = {med['b'] / med['a']:.2f}   (c)/(b) = {med['c'] / med['b']:.2f}   "
              + (f"(b)/(d) = {med['b'] / med['d']:.2f}" if "d" in med else ""))
        cmed = _table(f"at {args.coarse_step * 1e3:g} ms (the FMUs take RK4 sub-steps of 1 ms, and so does (a))",
                      coarse, args.stop)
        print(f"(b)/(a) = {cmed['b'] / cmed['a']:.2f}")
        if args.scaling:
            rows = []
            for stop in (35.0, 70.0, 140.0):
                rows.append(("length", stop, args.step, master(fmus, stop, args.step, Path(tmp) / "s")))
            for h in (2e-3, 1e-3, 5e-4):
                rows.append(("step", args.stop, h, master(fmus, args.stop, h, Path(tmp) / "s")))
            for kind, stop, h, wall in rows:
                print(f"scaling by {kind}: {stop:g} s at {h * 1e3:g} ms: {wall:.2f} s, "
                      f"{wall / (stop / h) * 1e6:.1f} us per step")
        print(json.dumps({"fine": times, "coarse": coarse}))


if __name__ == "__main__":
    main()
