"""The closed loop in turbulence: the wind-to-error transfer at hover, and the RMS error it predicts.

The linearised closed loop (:func:`~cosim.quadrotor.linear.closed_loop_system`) takes the wind as its
last three inputs. Driven by the Dryden turbulence of :mod:`fmus.core.wind`, the position error of
the linear loop has the variance

    sigma_e_i^2 = integral over omega of  sum_j |T_ij(j omega)|^2 Phi_j(omega)

with ``T`` the transfer from the wind to the position error and ``Phi_j`` the one-sided Dryden
spectra (docs/model.md §9.2). :func:`predicted_rms` computes it twice: by that integral, and exactly,
from the Lyapunov equation of the loop in series with the Dryden shaping filters.
:func:`cosim.batch.turbulence.hover_monte_carlo` flies the nonlinear loop in the batch engine with one
seed per vehicle, to compare.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control as ct
import numpy as np

from fmus.core.layout import PLANT_STATE, REFERENCE, WIND
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.wind import WindParams, dryden

from . import linear

__all__ = ["AXES", "Prediction", "dryden_filters", "dryden_psd", "predicted_rms", "wind_to_error"]

AXES = ("x", "y", "z")


def wind_to_error(pp: PlantParams | None = None, cp: ControllerParams | None = None,
                  height: float = 4.0) -> ct.StateSpace:
    """The linearised closed loop at hover from ``w_x, w_y, w_z`` [m/s] to the position errors ``e_x, e_y, e_z``
    [m] (``x_d - x`` with the reference held: minus the position's deviation)."""
    lin = linear.linearize(linear.closed_loop_system(pp, cp), linear.trim_closed_loop(pp, cp, height=height))
    inputs = [len(REFERENCE) + i for i in range(len(WIND))]
    outputs = [PLANT_STATE.index[a] for a in AXES]
    return ct.ss(lin.A, lin.B[:, inputs], -lin.C[outputs, :], -lin.D[np.ix_(outputs, inputs)],
                 inputs=list(WIND.names), outputs=[f"e_{a}" for a in AXES], name="wind_to_error")


def dryden_filters(p: WindParams) -> ct.StateSpace:
    """The Dryden shaping filters of ``p``: from three unit white noises to the turbulence ``u, v, w`` along world
    x, y, z [m/s] (``H_u = sigma_u sqrt(2T)/(1 + T s)``, ``H_v = sigma_v sqrt(T)(1 + sqrt(3) T s)/(1 + T s)^2``)."""
    blocks = []
    for sigma, T, order in dryden(p).axes:
        if order == 1:
            blocks.append(ct.ss([[-1.0 / T]], [[1.0]], [[sigma * math.sqrt(2.0 / T)]], [[0.0]]))
        else:
            b = 1.0 / T
            g = sigma * math.sqrt(T)
            blocks.append(ct.ss([[0.0, 1.0], [-b * b, -2.0 * b]], [[0.0], [1.0]], [[g * b * b, g * math.sqrt(3.0) * b]],
                                [[0.0]]))
    return ct.append(*blocks)


def dryden_psd(p: WindParams, omega: np.ndarray) -> np.ndarray:
    """The one-sided Dryden spectra of ``u, v, w`` at ``omega`` [rad/s], as rows [(m/s)^2 s/rad]."""
    out = []
    for sigma, T, order in dryden(p).axes:  # L / (pi V) = T / pi
        s2 = (T * omega) ** 2
        if order == 1:
            out.append(sigma**2 * 2.0 * T / math.pi / (1.0 + s2))
        else:
            out.append(sigma**2 * T / math.pi * (1.0 + 3.0 * s2) / (1.0 + s2) ** 2)
    return np.array(out)


@dataclass(frozen=True)
class Prediction:
    """The linear loop's RMS position error [m] per axis, by the spectral integral and by Lyapunov."""

    integral: dict[str, float]
    lyapunov: dict[str, float]


def predicted_rms(p: WindParams, pp: PlantParams | None = None, cp: ControllerParams | None = None,
                  height: float = 4.0) -> Prediction:
    """The RMS position error of the linearised loop at hover in the turbulence of ``p``."""
    T = wind_to_error(pp, cp, height)
    omega = np.logspace(-6, 4, 20001)
    resp = T(1j * omega)  # (outputs, inputs, frequencies)
    integrand = np.einsum("ijk,jk->ik", np.abs(resp) ** 2, dryden_psd(p, omega))
    variance = np.trapezoid(integrand, omega, axis=1)
    series = ct.series(dryden_filters(p), T)
    P = ct.lyap(series.A, series.B @ series.B.T)
    exact = np.diag(series.C @ P @ series.C.T)
    return Prediction({a: float(math.sqrt(v)) for a, v in zip(AXES, variance, strict=True)},
                      {a: float(math.sqrt(v)) for a, v in zip(AXES, exact, strict=True)})
