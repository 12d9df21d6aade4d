"""A fleet of vehicles for the batch engine: their parameters as arrays, their ends as the FMU route's summaries.

A vehicle is a mapping ``{"comp.param": value}`` over the four components of the default system,
``plant``, ``controller``, ``trajectory`` and ``wind``, with the values as the FMUs take them (text or
numbers). :func:`supports` tells what the batch engine can vary: every field of the four
parameter classes, each component's ``max_step`` and the ``<state>_start`` values of the plant and
the controller, and the trajectory's ``waypoints`` table (a vehicle flies it instead of the mission,
as the FMU does).

:class:`Fleet` holds the arrays :func:`cosim.batch.kernel.fly` reads, one row per vehicle, built
from the same parameter classes and the same ``constants`` functions as the FMUs
(:mod:`fmus.core`). :func:`summaries` turns what the kernel wrote into the summaries that
``quadfmu sweep`` puts into ``runs.csv`` (:func:`cosim.sweeps.runs.result_values`), with the
messages of the FMU route.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from fmus.core import controller, plant, wind
from fmus.core.fields import field_names, with_changes
from fmus.core.integrators import MAX_STEP, not_finite_after_step, step_failed, substeps
from fmus.core.layout import CONTROLLER_STATE, PLANT_OUTPUTS, PLANT_STATE
from fmus.core.params import ControllerParams, MissionParams, PlantParams
from fmus.core.trajectory import Mission, WaypointTrajectory
from fmus.core.wind import WindParams

from ..errors import FmiError, FmiStatus
from ..observe.guard import non_finite_message
from ..quadrotor.mission import box_message, tally_summary, tilt_message
from ..quadrotor.mission_kernel import MissionTally
from .kernel import (
    BOX,
    CONTROLLER_FAILED,
    METRICS,
    NON_FINITE,
    PLANT_FAILED,
    ROW,
    ROW_PARTS,
    ROW_SLICES,
    SINGULAR,
    SINGULAR_CODE,
    TILT,
    VALUE,
)

__all__ = ["COLUMNS", "NO_WAYPOINTS", "Fleet", "summaries", "supports"]

_CLASSES = {"plant": PlantParams, "controller": ControllerParams, "trajectory": MissionParams, "wind": WindParams}
_STATES = {"plant": PLANT_STATE, "controller": CONTROLLER_STATE}
_INTERVALS = 5  # of an s-curve spline, at most
_DEFAULTS = {c: cls() for c, cls in _CLASSES.items()}
_WAYPOINTS = "waypoints"  # the trajectory's table: a vehicle with one flies it, not the mission
NO_WAYPOINTS = -1
"""``wl`` of a vehicle that flies the mission."""

COLUMNS = tuple(prefix + n for prefix, layout in ROW_PARTS.values() for n in layout.names)
"""The watched outputs of the default system in the order of a run's sample (the rows of ``rows``)."""
assert len(COLUMNS) == ROW


def supports(name: str) -> bool:
    """Whether the batch engine can set ``comp.param`` per vehicle."""
    comp, _, par = name.partition(".")
    if comp not in _CLASSES:
        return False
    if par in field_names(_CLASSES[comp]) or (comp, par) == ("trajectory", _WAYPOINTS):
        return True
    return comp in _STATES and (par == "max_step" or (par.endswith("_start")
                                                       and par.removesuffix("_start") in _STATES[comp].names))


def _spline_rows(spline, width: int) -> tuple[list[float], list[list[float]], int]:
    breaks = spline.breaks + [spline.breaks[-1]] * (width + 1 - len(spline.breaks))
    coeffs = [list(c) for c in spline.coeffs] + [[0.0] * 4] * (width - len(spline.coeffs))
    return breaks, coeffs, spline.last


