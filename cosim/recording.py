"""Streaming results to disk and the mission metrics computed while a run goes.

Rows are written and flushed as the run proceeds, so an interrupted or failed run keeps
everything computed up to its last step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from operator import itemgetter
from pathlib import Path
from typing import IO

import numpy as np

__all__ = ["CsvRecorder", "MissionMetrics", "read_csv"]


def _picker(indices: Sequence[int]) -> Callable[[Sequence[float]], tuple[float, ...]]:
    """``f(s) -> tuple(s[i] for i in indices)``, at C speed for any number of indices."""
    if len(indices) > 1:
        return itemgetter(*indices)
    if len(indices) == 1:
        i = indices[0]
        return lambda s: (s[i],)
    return lambda s: ()


class CsvRecorder:
    """Write ``time`` then one column per signal, one row per call, flushing regularly.

    Parameters
    ----------
    path : Path
        File to write (replaced if it exists).
    columns : sequence of str
        Signal names, written after ``time``.
    flush_every : int
        Rows between flushes to disk.
    """

    def __init__(self, path: Path, columns: Sequence[str], flush_every: int = 200) -> None:
        self.path = Path(path)
        self.columns = tuple(columns)
        self.rows = 0
        self._flush_every = flush_every
        self._fh: IO[str] | None = open(self.path, "w", encoding="utf-8", newline="\n")
        self._fh.write(",".join(("time", *self.columns)) + "\n")
        self._fh.flush()
        self._format = ",".join(["%.9g"] + ["%.12g"] * len(self.columns)) + "\n"  # one format call per row

    def write(self, t: float, values: Sequence[float]) -> None:
        """Append the row for time ``t`` [s]."""
        if self._fh is None:
            raise ValueError(f"recorder for {self.path} is closed")
        try:
            line = self._format % (t, *values)
        except TypeError:
            raise ValueError(f"recorder for {self.path}: a row of {len(values)} values for "
                             f"{len(self.columns)} columns, or a value that is not a number") from None
        self._fh.write(line)
        self.rows += 1
        if self.rows % self._flush_every == 0:
            self._fh.flush()

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> CsvRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    """Read a results file: ``(column names, 2-D float array)``, ``time`` first."""
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


class MissionMetrics:
    """Running extremes of a mission: tracking errors, tilt, squared rotor speeds, clipping.

    Signals are found by name (``controller.e_x``, ``plant.phi``, ...); a metric whose signals
    are absent is reported as ``None``.

    Parameters
    ----------
    names : sequence of str
        Names of the signals passed to :meth:`update`, in order.
    ratio_time : float
        Time [s] at which the ratio of estimated to true flapping angles is taken.
    """

    _ERRORS = (("x", "controller.e_x"), ("y", "controller.e_y"), ("z", "controller.e_z"),
               ("psi", "controller.e_psi"))

    def __init__(self, names: Sequence[str], ratio_time: float = 50.0) -> None:
        ix = {n: i for i, n in enumerate(names)}
        self._axes = [axis for axis, n in self._ERRORS if n in ix]
        self._err = _picker([ix[n] for _, n in self._ERRORS if n in ix])
        self._att = (ix.get("plant.phi"), ix.get("plant.theta"))
        self._sq = _picker([ix[f"controller.omega_sq{i}"] for i in range(1, 5) if f"controller.omega_sq{i}" in ix])
        self._clip = _picker([ix[n] for n in ("controller.saturated", "plant.clipped") if n in ix])
        self._pos = _picker([ix[n] for n in ("plant.x", "plant.y", "plant.z") if n in ix])
        self._est = [ix.get(n) for n in ("controller.beta_hat", "controller.beta_perp_hat",
                                         "plant.beta", "plant.beta_perp")]
        self.ratio_time = ratio_time
        self._max_err = [0.0] * len(self._axes)
        self.cos_tilt = 1.0  # cos(phi) cos(theta) of the newest sample
        self._min_cos_tilt = math.inf
        self._bound: tuple[float, float] | None = None  # (limit [deg], cosine bound) of tilt_beyond
        self.sq_min = math.inf
        self.sq_max = -math.inf
        self.clipped = 0
        self.samples = 0
        self._ratio: dict[str, float | None] | None = None

    @property
    def max_err(self) -> dict[str, float]:
        """Largest absolute tracking error per axis so far (NaN once one was NaN)."""
        return dict(zip(self._axes, self._max_err, strict=True))

    @property
    def max_tilt(self) -> float:
        """Largest tilt so far [deg]."""
        return self._degrees(self._min_cos_tilt) if self._min_cos_tilt <= 1.0 else 0.0

    @staticmethod
    def _degrees(c: float) -> float:
        return math.degrees(math.acos(max(-1.0, min(1.0, c))))

    @classmethod
    def tilt_deg(cls, phi: float, theta: float) -> float:
        """Angle between the body z axis and the world vertical [deg]."""
        return cls._degrees(math.cos(phi) * math.cos(theta))

    def update(self, t: float, s: Sequence[float]) -> None:
        """Account for one sample at time ``t`` [s]."""
        self.samples += 1
        err = self._max_err
        for k, v in enumerate(self._err(s)):
            e = abs(v)
            if e > err[k] or e != e:
                err[k] = e
        if self._att[0] is not None and self._att[1] is not None:
            c = self.cos_tilt = math.cos(s[self._att[0]]) * math.cos(s[self._att[1]])
            if c < self._min_cos_tilt:
                self._min_cos_tilt = c
        sq = self._sq(s)
        if sq:
            lo, hi = min(sq), max(sq)
            self.sq_min = min(self.sq_min, lo)
            self.sq_max = max(self.sq_max, hi)
        if max(self._clip(s), default=0.0) > 0.0:
            self.clipped += 1
        if self._ratio is None and t >= self.ratio_time - 1e-9 and None not in self._est:
            bh, bph, b, bp = (s[i] for i in self._est)
            self._ratio = {"t": t, "beta": bh / b if b else None, "beta_perp": bph / bp if bp else None}

    def tilt_beyond(self, limit_deg: float) -> float | None:
        """The newest sample's tilt [deg] if it is beyond ``limit_deg``, else ``None``.

        The cosine is compared first against a bound that errs on the safe side, so the angle is
        only computed near or past the limit.
        """
        if self._bound is None or self._bound[0] != limit_deg:
            bound = math.inf if limit_deg <= 0.0 else -math.inf if limit_deg >= 180.0 else (
                math.cos(math.radians(limit_deg)) + 1e-9)
            self._bound = (limit_deg, bound)
        if self.cos_tilt >= self._bound[1]:
            return None
        tilt = self._degrees(self.cos_tilt)
        return tilt if tilt > limit_deg else None

    def box_extent(self, s: Sequence[float]) -> float | None:
        """Largest absolute world coordinate of the vehicle [m] (the half-width of the smallest box
        around the origin that holds it), or ``None`` when unknown."""
        return max(map(abs, self._pos(s)), default=None)

    def summary(self) -> dict:
        """The metrics as JSON-ready values."""
        def num(v: float) -> float | None:
            return v if math.isfinite(v) else None

        return {
            "max_abs_error": {axis: num(v) for axis, v in self.max_err.items()} if self._axes else None,
            "max_tilt_deg": self.max_tilt if self._att[0] is not None else None,
            "rotor_speed_sq_min_rpm2": num(self.sq_min),
            "rotor_speed_sq_max_rpm2": num(self.sq_max),
            "clipped_samples": self.clipped,
            "metric_samples": self.samples,
            "flapping_estimate_ratio": self._ratio,
        }
