"""The quadrotor mission's observer: tracking-error, tilt and rotor metrics, and the tilt and box guards.

The engine (:mod:`cosim.engine`) knows no quadrotor. It hands every sample of the outputs it
watches to the observers a run is given (:mod:`cosim.observe.protocol`). :class:`MissionGuards` is the
mission's: it attaches when the system carries the quadrotor's signals (``plant.x``, ``plant.y``,
``plant.z`` or the controller's tracking errors) and writes the section ``summary.json["mission"]``;
for any other system it attaches nothing, and the summary holds only the engine's generic facts.
``quadfmu simulate`` and ``quadfmu sweep`` always pass it. The monolithic reference run uses the
same metrics.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from ..observe.recorder import picker

__all__ = ["MISSION", "MissionGuards", "MissionMetrics", "MissionObserver", "box_message", "tilt_bound", "tilt_message",
           "tilt_of_cos"]

_SIGNALS = ("plant.x", "plant.y", "plant.z", "controller.e_x", "controller.e_y", "controller.e_z")


def tilt_of_cos(c: float) -> float:
    """The tilt [deg] whose cosine is ``c`` (clamped to [-1, 1])."""
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def tilt_bound(limit_deg: float) -> float:
    """A cosine below which the tilt may be beyond ``limit_deg`` [deg], erring on the safe side: a
    cosine at or above it is within the limit, so the angle need not be computed."""
    if limit_deg <= 0.0:
        return math.inf
    if limit_deg >= 180.0:
        return -math.inf
    return math.cos(math.radians(limit_deg)) + 1e-9


def tilt_message(tilt: float, limit_deg: float, t: float) -> str:
    """Why a run diverged on its tilt [deg] at ``t`` [s]."""
    return f"tilt {tilt:.3g} deg beyond {limit_deg:g} deg at t = {t:.9g} s"


def box_message(extent: float, box: float, t: float) -> str:
    """Why a run diverged on its position ``extent`` [m] outside the box of +-``box`` [m] at ``t`` [s]."""
    return f"position {extent:.4g} m from the origin along an axis, outside the box of +-{box:g} m, at t = {t:.9g} s"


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
        self._err = picker([ix[n] for _, n in self._ERRORS if n in ix])
        self._att = (ix.get("plant.phi"), ix.get("plant.theta"))
        self._sq = picker([ix[f"controller.omega_sq{i}"] for i in range(1, 5) if f"controller.omega_sq{i}" in ix])
        self._clip = picker([ix[n] for n in ("controller.saturated", "plant.clipped") if n in ix])
        self._pos = picker([ix[n] for n in ("plant.x", "plant.y", "plant.z") if n in ix])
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
        return tilt_of_cos(self._min_cos_tilt) if self._min_cos_tilt <= 1.0 else 0.0

    @classmethod
    def tilt_deg(cls, phi: float, theta: float) -> float:
        """Angle between the body z axis and the world vertical [deg]."""
        return tilt_of_cos(math.cos(phi) * math.cos(theta))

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
            self._bound = (limit_deg, tilt_bound(limit_deg))
        if self.cos_tilt >= self._bound[1]:
            return None
        tilt = tilt_of_cos(self.cos_tilt)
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


class MissionObserver:
    """The mission's metrics and its two guards on a run's watched outputs.

    Parameters
    ----------
    columns : sequence of str
        The names of the values of each sample, in order.
    max_tilt_deg : float
        A tilt beyond this ends the run as diverged [deg].
    box : float
        A position beyond this from the origin, along any axis, ends the run as diverged [m].
    """

    def __init__(self, columns: Sequence[str], max_tilt_deg: float, box: float) -> None:
        self.metrics = MissionMetrics(columns)
        self.max_tilt_deg, self.box = max_tilt_deg, box

    def update(self, t: float, row: Sequence[float]) -> str | None:
        """Account for the sample at ``t`` [s]; why the run must end as diverged, or ``None``."""
        m = self.metrics
        m.update(t, row)
        tilt = m.tilt_beyond(self.max_tilt_deg)
        if tilt is not None:
            return tilt_message(tilt, self.max_tilt_deg, t)
        extent = m.box_extent(row)
        if extent is not None and extent > self.box:
            return box_message(extent, self.box, t)
        return None

    def summary(self) -> dict:
        """The mission's section of ``summary.json``."""
        return self.metrics.summary()


@dataclass(frozen=True)
class MissionGuards:
    """The mission's observer, for :attr:`cosim.engine.options.RunOptions.observers`.

    Parameters
    ----------
    max_tilt_deg : float
        A tilt beyond this ends the run as diverged [deg].
    box : float
        A position beyond this from the origin, along any axis, ends the run as diverged [m].
    """

    max_tilt_deg: float = 80.0
    box: float = 1000.0
    name: str = "mission"

    def attach(self, columns: Sequence[str]) -> MissionObserver | None:
        """The observer when ``columns`` carry the quadrotor's signals, else ``None``."""
        return MissionObserver(columns, self.max_tilt_deg, self.box) if any(c in _SIGNALS for c in columns) else None


MISSION = MissionGuards()  # the default guards: 80 deg of tilt, +-1000 m