def _component(comp: str, values: Mapping[str, object], made: dict[tuple, dict], h: float) -> dict[str, object]:
    """A component's part of a vehicle's rows, from its parameter values (made once per distinct values) for
    the communication step ``h`` [s]."""
    cls = _CLASSES[comp]
    fields = field_names(cls)
    changes = {k: (str(v).lower() if isinstance(v, bool) else str(v)) for k, v in values.items() if k in fields}
    table = str(values.get(_WAYPOINTS, "")) if comp == "trajectory" else ""
    key = (comp, tuple(sorted(changes.items())), table)
    part = made.get(key)
    if part is None:
        params = with_changes(_DEFAULTS[comp], changes)
        if comp == "plant":
            part = {"pc": plant.constants(params).values()}
        elif comp == "controller":
            part = {"cc": controller.constants(params).values()}
        elif comp == "wind":
            part = {"wc": wind.constants(params, h).values()}
        else:
            part = _trajectory(params, table)
        made[key] = part
    return part


def _trajectory(params: MissionParams, table: str) -> dict[str, object]:
    """The trajectory's part of a vehicle's rows: the mission's splines, and the waypoint table's when it has one
    (the mission's rows are then the default's, unread)."""
    waypoints = WaypointTrajectory.from_table(table) if table.strip() else None
    mission = Mission(params if waypoints is None else _DEFAULTS["trajectory"])
    part: dict[str, object] = {"geo": mission.geometry.values()}
    for prefix, spline in (("c", mission.climb_spline), ("a", mission.angle_spline)):
        b, c, last = _spline_rows(spline, _INTERVALS)
        part.update({f"{prefix}b": b, f"{prefix}cf": c, f"{prefix}l": last})
    if waypoints is None:
        part.update(wb=[], wcf=[], wl=NO_WAYPOINTS)
    else:
        part.update(wb=waypoints.breaks, wcf=waypoints.coeffs, wl=waypoints.last)
    return part


def _padded(breaks: list[list[float]], coeffs: list[list[list[tuple]]]) -> tuple[np.ndarray, np.ndarray]:
    """The waypoint splines of every vehicle in arrays of one width: breaks repeated at the end, zero
    coefficients beyond the last interval (never read: :func:`~fmus.core.trajectory.cubic_at` stops at it)."""
    width = max([len(b) - 1 for b in breaks] + [1])
    wb = np.array([b + [b[-1] if b else 0.0] * (width + 1 - len(b)) for b in breaks], dtype=np.float64)
    wcf = np.zeros((len(coeffs), 4, width, 4))
    for i, axes in enumerate(coeffs):
        for a, rows in enumerate(axes):
            if rows:
                wcf[i, a, :len(rows)] = rows
    return wb.reshape(len(breaks), width + 1), wcf


