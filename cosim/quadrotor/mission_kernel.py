"""The mission's metrics and guards for one sample: one kernel for the FMU route and the batch engine.

:func:`mission_sample` takes the newest sample's values and the running :class:`MissionTally` and
returns the new tally and whether a guard ended the run. :class:`~cosim.quadrotor.mission.MissionObserver`
calls it from Python with the values it finds by name in a run's watched outputs; the batch engine
compiles this very function (:mod:`cosim.batch.compiled`) and calls it in its loop. The guards'
defaults are :data:`MAX_TILT_DEG` and :data:`BOX`, here and nowhere else.
"""

from __future__ import annotations

import math

from fmus.core.records import record

__all__ = ["BOX", "BOX_CODE", "KERNELS", "MAX_TILT_DEG", "TILT_CODE", "MissionTally", "extremes", "initial_tally",
           "mission_sample", "worse"]

MAX_TILT_DEG = 80.0
"""The tilt guard's default: a tilt beyond this [deg] ends a run as diverged."""
BOX = 1000.0
"""The box guard's default: a position beyond this [m] from the origin along an axis ends a run as diverged."""
TILT_CODE, BOX_CODE = 1, 2
"""What :func:`mission_sample` returns when the tilt or the box guard ends the run (0: neither)."""

MissionTally = record("MissionTally", ("max_err_x", "max_err_y", "max_err_z", "max_err_psi", "min_cos_tilt",
                                       "sq_min", "sq_max", "clipped", "samples", "sum_sq_x", "sum_sq_y", "sum_sq_z",
                                       "sum_sq_psi"), """The running extremes of a mission.

The largest absolute tracking errors [m, m, m, rad] (NaN, once seen, stays), the smallest
``cos(phi) cos(theta)`` (the largest tilt), the range of the squared rotor speeds [rpm2], the number
of samples with a rotor clipped or saturated, the number of samples, and the sums of the squared
tracking errors [m2, m2, m2, rad2] (their RMS over the run).""", __name__)


# ------------------------------------------------------------------------------------------------ kernels
def initial_tally() -> MissionTally:
    """The tally before the first sample."""
    return MissionTally(0.0, 0.0, 0.0, 0.0, math.inf, math.inf, -math.inf, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def worse(largest: float, e: float) -> float:
    """The running largest error after ``e``: a NaN, once seen, stays."""
    return e if (e > largest or e != e) else largest


def extremes(a: float, b: float, c: float, d: float) -> tuple[float, float]:
    """The smallest and the largest of four values, as ``min`` and ``max`` of them in this order."""
    lo = hi = a
    for v in (b, c, d):
        if v < lo:
            lo = v
        if v > hi:
            hi = v
    return lo, hi


def mission_sample(m: MissionTally, e_x: float, e_y: float, e_z: float, e_psi: float, cos_tilt: float,
                   sq_lo: float, sq_hi: float, clip: float, extent: float, cos_bound: float, max_tilt_deg: float,
                   box: float) -> tuple[int, float, MissionTally]:
    """Account for one sample; ``(code, value, tally)``.

    Parameters
    ----------
    m : MissionTally
        The tally before this sample.
    e_x, e_y, e_z, e_psi : float
        Tracking errors [m, m, m, rad].
    cos_tilt : float
        ``cos(phi) cos(theta)`` of the attitude (1 when unknown).
    sq_lo, sq_hi : float
        Smallest and largest squared rotor speed [rpm2] (``inf`` and ``-inf`` when unknown).
    clip : float
        More than 0 when a rotor speed was clipped or saturated.
    extent : float
        Largest absolute world coordinate of the vehicle [m] (``-inf`` when unknown).
    cos_bound : float
        :func:`~cosim.quadrotor.mission.tilt_bound` of ``max_tilt_deg``: at or above it the tilt is within.
    max_tilt_deg, box : float
        The guards: tilt [deg] and half-width of the box [m].

    Returns
    -------
    code : int
        0, or :data:`TILT_CODE` or :data:`BOX_CODE` when that guard ends the run.
    value : float
        The tilt [deg] or the extent [m] that ended it.
    tally : MissionTally
        The tally after this sample.
    """
    m = MissionTally(worse(m.max_err_x, abs(e_x)), worse(m.max_err_y, abs(e_y)), worse(m.max_err_z, abs(e_z)),
                     worse(m.max_err_psi, abs(e_psi)), cos_tilt if cos_tilt < m.min_cos_tilt else m.min_cos_tilt,
                     sq_lo if sq_lo < m.sq_min else m.sq_min, sq_hi if sq_hi > m.sq_max else m.sq_max,
                     m.clipped + 1.0 if clip > 0.0 else m.clipped, m.samples + 1.0, m.sum_sq_x + e_x * e_x,
                     m.sum_sq_y + e_y * e_y, m.sum_sq_z + e_z * e_z, m.sum_sq_psi + e_psi * e_psi)
    if cos_tilt < cos_bound:  # near or past the limit: only then is the angle computed
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))
        if tilt > max_tilt_deg:
            return TILT_CODE, tilt, m
    if extent > box:
        return BOX_CODE, extent, m
    return 0, 0.0, m


KERNELS = (initial_tally, worse, extremes, mission_sample)
"""The mission's kernels, callees before callers (what :mod:`cosim.batch.compiled` takes)."""
