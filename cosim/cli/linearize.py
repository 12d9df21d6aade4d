"""``quadfmu linearize``: trim and linearise the plant, the controller, the closed loop, or an FMU.

Reading the operating point, computing the linearisation, printing its poles and margins, and
writing the matrices are one function each.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..errors import CosimError, UsageError
from .common import EXIT_OK

__all__ = ["add", "operating_point", "run"]


def add(sub: argparse._SubParsersAction) -> None:
    lin = sub.add_parser(
        "linearize", help="trim and linearise the plant, the controller or the closed loop (python-control)",
        description="Trims the model at an operating point, linearises it by central differences, prints "
                    "the poles with their natural frequency and damping (and, for the closed loop, the "
                    "margins of each loop) and, with --out, writes A, B, C, D with the signal names as JSON and .npz.")
    lin.add_argument("--what", default="closed-loop", choices=("plant", "controller", "closed-loop"))
    lin.add_argument("--at", default="hover", metavar="hover|forward:SPEED[:HEADING]",
                     help="operating point: hover, or (plant only) straight level flight [m/s, rad]")
    lin.add_argument("--fmu", type=Path, default=None,
                     help="linearise this FMU through its interface (der_<state> outputs and <state>_start "
                          "parameters, or impulse responses with rollback and ERA) at its start values")
    lin.add_argument("--out", type=Path, default=None, help="FILE.json to write (and FILE.npz beside it)")
    lin.set_defaults(func=run, paths={"fmu": ("in", "--fmu"), "out": ("file", "--out")})


def operating_point(at: str, what: str) -> tuple[float, float]:
    """``--at``: ``hover``, or ``forward:SPEED[:HEADING]`` (plant only), as ``(speed [m/s], heading [rad])``."""
    parts = at.split(":")
    if parts[0] == "hover" and len(parts) == 1:
        return 0.0, 0.0
    if parts[0] == "forward" and len(parts) in (2, 3):
        try:
            speed, heading = float(parts[1]), float(parts[2]) if len(parts) == 3 else 0.0
        except ValueError:
            raise UsageError(f"--at {at!r}: SPEED and HEADING must be numbers") from None
        if what != "plant":
            raise UsageError(f"--at {at!r}: steady forward flight is an operating point of the plant only")
        return speed, heading
    raise UsageError(f"--at {at!r}: expected hover or forward:SPEED[:HEADING]")


def _of_model(what: str, speed: float, heading: float) -> tuple[Any, Any, str]:
    """The linearisation of one of the project's models at a trim: ``(system, point, description)``."""
    import numpy as np

    from ..quadrotor import linear

    if what == "plant":
        op, model = linear.trim_plant(speed=speed, heading=heading), linear.plant_system()
    elif what == "controller":
        cl = linear.trim_closed_loop()
        op = linear.OperatingPoint(cl.states[linear.NX:], np.concatenate([cl.states[:linear.NX], cl.inputs]),
                                   cl.residual)
        model = linear.controller_system()
    else:
        op, model = linear.trim_closed_loop(), linear.closed_loop_system()
    lin = linear.linearize(model, op)
    return lin, op, (f"{lin.nstates} states, {lin.ninputs} inputs, {lin.noutputs} outputs; "
                     f"trim residual {op.residual:.3g}")


def _of_fmu(path: Path) -> tuple[Any, Any, str]:
    """The linearisation of an FMU through its interface, at its start values."""
    import numpy as np

    from ..analysis.fmu_linear import identify_fmu, interface_states, linearize_fmu
    from ..fmi import open_fmu
    from ..quadrotor import linear

    try:
        comp = open_fmu("fmu", path)
        if interface_states(comp):
            lin = linearize_fmu(path)
            note = f"{path}: linearised through its der_<state> outputs ({lin.nstates} states) at its start values"
        elif comp.md.coSimulation.canGetAndSetFMUstate:
            ident = identify_fmu(path)
            lin = ident.system
            note = (f"{path}: identified from impulse responses with rollback (ERA, order {lin.nstates}); "
                    f"fit error {ident.fit_error:.3g}")
        else:
            raise UsageError(f"--fmu {path}: the FMU exposes no states and cannot save its state; "
                             "it cannot be linearised through its interface")
    except UsageError:
        raise
    except (CosimError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    return lin, linear.OperatingPoint(np.zeros(0), np.zeros(0), 0.0), note


def _print(lin: Any, poles: list, ranks: dict, margins: dict) -> None:
    def modes(ms: list) -> str:
        return ", ".join(f"{re:.4g}{im:+.4g}j" for re, im in ms)

    print("controllable: " + ("yes" if ranks["controllable"] else f"no, modes {modes(ranks['uncontrollable_modes'])}")
          + "; observable: " + ("yes" if ranks["observable"] else f"no, modes {modes(ranks['unobservable_modes'])}"))
    print(f"{'pole':>28} {'wn [rad/s]':>12} {'damping':>9}")
    for p, wn, zeta in poles:
        print(f"{p.real:>13.6g} {p.imag:+13.6g}j {wn:>12.6g} {zeta:>9.4f}")
    if margins:
        print(f"{'loop':<5} {'channel':<8} {'phase margin':>13} {'at [rad/s]':>11}  gain margins (factor at rad/s)")
        for axis, m in margins.items():
            gms = ", ".join(f"{g:.3g} at {w:.3g}" for g, w in m["gain_margins"]) or "none"
            print(f"{axis:<5} {m['channel']:<8} {m['phase_margin_deg']:>11.2f} deg {m['gain_crossover_rad_s']:>11.3g}"
                  f"  {gms}")


def run(args: argparse.Namespace) -> int:
    from ..quadrotor import linear

    speed, heading = operating_point(args.at, args.what)
    if args.fmu is not None:
        lin, op, note = _of_fmu(args.fmu)
        print(note)
    else:
        lin, op, note = _of_model(args.what, speed, heading)
        print(f"{args.what} at {args.at}: {note}")
    ranks = linear.structure(lin)
    poles = linear.poles_table(lin)
    margins = {}
    if args.what == "closed-loop" and args.fmu is None:
        margins = {axis: {k: v for k, v in m.items() if k != "loop"} for axis, m in linear.loop_margins().items()}
    _print(lin, poles, ranks, margins)
    if args.out is not None:
        written = linear.save(args.out, lin, op, poles, ranks, margins, what=args.what, at=args.at)
        print(f"written: {' and '.join(map(str, written))}")
    return EXIT_OK
