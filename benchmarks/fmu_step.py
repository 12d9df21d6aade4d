"""Cost of one fmi2DoStep (and of the batched get/set around it) for each built FMU, under fmpy.

Usage::

    python benchmarks/fmu_step.py [--steps 5000] [--step 0.001] [--out build/fmus]

Builds the FMUs if they are missing. Each FMU is stepped alone at its default inputs; the times
are medians over blocks of 500 calls, with the in-process core step (same RK4 sub-steps) as the
baseline of the plant and the controller. Not a test: CI does not time anything.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from builders.fmu import COMPONENTS, build
from fmus.core import controller, plant
from fmus.core.integrators import rk4
from fmus.core.params import ControllerParams, PlantParams
from fmus.plant_slave import HOVER_RPM

BLOCK = 500


def blocks(fn, n: int) -> float:
    """Median time of one call [s], from blocks of BLOCK calls."""
    times = []
    for b in range(max(1, n // BLOCK)):
        t0 = time.perf_counter()
        for k in range(BLOCK):
            fn(b * BLOCK + k)
        times.append((time.perf_counter() - t0) / BLOCK)
    return statistics.median(times)


def fmu_costs(path: Path, n: int, h: float) -> dict[str, float]:
    d = extract(str(path))
    md = read_model_description(d)
    f = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="bench")
    f.instantiate()
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.exitInitializationMode()
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    ins = [v.valueReference for v in md.modelVariables if v.causality == "input"]
    start = [float(v.start) for v in md.modelVariables if v.causality == "input"]
    clock = {"k": 0}

    def step(_):
        f.doStep(clock["k"] * h, h)
        clock["k"] += 1

    result = {"doStep": blocks(step, n), "getReal(outputs)": blocks(lambda _: f.getReal(outs), n)}
    if ins:
        result["setReal(inputs)"] = blocks(lambda _: f.setReal(ins, start), n)
    f.terminate()
    f.freeInstance()
    return result


def core_costs(n: int, h: float) -> dict[str, float]:
    """What the slaves' do_step computes, in-process: the held-input RK4 step (and the plant's diagnostics)."""
    pp, cp = PlantParams(), ControllerParams()
    plant_of, law_of = plant.bind(pp), controller.bind(cp)
    u = [HOVER_RPM] * 4
    x = [0.0] * 12
    xc = controller.initial_state()
    uc = [0.0] * 24

    def plant_step(_):
        rk4(plant_of(u), 0.0, x, h)
        plant.outputs(0.0, x, u, pp)

    def controller_step(_):
        rk4(law_of(uc), 0.0, xc, h)

    return {"plant": blocks(plant_step, n), "controller": blocks(controller_step, n)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--step", type=float, default=1e-3)
    parser.add_argument("--out", type=Path, default=Path("build/fmus"))
    args = parser.parse_args()
    paths = {}
    for name in COMPONENTS:
        p = args.out / f"{name}.fmu"
        paths[name] = p if p.exists() else build(name, args.out)
    core = core_costs(args.steps, args.step)
    print(f"communication step {args.step:g} s (one RK4 sub-step), medians over blocks of {BLOCK} calls")
    print(f"{'FMU':<12} {'call':<18} {'median [us]':>12} {'core step [us]':>15} {'ratio':>7}")
    for name, p in paths.items():
        for call, t in fmu_costs(p, args.steps, args.step).items():
            base = core.get(name) if call == "doStep" else None
            extra = f"{base * 1e6:>15.1f} {t / base:>7.2f}" if base else ""
            print(f"{name:<12} {call:<18} {t * 1e6:>12.1f} {extra}")


if __name__ == "__main__":
    main()
