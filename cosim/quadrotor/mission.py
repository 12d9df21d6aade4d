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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from ..observe.protocol import Metric
from ..observe.recorder import picker
from .mission_kernel import BOX, BOX_CODE, MAX_TILT_DEG, TILT_CODE, MissionTally, initial_tally, mission_sample

__all__ = ["MISSION", "MissionGuards", "MissionMetrics", "MissionObserver", "box_message", "tally_summary",
           "tilt_bound", "tilt_message", "tilt_of_cos"]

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

    Signals are found by name; a metric whose signals are absent is reported as ``None``. The
    tracking errors are measured from the reference and the plant (``trajectory.x_d - plant.x``,
    ..., ``trajectory.psi_d - plant.psi``), so that they mean the same whichever controller flies;
    where a pair is absent, the controller's own ``controller.e_x``... is taken. The squared rotor
    speeds are the plant's inputs ``plant.omega1..4`` squared, read from the outputs that drive them
    (``drivers``): the controller's ``omega1..4``, a motor model's, whatever is connected. Each sample
    goes through :func:`mission_sample`, the kernel that the batch engine compiles.

    Parameters
    ----------
    names : sequence of str
        Names of the signals passed to :meth:`update`, in order.
    drivers : mapping, optional
        Per connected input ``comp.var``: the signal that drives it and ``(factor, offset)``
        (:attr:`cosim.engine.plan.Plan.drivers`).
    max_tilt_deg, box : float
        The guards: tilt [deg] and half-width of the box [m] beyond which :meth:`update` says the
        run ends.
    ratio_time : float
        Time [s] at which the ratio of estimated to true flapping angles is taken.
    """

    _ERRORS = (("x", "trajectory.x_d", "plant.x", "controller.e_x"),
               ("y", "trajectory.y_d", "plant.y", "controller.e_y"),
               ("z", "trajectory.z_d", "plant.z", "controller.e_z"),
               ("psi", "trajectory.psi_d", "plant.psi", "controller.e_psi"))
    """Each axis: the desired and the flown signal whose difference is its error, else the controller's error."""

    def __init__(self, names: Sequence[str], max_tilt_deg: float = MAX_TILT_DEG, box: float = BOX,
                 ratio_time: float = 50.0, drivers: Mapping[str, tuple[str, float, float]] | None = None) -> None:
        ix = {n: i for i, n in enumerate(names)}
        # per axis (desired, flown) positions, or (the controller's error, None), or None
        self._err = [(ix[d], ix[f]) if d in ix and f in ix else (ix[e], None) if e in ix else None
                     for _, d, f, e in self._ERRORS]
        self._axes = [axis for (axis, *_), where in zip(self._ERRORS, self._err, strict=True) if where is not None]
        self._att = (ix.get("plant.phi"), ix.get("plant.theta"))
        rotors = [(drivers or {}).get(f"plant.omega{i}") for i in range(1, 5)]
        self._rotors = ([(ix[src], f, o) for src, f, o in rotors] if all(r and r[0] in ix for r in rotors) else [])
        """Where each rotor speed the plant gets is in a sample, and its connection's factor and offset."""
        self._rotor_sources = ({f"plant.omega{i}": {"from": src, "factor": f, "offset": o}
                                for i, (src, f, o) in enumerate(rotors, start=1)} if self._rotors else None)
        self._clip = picker([ix[n] for n in ("controller.saturated", "plant.clipped") if n in ix])
        self._pos = picker([ix[n] for n in ("plant.x", "plant.y", "plant.z") if n in ix])
        self._est = [ix.get(n) for n in ("controller.beta_hat", "controller.beta_perp_hat",
                                         "plant.beta", "plant.beta_perp")]
        self.ratio_time = ratio_time
        self.max_tilt_deg, self.box, self._cos_bound = max_tilt_deg, box, tilt_bound(max_tilt_deg)
        self.tally = initial_tally()
        self._ratio: dict[str, float | None] | None = None

    def update(self, t: float, s: Sequence[float]) -> tuple[int, float]:
        """Account for one sample at time ``t`` [s]: ``(code, value)`` of :func:`mission_sample`, whose
        code is non-zero when a guard ends the run."""
        e = [0.0 if w is None else s[w[0]] if w[1] is None else s[w[0]] - s[w[1]] for w in self._err]
        phi, theta = self._att
        cos_tilt = 1.0 if phi is None or theta is None else math.cos(s[phi]) * math.cos(s[theta])
        speeds = [f * s[i] + o for i, f, o in self._rotors]  # as the plant gets them (1 * w + 0 is w)
        sq = [w * w for w in speeds]
        lo, hi = (min(sq), max(sq)) if sq else (math.inf, -math.inf)
        extent = max(map(abs, self._pos(s)), default=-math.inf)
        code, value, self.tally = mission_sample(self.tally, e[0], e[1], e[2], e[3], cos_tilt, lo, hi,
                                                 max(self._clip(s), default=0.0), extent, self._cos_bound,
                                                 self.max_tilt_deg, self.box)
        if self._ratio is None and t >= self.ratio_time - 1e-9 and None not in self._est:
            bh, bph, b, bp = (s[i] for i in self._est)
            self._ratio = {"t": t, "beta": bh / b if b else None, "beta_perp": bph / bp if bp else None}
        return code, value

    def summary(self) -> dict:
        """The metrics as JSON-ready values."""
        out = tally_summary(self.tally, self._axes, self._att[0] is not None)
        out.update(metric_samples=int(self.tally.samples), flapping_estimate_ratio=self._ratio,
                   rotor_speed_inputs=self._rotor_sources)
        return out


