"""The paper's mission cut into its phases, and what a run did in each: the figures docs/validation.md
sets against the paper's claims.

A run's ``results.csv`` columns (``read_csv``) go in; per phase come out the largest tracking errors
(reference minus plant), the largest tilt, the largest flapping angle and the largest error of the
controller's estimate of it, where the run recorded the estimate.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from cosim.observe.recorder import read_float_columns
from fmus.core.params import MissionParams

__all__ = ["columns", "mission_phases", "phase_table", "tilt_deg", "y_lag"]


def columns(folder: Path) -> dict[str, np.ndarray]:
    """A run folder's ``results.csv`` as one array per column name."""
    return read_float_columns(Path(folder) / "results.csv")


def tilt_deg(c: Mapping[str, np.ndarray]) -> np.ndarray:
    """The plant's tilt at each row [deg]: the angle between the body's and the world's z axes,
    ``acos(cos(phi) cos(theta))``, as the mission's metric takes it."""
    return np.degrees(np.arccos(np.clip(np.cos(c["plant.phi"]) * np.cos(c["plant.theta"]), -1.0, 1.0)))


def mission_phases(m: MissionParams | None = None) -> dict[str, tuple[float, float]]:
    """The mission's phases as ``[start, end)`` times [s]: the climb, the whole circle, its cruise (the
    circle between its acceleration ramps, at constant speed) and the final hover (to the end)."""
    m = m or MissionParams()
    circle = m.climb_time, m.climb_time + m.circle_time
    return {"climb": (0.0, circle[0]), "circle": circle,
            "cruise": (circle[0] + m.circle_ramp, circle[1] - m.circle_ramp), "hover": (circle[1], math.inf)}


def _largest(values: np.ndarray) -> float:
    return float(np.max(np.abs(values))) if values.size else math.nan


def phase_table(c: Mapping[str, np.ndarray], phases: Mapping[str, tuple[float, float]] | None = None
                ) -> dict[str, dict[str, float]]:
    """Per phase, the largest |e_x|, |e_y|, |e_z| [m], tilt [deg], |beta|, |beta_perp| [rad] and, where the
    columns hold the controller's estimates, the largest |beta_hat - beta| and |beta_perp_hat - beta_perp|
    [rad] (``beta_hat_error``, ``beta_perp_hat_error``) and their RMS over the phase (``..._rms``).

    The errors are ``trajectory.x_d - plant.x`` and so on; the tilt is :func:`tilt_deg`.
    """
    t = c["time"]
    derived = {f"e_{a}": c[f"trajectory.{a}_d"] - c[f"plant.{a}"] for a in "xyz"}
    derived["tilt_deg"] = tilt_deg(c)
    for angle in ("beta", "beta_perp"):
        derived[angle] = c[f"plant.{angle}"]
        if f"controller.{angle}_hat" in c:
            derived[f"{angle}_hat_error"] = c[f"controller.{angle}_hat"] - c[f"plant.{angle}"]
    phases = mission_phases() if phases is None else phases
    table = {}
    for name, (lo, hi) in phases.items():
        inside = (t >= lo) & (t < hi)
        table[name] = {k: _largest(v[inside]) for k, v in derived.items()}
        table[name].update({k.replace("_error", "_rms"): float(np.sqrt(np.mean(v[inside] ** 2)))
                            for k, v in derived.items() if k.endswith("_hat_error") and inside.any()})
    return table


def y_lag(c: Mapping[str, np.ndarray], start: float = 10.0, window: float = 10.0) -> dict[str, float]:
    """How the y error behaves around ``start`` [s], where the circle sets off along +y.

    Returns the largest |e_y| before ``start``, the smallest and largest e_y over the following
    ``window`` seconds (positive: the vehicle behind the reference) and the time of the largest [s].
    """
    t, e = c["time"], c["trajectory.y_d"] - c["plant.y"]
    after = (t > start) & (t <= start + window)
    k = int(np.argmax(np.where(after, e, -np.inf)))
    return {"before": _largest(e[t < start]), "min_after": float(np.min(e[after])),
            "max_after": float(e[k]), "t_max": float(t[k])}
