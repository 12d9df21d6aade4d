"""The models as python-control systems: trim, linearisation, poles and loop margins.

The plant and the controller are ``control.NonlinearIOSystem`` objects on the very core
functions the FMUs call (``f(t, x, u, params)``), with the signal names of the core layouts; the
closed loop is their interconnection, wired from the connections of the default SSP system, its
inputs the 12 reference signals. Linearisation uses central differences with a step scaled to
each variable (python-control's own ``linearize`` takes one-sided differences with an absolute
step) and returns ``control.StateSpace`` objects that keep the signal names.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import control as ct
import numpy as np

from fmus.core import controller, plant
from fmus.core.layout import CONTROLLER_OUTPUTS, CONTROLLER_STATE, PLANT_INPUTS, PLANT_STATE, REFERENCE, WIND
from fmus.core.mixer import speeds_sq_from_controls
from fmus.core.params import ControllerParams, PlantParams

from ..analysis.jacobians import jacobians
from .system import COMPONENTS, default_system

NX = len(PLANT_STATE)  # plant states; the closed loop's state is the plant's, then the controller's

__all__ = ["LOOPS", "OperatingPoint", "closed_loop_system", "controller_system", "jacobians", "linearize",
           "loop_margins", "plant_system", "poles_table", "save", "structure", "trim_closed_loop", "trim_plant"]

LOOPS = {"z": "U1", "y": "U2", "x": "U3", "psi": "U4"}
"""Each tracked axis and the control channel that closes it (roll moves y, pitch moves x)."""


def _parameters(p: Any, component: str) -> tuple[dict[str, Any], Callable[[dict | None], Any]]:
    """The fields of the parameter dataclass ``p`` as python-control's ``params`` of a system, named
    ``component.field`` (``plant.m``, ``controller.c1``: an interconnection merges its systems' params, and
    the controller's model of the vehicle may differ from the plant), and ``resolve(params)``: the
    parameters a call of the system's functions is given (``p`` itself unless one of its values differs,
    then a validated copy with those values, kept for the next call)."""
    prefix = f"{component}."
    values = {prefix + f.name: getattr(p, f.name) for f in dataclasses.fields(p)}
    last: list[Any] = [values, p]

    def resolve(params: dict | None) -> Any:
        if not params:
            return p
        own = {k: v for k, v in params.items() if k.startswith(prefix)}
        if own == last[0]:
            return last[1]
        unknown = sorted(set(own) - set(values))
        if unknown:
            raise ValueError(f"{type(p).__name__} has no parameter {unknown[0].removeprefix(prefix)!r}")
        last[:] = [own, dataclasses.replace(p, **{k.removeprefix(prefix): v for k, v in own.items()})]
        return last[1]

    return values, resolve


def plant_system(p: PlantParams | None = None) -> ct.NonlinearIOSystem:
    """The plant: inputs ``omega1..4`` [rpm] and the wind ``w_x, w_y, w_z`` [m/s], states and outputs the 12 of
    ``PLANT_STATE``; every field of
    :class:`~fmus.core.params.PlantParams` as the system's ``params`` (``plant.m``...)."""
    params, resolve = _parameters(p or PlantParams(), "plant")
    return ct.nlsys(lambda t, x, u, params: np.array(plant.derivatives(t, x, u, resolve(params))),
                    lambda t, x, u, params: np.asarray(x, dtype=float),
                    states=list(PLANT_STATE.names), inputs=list(PLANT_INPUTS.names + WIND.names),
                    outputs=list(PLANT_STATE.names), name="plant", params=params)


def controller_system(p: ControllerParams | None = None) -> ct.NonlinearIOSystem:
    """The controller: inputs the measured state and the reference, outputs ``CONTROLLER_OUTPUTS``; every
    field of :class:`~fmus.core.params.ControllerParams` as the system's ``params`` (``controller.c1``...)."""
    params, resolve = _parameters(p or ControllerParams(), "controller")
    return ct.nlsys(lambda t, x, u, params: np.array(controller.derivatives(t, x, u, resolve(params))),
                    lambda t, x, u, params: np.array(controller.outputs(t, x, u, resolve(params))),
                    states=list(CONTROLLER_STATE.names), inputs=list(PLANT_STATE.names + REFERENCE.names),
                    outputs=list(CONTROLLER_OUTPUTS.names), name="controller", params=params)