def tally_summary(m: MissionTally, axes: Sequence[str] = ("x", "y", "z", "psi"), attitude: bool = True) -> dict:
    """The mission's metrics of the tally ``m`` as JSON-ready values, for the ``axes`` whose errors are
    known and with the tilt when the ``attitude`` is known; non-finite extremes are ``None``."""
    def num(v: float) -> float | None:
        return v if math.isfinite(v) else None

    errors = dict(zip(("x", "y", "z", "psi"), (m.max_err_x, m.max_err_y, m.max_err_z, m.max_err_psi), strict=True))
    squares = dict(zip(("x", "y", "z", "psi"), (m.sum_sq_x, m.sum_sq_y, m.sum_sq_z, m.sum_sq_psi), strict=True))
    return {
        "max_abs_error": {axis: num(errors[axis]) for axis in axes} if axes else None,
        "rms_error": {axis: num(math.sqrt(squares[axis] / m.samples)) if m.samples else None for axis in axes}
        if axes else None,
        "max_tilt_deg": (tilt_of_cos(m.min_cos_tilt) if m.min_cos_tilt <= 1.0 else 0.0) if attitude else None,
        "rotor_speed_sq_min_rpm2": num(m.sq_min),
        "rotor_speed_sq_max_rpm2": num(m.sq_max),
        "clipped_samples": int(m.clipped),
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

    def __init__(self, columns: Sequence[str], max_tilt_deg: float = MAX_TILT_DEG, box: float = BOX,
                 drivers: Mapping[str, tuple[str, float, float]] | None = None) -> None:
        self.metrics = MissionMetrics(columns, max_tilt_deg, box, drivers=drivers)
        self.max_tilt_deg, self.box = max_tilt_deg, box

    def update(self, t: float, row: Sequence[float]) -> str | None:
        """Account for the sample at ``t`` [s]; why the run must end as diverged, or ``None``."""
        code, value = self.metrics.update(t, row)
        if code == TILT_CODE:
            return tilt_message(value, self.max_tilt_deg, t)
        if code == BOX_CODE:
            return box_message(value, self.box, t)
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

    max_tilt_deg: float = MAX_TILT_DEG
    box: float = BOX
    name: str = "mission"
    metrics: ClassVar[tuple[Metric, ...]] = (
        Metric("max_abs_error_x", ("max_abs_error", "x"), "max |e_x| [mm]", 1e3),
        Metric("max_abs_error_y", ("max_abs_error", "y"), "max |e_y| [mm]", 1e3),
        Metric("max_abs_error_z", ("max_abs_error", "z"), "max |e_z| [mm]", 1e3),
        Metric("max_abs_error_psi", ("max_abs_error", "psi")),
        Metric("rms_error_x", ("rms_error", "x"), "RMS e_x [mm]", 1e3),
        Metric("rms_error_y", ("rms_error", "y"), "RMS e_y [mm]", 1e3),
        Metric("rms_error_z", ("rms_error", "z"), "RMS e_z [mm]", 1e3),
        Metric("max_tilt_deg", ("max_tilt_deg",), "max tilt [deg]"),
        Metric("rotor_speed_sq_min_rpm2", ("rotor_speed_sq_min_rpm2",)),
        Metric("rotor_speed_sq_max_rpm2", ("rotor_speed_sq_max_rpm2",)),
        Metric("clipped_samples", ("clipped_samples",)),
    )
    """What a sweep tabulates of the mission's section (and plots, those with a label)."""

    def attach(self, columns: Sequence[str],
               drivers: Mapping[str, tuple[str, float, float]] | None = None) -> MissionObserver | None:
        """The observer when ``columns`` carry the quadrotor's signals, else ``None``."""
        if not any(c in _SIGNALS for c in columns):
            return None
        return MissionObserver(columns, self.max_tilt_deg, self.box, drivers)

    def plots(self, results: Path, out_dir: Path) -> list[Path]:
        """The figures ``quadfmu simulate`` draws of a run's ``results`` into ``out_dir`` (:meth:`cosim.Run.plot`)."""
        from .plots import plot_run  # matplotlib, imported where a figure is asked for

        return plot_run(results, out_dir)


MISSION = MissionGuards()  # the default guards (mission_kernel.MAX_TILT_DEG, BOX)
