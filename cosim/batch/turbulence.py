"""The batch engine's Monte Carlo of a vehicle hovering in turbulence: one seed per vehicle.

What :func:`cosim.quadrotor.gusts.predicted_rms` predicts from the linearised loop, flown by the
nonlinear loop (notebook *Flying in wind*).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from fmus.core.wind import WindParams

from ..quadrotor.gusts import AXES
from .engine import fly_vehicles

__all__ = ["hover_monte_carlo", "hover_vehicle"]


def hover_vehicle(height: float = 4.0, duration: float = 300.0) -> dict[str, object]:
    """The batch engine's values of a vehicle that hovers at ``height`` [m] for ``duration`` [s]: a waypoint table
    of two rows at that height, the plant started there."""
    return {"plant.z_start": height, "trajectory.waypoints": f"0 0 0 {height!r} 0; {duration!r} 0 0 {height!r} 0"}


def hover_monte_carlo(p: WindParams, seeds: Sequence[int], duration: float = 300.0, step: float = 1e-3,
                      height: float = 4.0) -> np.ndarray:
    """The RMS position errors [m] of the nonlinear loop hovering in the turbulence of ``p``, one row per seed
    (columns x, y, z), flown by the batch engine; a run that did not complete raises :class:`RuntimeError`."""
    base = {**hover_vehicle(height, duration), **{f"wind.{k}": v for k, v in _values(p).items()}}
    runs = fly_vehicles([{**base, "wind.seed": int(s)} for s in seeds], 0.0, step, round(duration / step))
    bad = [(s, r["message"]) for s, r in zip(seeds, runs, strict=True) if r["status"] != "completed"]
    if bad:
        raise RuntimeError(f"hover in turbulence: seed {bad[0][0]} did not complete: {bad[0][1]}")
    return np.array([[r["mission"]["rms_error"][a] for a in AXES] for r in runs])


def _values(p: WindParams) -> dict[str, object]:
    return {name: getattr(p, name) for name in p.__dataclass_fields__}