@dataclass
class Fleet:
    """The arrays of :func:`cosim.batch.kernel.fly`, one row per vehicle (see its parameters)."""

    pc: np.ndarray
    cc: np.ndarray
    wc: np.ndarray
    geo: np.ndarray
    cb: np.ndarray
    ccf: np.ndarray
    cl: np.ndarray
    ab: np.ndarray
    acf: np.ndarray
    al: np.ndarray
    wb: np.ndarray
    wcf: np.ndarray
    wl: np.ndarray
    xp0: np.ndarray
    xc0: np.ndarray
    nsp: np.ndarray
    nsc: np.ndarray

    @classmethod
    def of(cls, vehicles: Sequence[Mapping[str, object]], h: float) -> Fleet:
        """The fleet of ``vehicles`` for the communication step ``h`` [s].

        Raises
        ------
        ValueError
            A value the parameter classes refuse (the class's message), naming the vehicle's index.
        """
        rows: dict[str, list] = {k: [] for k in cls.__dataclass_fields__}
        made: dict[tuple, dict] = {}  # (component, its changes) -> what its rows hold: vehicles share them
        for n, vehicle in enumerate(vehicles):
            split: dict[str, dict[str, object]] = {c: {} for c in _CLASSES}
            for name, value in vehicle.items():
                comp, _, par = name.partition(".")
                split[comp][par] = value
            try:
                parts = [_component(c, split[c], made, h) for c in _CLASSES]
            except (KeyError, ValueError) as exc:
                raise ValueError(f"vehicle {n}: {exc.args[0] if exc.args else exc}") from None
            for part in parts:
                for key, value in part.items():
                    rows[key].append(value)
            for comp, key in (("plant", "xp0"), ("controller", "xc0")):
                rows[key].append([float(split[comp].get(f"{s}_start", 0.0)) for s in _STATES[comp].names])
            for comp, key in (("plant", "nsp"), ("controller", "nsc")):
                rows[key].append(substeps(h, float(split[comp].get("max_step", MAX_STEP)))[0])
        ints = {"cl", "al", "wl", "nsp", "nsc"}
        wb, wcf = _padded(rows.pop("wb"), rows.pop("wcf"))
        return cls(wb=wb, wcf=wcf, **{k: np.asarray(v, dtype=np.int64 if k in ints else np.float64)
                                      for k, v in rows.items()})


    def missions(self) -> tuple[np.ndarray, np.ndarray]:
        """The first vehicle of each distinct mission, and each vehicle's index among those."""
        n = self.geo.shape[0]
        keys = np.concatenate([a.reshape(n, -1).astype(np.float64) for a in
                               (self.geo, self.cb, self.ccf, self.cl, self.ab, self.acf, self.al, self.wb,
                                self.wcf, self.wl)], axis=1)
        _, first, index = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        return first, index.reshape(n).astype(np.int64)


DISCARD = FmiStatus.DISCARD


def _failed_step(code: int, t: float, row: np.ndarray, detail: np.ndarray) -> str:
    """The FMU route's message for a step that a component could not complete (its ``do_step`` returned false:
    ``fmi2Discard``)."""
    comp = "plant" if code == PLANT_FAILED else "controller"
    if code == SINGULAR:
        why = step_failed(t, ZeroDivisionError(controller.singular_message(int(detail[SINGULAR_CODE]),
                                                                           float(detail[VALUE]))))
    else:
        names, values = ((PLANT_STATE.names + PLANT_OUTPUTS.names,
                          np.concatenate([row[ROW_SLICES["plant_state"]], row[ROW_SLICES["plant_outputs"]]]))
                         if code == PLANT_FAILED else
                         (CONTROLLER_STATE.names, row[ROW_SLICES["controller_derivatives"]]))
        why = not_finite_after_step(t, [n for n, v in zip(names, values, strict=True) if not math.isfinite(v)])
    return str(FmiError(comp, "fmi2DoStep", DISCARD, t, f"{comp}: {why}"))


def summaries(status: np.ndarray, kend: np.ndarray, detail: np.ndarray, metrics: np.ndarray, rows: np.ndarray,
              t0: float, h: float, max_tilt_deg: float, box: float) -> list[dict]:
    """The summary of each vehicle's run, as the FMU route's (status, message, ``t_end``, ``mission``)."""
    out = []
    for i in range(status.shape[0]):
        code, k = int(status[i]), int(kend[i])
        t = t0 + k * h
        summary = {"status": "completed", "message": "", "t_end": t}
        if code == NON_FINITE:
            bad = [c for c, v in zip(COLUMNS, rows[i], strict=True) if not math.isfinite(v)]
            summary.update(status="diverged", message=non_finite_message(t, bad))
        elif code == TILT:
            summary.update(status="diverged", message=tilt_message(float(detail[i, VALUE]), max_tilt_deg, t))
        elif code == BOX:
            summary.update(status="diverged", message=box_message(float(detail[i, VALUE]), box, t))
        elif code in (PLANT_FAILED, SINGULAR, CONTROLLER_FAILED):
            summary.update(status="discarded", message=_failed_step(code, t, rows[i], detail[i]))
        summary["mission"] = tally_summary(MissionTally(*(float(v) for v in metrics[i])))
        out.append(summary)
    assert metrics.shape[1] == len(METRICS)
    return out