def closed_loop_system(pp: PlantParams | None = None, cp: ControllerParams | None = None) -> ct.InterconnectedSystem:
    """Plant and controller wired as in the default SSP system; inputs the reference signals, then the wind
    ``w_x, w_y, w_z`` [m/s] (what the trajectory and the wind components give).

    Outputs: the 12 plant states, then the controller's outputs prefixed ``u_`` (``u_omega1``,
    ``u_U1``, ``u_e_x``...), python-control signal names admitting no dot.
    """
    system = default_system({n: Path(f"{n}.fmu") for n in COMPONENTS})
    connections = [[f"{c.dst}.{c.dst_var}", f"{c.src}.{c.src_var}"] for c in system.connections
                   if c.src not in ("trajectory", "wind")]
    inplist = [f"controller.{n}" for n in REFERENCE.names] + [f"plant.{n}" for n in WIND.names]
    outlist = [f"plant.{n}" for n in PLANT_STATE.names] + [f"controller.{n}" for n in CONTROLLER_OUTPUTS.names]
    return ct.interconnect([plant_system(pp), controller_system(cp)], connections=connections,
                           inplist=inplist, inputs=list(REFERENCE.names + WIND.names), outlist=outlist,
                           outputs=list(PLANT_STATE.names) + [f"u_{n}" for n in CONTROLLER_OUTPUTS.names],
                           name="closed_loop")


@dataclass
class OperatingPoint:
    """A trim: states and inputs of a system, and how well the derivatives vanish."""

    states: np.ndarray
    inputs: np.ndarray
    residual: float  # largest |dx/dt| left at the point, after subtracting the wanted motion


