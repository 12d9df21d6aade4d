"""Linearisation of an FMU through its FMI interface, for co-simulation FMUs.

Two routes:

* :func:`linearize_fmu` for FMUs that follow this project's convention: a ``<state>_start``
  parameter and a ``der_<state>`` output for each state. In initialisation mode the start values
  and the inputs are set and the derivatives and outputs read, which gives A, B, C and D by
  central differences with a step scaled to each variable.
* :func:`identify_fmu` for any FMU that can save and restore its state but exposes none: from the
  operating point, each input is pulsed over one communication step and the outputs recorded,
  the state rolled back between pulses; the eigensystem realisation algorithm (ERA) turns these
  discrete impulse responses into a state-space model, converted to continuous time, and its
  fit to the measured responses is reported.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np
from scipy.linalg import logm

from ..errors import OptionsError
from ..fmi import FmuComponent, open_fmu
from ..fmi.kinds import kind as value_kind
from ..fmi.kinds import shape
from .jacobians import jacobians

__all__ = ["Identified", "identify_fmu", "interface_states", "linearize_fmu"]


def interface_states(comp: FmuComponent) -> list[str]:
    """States the FMU exposes by the convention (``<s>_start`` parameter and ``der_<s>`` output)."""
    v = comp.variables
    return [name[: -len("_start")] for name, var in v.items()
            if name.endswith("_start") and var.causality == "parameter" and value_kind(var) == "Real"
            and f"der_{name[: -len('_start')]}" in v and v[f"der_{name[: -len('_start')]}"].causality == "output"]


def _signals(comp: FmuComponent, states: list[str]) -> tuple[list[str], list[str]]:
    inputs = [n for n, v in comp.variables.items() if v.causality == "input" and value_kind(v) == "Real"
              and not shape(v)]
    der = {f"der_{s}" for s in states}
    outputs = [n for n, v in comp.variables.items()
               if v.causality == "output" and value_kind(v) == "Real" and not shape(v) and n not in der]
    return inputs, outputs


def linearize_fmu(path: Path, inputs: dict[str, float] | None = None, states: dict[str, float] | None = None,
                  parameters: dict[str, object] | None = None, name: str = "fmu") -> ct.StateSpace:
    """A, B, C, D of an FMU that exposes its states as ``<s>_start`` parameters and ``der_<s>`` outputs.

    Parameters
    ----------
    path : Path
        The FMU.
    inputs, states : dict, optional
        The operating point: input values and state values by name (default: the start values).
    parameters : dict, optional
        Other parameter values to set first.

    Raises
    ------
    OptionsError
        If the FMU exposes no state by the convention.
    """
    comp = open_fmu(name, path)
    names = interface_states(comp)
    if not names:
        raise OptionsError(f"{name}: {path}: no <state>_start parameters with der_<state> outputs; "
                           "use identify_fmu for an FMU that saves and restores its state")
    ins, outs = _signals(comp, names)
    comp.instantiate()
    try:
        for k, v in (parameters or {}).items():
            comp.set_value(k, v)
        comp.setup(0.0, None)
        x0 = np.array([float((states or {}).get(s, comp.get_value(f"{s}_start"))) for s in names])
        u0 = np.array([float((inputs or {}).get(i, comp.get_value(i))) for i in ins])
        x_ports = comp.port([f"{s}_start" for s in names], "Real", "set")
        u_ports = comp.port(ins, "Real", "set")
        d_port = comp.port([f"der_{s}" for s in names], "Real", "get")
        y_port = comp.port(outs, "Real", "get")

        def evaluate(x, u):
            x_ports.values[:] = list(x)
            u_ports.values[:] = list(u)
            x_ports.transfer()
            u_ports.transfer()
            d_port.transfer()
            y_port.transfer()
            return np.array(d_port.values[:]), np.array(y_port.values[:])

        A, B, C, D = jacobians(lambda x, u: evaluate(x, u)[0], lambda x, u: evaluate(x, u)[1], x0, u0)
    finally:
        comp.close()
    return ct.ss(A, B, C, D, states=names, inputs=ins, outputs=outs, name=name)


@dataclass
class Identified:
    """An FMU identified from impulse responses."""

    system: ct.StateSpace  # continuous time
    discrete: ct.StateSpace  # sampled at the communication step
    fit_error: float  # |measured - model| / |measured| over the impulse responses
    singular_values: np.ndarray  # of the Hankel matrix, to judge the order


def _era(markov: np.ndarray, order: int | None, tol: float) -> tuple[np.ndarray, ...]:
    """ERA from Markov parameters ``markov[k] = C A^k B`` (k = 0.., shape N x p x m)."""
    n_blocks = markov.shape[0] // 2
    p, m = markov.shape[1], markov.shape[2]
    h0 = np.block([[markov[i + j] for j in range(n_blocks)] for i in range(n_blocks)])
    h1 = np.block([[markov[i + j + 1] for j in range(n_blocks)] for i in range(n_blocks)])
    u, sv, vt = np.linalg.svd(h0, full_matrices=False)
    n = order if order is not None else int(np.sum(sv > tol * sv[0]))
    s_half = np.diag(np.sqrt(sv[:n]))
    s_inv = np.diag(1.0 / np.sqrt(sv[:n]))
    a = s_inv @ u[:, :n].T @ h1 @ vt[:n].T @ s_inv
    b = (s_half @ vt[:n])[:, :m]
    c = (u[:, :n] @ s_half)[:p]
    return a, b, c, sv


def identify_fmu(path: Path, *, step: float = 0.01, samples: int = 120, amplitude: float = 1e-3,
                 order: int | None = None, tol: float = 1e-9, inputs: dict[str, float] | None = None,
                 parameters: dict[str, object] | None = None, name: str = "fmu") -> Identified:
    """Identify an FMU's input-to-output dynamics around its operating point with rollback and ERA.

    Each input in turn gets a pulse of ``amplitude`` times (1 + its magnitude) over one step of
    ``step`` seconds; the outputs of ``samples`` steps after it, less those without the pulse,
    divided by the pulse, are the discrete impulse response. The FMU must support
    ``fmi2GetFMUstate``/``fmi2SetFMUstate``.
    """
    comp = open_fmu(name, path)
    ins, outs = _signals(comp, interface_states(comp))
    comp.instantiate()
    try:
        for k, v in (parameters or {}).items():
            comp.set_value(k, v)
        for k, v in (inputs or {}).items():
            comp.set_value(k, v)
        comp.setup(0.0, None)
        comp.exit_initialization()
        u_port = comp.port(ins, "Real", "set")
        y_port = comp.port(outs, "Real", "get")
        u0 = np.array([float(comp.get_value(i)) for i in ins])
        saved = comp.get_state()

        def run(pulse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            comp.set_state(saved)
            comp.time = 0.0
            u_port.values[:] = list(u0 + pulse)
            u_port.transfer()
            y_port.transfer()
            y_first = np.array(y_port.values[:])
            rows = []
            for k in range(samples):
                comp.do_step(k * step, step)
                if k == 0:
                    u_port.values[:] = list(u0)
                    u_port.transfer()
                y_port.transfer()
                rows.append(y_port.values[:])
            return y_first, np.array(rows)

        y0_base, base = run(np.zeros(len(ins)))
        markov = np.zeros((samples, len(outs), len(ins)))
        d = np.zeros((len(outs), len(ins)))
        for j in range(len(ins)):
            delta = amplitude * (1.0 + abs(u0[j]))
            pulse = np.zeros(len(ins))
            pulse[j] = delta
            y0, rows = run(pulse)
            d[:, j] = (y0 - y0_base) / delta
            markov[:, :, j] = (rows - base) / delta
        comp.free_state(saved)
    finally:
        comp.close()
    a, b, c, sv = _era(markov, order, tol)
    n = a.shape[0]
    # the model's own impulse response against the measured one
    model = np.zeros_like(markov)
    ak = np.eye(n)
    for k in range(samples):
        model[k] = c @ ak @ b
        ak = ak @ a
    fit = float(np.linalg.norm(model - markov) / np.linalg.norm(markov))
    # zero-order-hold discrete to continuous through the matrix logarithm of the augmented system
    aug = np.zeros((n + len(ins), n + len(ins)))
    aug[:n, :n], aug[:n, n:] = a, b
    aug[n:, n:] = np.eye(len(ins))
    cont = np.real(logm(aug)) / step
    states = [f"s{i}" for i in range(n)]
    sysc = ct.ss(cont[:n, :n], cont[:n, n:], c, d, states=states, inputs=ins, outputs=outs, name=name)
    sysd = ct.ss(a, b, c, d, step, states=states, inputs=ins, outputs=outs, name=f"{name}_d")
    return Identified(sysc, sysd, fit, sv)