def trim_plant(p: PlantParams | None = None, *, speed: float = 0.0, heading: float = 0.0,
               height: float = 0.0) -> OperatingPoint:
    """Hover (``speed = 0``) or steady straight level flight at ``speed`` [m/s] along ``heading`` [rad].

    Solved with ``control.find_operating_point``: position, velocities, yaw and rates fixed; roll,
    pitch and the four rotor speeds free, in still air; the six accelerations zero.
    """
    p = p or PlantParams()
    model = plant_system(p)
    ix = PLANT_STATE.index
    x0 = np.zeros(NX)
    x0[ix["z"]] = height
    x0[ix["psi"]] = heading
    x0[ix["xdot"]], x0[ix["ydot"]] = speed * math.cos(heading), speed * math.sin(heading)
    dx = np.zeros(NX)
    dx[ix["x"]], dx[ix["y"]] = x0[ix["xdot"]], x0[ix["ydot"]]
    free = [ix["phi"], ix["theta"]]
    fixed = [i for i in range(NX) if i not in free]
    # the first six derivatives are the velocities and rates, fixed with the states; the six
    # accelerations must vanish: six equations for roll, pitch and the four rotor speeds
    with warnings.catch_warnings():  # it counts the fixed states as constraints and warns; the residual tells
        warnings.simplefilter("ignore", UserWarning)
        still = list(range(len(PLANT_INPUTS), len(PLANT_INPUTS) + len(WIND)))  # the wind, held at zero
        op = ct.find_operating_point(model, x0, [plant.hover_speed(p)] * 4 + [0.0] * len(WIND), state_indices=fixed,
                                     input_indices=still, derivs=dx, deriv_indices=list(range(NX // 2, NX)),
                                     return_result=True)
    states, inputs = np.asarray(op.states), np.asarray(op.inputs)
    residual = float(np.max(np.abs(np.array(plant.derivatives(0.0, states, inputs, p)) - dx)))
    return OperatingPoint(states, inputs, residual)


def trim_closed_loop(pp: PlantParams | None = None, cp: ControllerParams | None = None, *,
                     height: float = 4.0) -> OperatingPoint:
    """The closed loop hovering at ``height`` [m] in still air, its reference constant there."""
    model = closed_loop_system(pp, cp)
    ref = np.zeros(len(REFERENCE) + len(WIND))  # the reference, then the wind
    ref[REFERENCE.index["z_d"]] = height
    x0 = np.zeros(model.nstates)
    x0[PLANT_STATE.index["z"]] = height
    with warnings.catch_warnings():  # as in trim_plant
        warnings.simplefilter("ignore", UserWarning)
        op = ct.find_operating_point(model, x0, ref, input_indices=list(range(len(ref))), return_result=True)
    states = np.asarray(op.states)
    residual = float(np.max(np.abs(model.dynamics(0.0, states, ref))))
    return OperatingPoint(states, ref, residual)


def linearize(model: ct.NonlinearIOSystem, point: OperatingPoint, name: str | None = None) -> ct.StateSpace:
    """The linearisation of ``model`` at ``point``, with the signal names of ``model``."""
    A, B, C, D = jacobians(lambda x, u: model.dynamics(0.0, x, u), lambda x, u: model.output(0.0, x, u),
                           point.states, point.inputs)
    return ct.ss(A, B, C, D, states=model.state_labels, inputs=model.input_labels, outputs=model.output_labels,
                 name=name or f"{model.name}_lin")


def structure(lin: ct.StateSpace, tol: float = 1e-8) -> dict[str, object]:
    """Controllability and observability by the Popov-Belevitch-Hautus test.

    A mode of eigenvalue ``s`` is uncontrollable when ``[A - sI, B]`` loses rank, unobservable when
    ``[A - sI; C]`` does (smallest singular value below ``tol`` times the largest). Unlike the
    rank of ``[B, AB, A^2 B, ...]`` this stays reliable when the time scales span many decades,
    as in the closed loop (poles from 1e-6 to 100 1/s).
    """
    from scipy.linalg import matrix_balance

    a, b, c = np.asarray(lin.A), np.asarray(lin.B), np.asarray(lin.C)
    n = a.shape[0]
    a, t = matrix_balance(a, permute=False)  # a diagonal similarity: the test is scale-free
    scale = np.diag(t)
    b = b / scale[:, None]
    c = c * scale[None, :]
    b = b / np.maximum(np.linalg.norm(b, axis=0), 1e-300)  # each input and output at unit size
    c = c / np.maximum(np.linalg.norm(c, axis=1), 1e-300)[:, None]
    eig = np.linalg.eigvals(a)
    distinct: list[complex] = []
    for s in eig:
        if all(abs(s - d) > 1e-6 * max(1.0, abs(s)) for d in distinct):
            distinct.append(complex(s))

    def lost(m: np.ndarray) -> bool:
        sv = np.linalg.svd(m, compute_uv=False)
        return bool(sv[-1] < tol * sv[0]) if sv.size else True

    unc = [s for s in distinct if lost(np.hstack([a - s * np.eye(n), b]))]
    uno = [s for s in distinct if lost(np.vstack([a - s * np.eye(n), c]).T)]
    return {"states": n, "controllable": not unc, "observable": not uno,
            "uncontrollable_modes": [[s.real, s.imag] for s in unc],
            "unobservable_modes": [[s.real, s.imag] for s in uno]}


def poles_table(lin: ct.StateSpace) -> list[tuple[complex, float, float]]:
    """``(pole, natural frequency [rad/s], damping ratio)`` for every pole, slowest first."""
    poles = np.linalg.eigvals(lin.A)
    rows = []
    for p in poles:
        wn = abs(p)
        zeta = -p.real / wn if wn > 0 else 1.0
        rows.append((complex(p), float(wn), float(zeta)))
    return sorted(rows, key=lambda r: (r[1], r[0].imag))


def loop_margins(pp: PlantParams | None = None, cp: ControllerParams | None = None,
                 height: float = 4.0) -> dict[str, dict]:
    """For each loop (x, y, z, psi): the loop transfer function broken at the plant input and its margins.

    Returns, per axis: ``channel``, ``loop`` (a ``StateSpace``), ``phase_margin_deg`` and
    ``gain_crossover_rad_s`` (the smallest phase margin), and ``gain_margins``, every
    ``(factor, phase crossover [rad/s])``.

    The plant input is taken in the coordinates of the controls U1..U4 (through the mixer at the
    operating point); channel k is opened while the other three stay closed, and
    ``L_k(s) = -U_k,controller(s) / U_k,plant(s)``.
    """
    pp, cp = pp or PlantParams(), cp or ControllerParams()
    op = trim_closed_loop(pp, cp, height=height)
    xp, xc = op.states[:NX], op.states[NX:]
    ref = op.inputs[:len(REFERENCE)]
    psys, csys = plant_system(pp), controller_system(cp)
    omega0 = np.array(controller.outputs(0.0, xc, tuple(xp) + tuple(ref), cp)[:4])
    plin = linearize(psys, OperatingPoint(xp, np.concatenate([omega0, np.zeros(len(WIND))]), 0.0))
    clin = linearize(csys, OperatingPoint(xc, np.concatenate([xp, ref]), 0.0))
    # d omega / d U at the operating point: omega_i = sqrt(mixer_i(U))
    u0 = np.array(controller.outputs(0.0, xc, tuple(xp) + tuple(ref), cp)[4:8])
    M = np.zeros((4, 4))
    for j in range(4):
        h = max(1e-9, 1e-6 * abs(u0[j]))
        up, um = u0.copy(), u0.copy()
        up[j] += h
        um[j] -= h
        M[:, j] = (np.sqrt(speeds_sq_from_controls(*up, cp)) - np.sqrt(speeds_sq_from_controls(*um, cp))) / (2 * h)
    speeds = slice(0, len(PLANT_INPUTS))  # the rotor speeds' columns; the wind stays still
    plant_u = ct.ss(plin.A, plin.B[:, speeds] @ M, plin.C, plin.D[:, speeds] @ M, states=plin.state_labels,
                    inputs=["U1", "U2", "U3", "U4"], outputs=list(PLANT_STATE.names), name="plantU")
    ci = [CONTROLLER_OUTPUTS.index[f"U{k}"] for k in range(1, 5)]
    ctrl_u = ct.ss(clin.A, clin.B[:, :NX], clin.C[ci, :], clin.D[ci, :NX], states=clin.state_labels,
                   inputs=list(PLANT_STATE.names), outputs=["c1", "c2", "c3", "c4"], name="ctrlU")
    out = {}
    for axis, channel in LOOPS.items():
        k = int(channel[1]) - 1
        conns = [[f"ctrlU.{n}", f"plantU.{n}"] for n in PLANT_STATE.names]
        conns += [[f"plantU.U{j + 1}", f"ctrlU.c{j + 1}"] for j in range(4) if j != k]
        opened = ct.interconnect([plant_u, ctrl_u], connections=conns, inplist=[f"plantU.U{k + 1}"],
                                 outlist=[f"ctrlU.c{k + 1}"], inputs=["u"], outputs=["y"], check_unused=False)
        loop = -ct.ss(opened.A, opened.B, opened.C, opened.D)
        gms, pms, _, wpc, wgc, _ = ct.stability_margins(loop, returnall=True)
        crossings = [(float(g), float(w)) for g, w in zip(gms, wpc, strict=True) if w > 0 and math.isfinite(g)]
        i = int(np.argmin(pms)) if len(pms) else None
        out[axis] = {
            "channel": channel, "loop": loop,
            "phase_margin_deg": float(pms[i]) if i is not None else math.inf,
            "gain_crossover_rad_s": float(wgc[i]) if i is not None else math.nan,
            # the loop gain factor at each phase crossover: below 1 the loop tolerates no gain reduction
            # by more than that factor, above 1 no increase by more than it
            "gain_margins": crossings,
        }
    return out


def save(path: Path, lin: ct.StateSpace, point: OperatingPoint, poles: list, ranks: dict, margins: dict,
         **about: str) -> list[Path]:
    """Write ``lin`` as ``path`` (JSON: matrices with signal names, the operating point, poles, structure,
    margins and ``about``) and ``path`` with ``.npz`` (the matrices); returns both paths."""
    import json

    data = {**about, "states": list(lin.state_labels), "inputs": list(lin.input_labels),
            "outputs": list(lin.output_labels), "A": lin.A.tolist(), "B": lin.B.tolist(), "C": lin.C.tolist(),
            "D": lin.D.tolist(), "operating_point": {"states": point.states.tolist(), "inputs": point.inputs.tolist(),
                                                     "residual": point.residual},
            "poles": [[p.real, p.imag, wn, zeta] for p, wn, zeta in poles], "margins": margins, "structure": ranks}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    npz = path.with_suffix(".npz")
    np.savez(npz, A=lin.A, B=lin.B, C=lin.C, D=lin.D, states=np.array(lin.state_labels),
             inputs=np.array(lin.input_labels), outputs=np.array(lin.output_labels))
    return [path, npz]
