"""PNG plots of a run from its ``results.csv``: path, tracking, errors, attitude, rotors, flapping, wind.

Each plot is drawn only when its columns are in the file, so runs of other component sets
get the plots that apply to them (and the wind's only when it blows). A results file with none of
the mission's plots gets one figure per component instead (``signals_<component>.png``): each
recorded numeric output against time (Real, Integer, Boolean; strings and binaries are not plotted),
in a grid of small panels.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..observe.recorder import read_float_columns

__all__ = ["plot_run"]


def _has(cols: dict[str, np.ndarray], *names: str) -> bool:
    return all(n in cols for n in names)


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _path3d(c: dict[str, np.ndarray], out: Path) -> Path:
    fig = Figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(c["trajectory.x_d"], c["trajectory.y_d"], c["trajectory.z_d"], "k--", lw=1, label="desired")
    ax.plot(c["plant.x"], c["plant.y"], c["plant.z"], "C0", lw=1.5, label="flown")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="Path")
    ax.legend()
    return _save(fig, out / "path3d.png")


def _series(c: dict[str, np.ndarray], out: Path, name: str, title: str,
            rows: Sequence[tuple[str, Sequence[tuple[str, str, float]]]]) -> Path:
    t = c["time"]
    fig = Figure(figsize=(9, 2.1 * len(rows)))
    axes = fig.subplots(len(rows), 1, sharex=True, squeeze=False)
    for ax, (ylabel, lines) in zip(axes[:, 0], rows, strict=True):
        for col, label, scale in lines:
            style = "k--" if col.startswith("trajectory.") else "-"
            ax.plot(t, c[col] * scale, style, lw=1.2, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if len(lines) > 1:
            ax.legend(loc="best", fontsize=8)
    axes[0, 0].set_title(title)
    axes[-1, 0].set_xlabel("time [s]")
    return _save(fig, out / name)


def _rotor_sources(summary: Path) -> dict | None:
    """What drives each of the plant's rotor speeds, from a run's ``summary.json`` (the mission's
    ``rotor_speed_inputs``), or ``None`` when the run measured none."""
    try:
        mission = json.loads(summary.read_text(encoding="utf-8")).get("mission") or {}
    except (OSError, ValueError):
        return None
    return mission.get("rotor_speed_inputs")


def plot_run(results: Path, out_dir: Path | None = None) -> list[Path]:
    """Draw the plots of a results file, or of a run's folder (its ``results.csv``), into ``out_dir`` (default the
    folder of the results); returns the files written.

    The squared rotor speeds are those the plant gets, from the outputs that drive its rotor inputs as
    the run's ``summary.json`` beside ``results`` names them.
    """
    results = Path(results)
    if results.is_dir():
        results = results / "results.csv"
    if not results.is_file():
        raise FileNotFoundError(f"{results}: no results file (give a run's results.csv or its folder)")
    c = read_float_columns(results)
    out_dir = Path(out_dir) if out_dir is not None else results.parent
    written: list[Path] = []
    deg = 180.0 / np.pi
    if _has(c, "plant.x", "plant.y", "plant.z", "trajectory.x_d", "trajectory.y_d", "trajectory.z_d"):
        written.append(_path3d(c, out_dir))
    axes = [("x", 1.0, "m"), ("y", 1.0, "m"), ("z", 1.0, "m"), ("psi", deg, "deg")]
    if all(_has(c, f"plant.{a}", f"trajectory.{a}_d") for a, _, _ in axes):
        written.append(_series(c, out_dir, "tracking.png", "Tracking", [
            (f"{a} [{u}]", [(f"trajectory.{a}_d", "desired", s), (f"plant.{a}", "flown", s)])
            for a, s, u in axes]))
    if all(_has(c, f"plant.{a}", f"trajectory.{a}_d") for a, _, _ in axes):  # as the mission measures them
        for a, _, _ in axes:
            c[f"e_{a}"] = c[f"trajectory.{a}_d"] - c[f"plant.{a}"]
        written.append(_series(c, out_dir, "errors.png", "Tracking errors (desired - flown)", [
            (f"e_{a} [{'mm' if u == 'm' else 'deg'}]", [(f"e_{a}", f"e_{a}", 1e3 if u == "m" else s)])
            for a, s, u in axes]))
    if _has(c, "plant.phi", "plant.theta"):
        written.append(_series(c, out_dir, "attitude.png", "Attitude", [
            ("angle [deg]", [("plant.phi", "roll phi", deg), ("plant.theta", "pitch theta", deg)])]))
    sources = _rotor_sources(Path(results).with_name("summary.json"))
    if sources and _has(c, *(src["from"] for src in sources.values())):
        for name, src in sources.items():
            c[f"{name}^2"] = (src["factor"] * c[src["from"]] + src["offset"]) ** 2
        written.append(_series(c, out_dir, "rotors.png", "Squared rotor speeds the plant gets", [
            ("w^2 [1e6 rpm^2]", [(f"{name}^2", f"rotor {i} ({src['from']})", 1e-6)
                                 for i, (name, src) in enumerate(sources.items(), start=1)])]))
    if _has(c, "controller.beta_hat", "plant.beta", "controller.beta_perp_hat", "plant.beta_perp"):
        written.append(_series(c, out_dir, "flapping.png", "Flapping angles: estimated and true", [
            ("beta [deg]", [("plant.beta", "true", deg), ("controller.beta_hat", "estimate", deg)]),
            ("beta_perp [deg]", [("plant.beta_perp", "true", deg),
                                 ("controller.beta_perp_hat", "estimate", deg)])]))
    wind = [f"wind.w_{a}" for a in "xyz"]
    if written and _has(c, *wind) and any(np.any(c[n] != 0.0) for n in wind):
        written.append(_series(c, out_dir, "wind.png", "Wind in the world frame", [
            (f"w_{a} [m/s]", [(f"wind.w_{a}", f"w_{a}", 1.0)]) for a in "xyz"]))
    if not written:
        written = _per_component(c, out_dir)
    return written


def _per_component(c: dict[str, np.ndarray], out: Path) -> list[Path]:
    """One figure per component of every recorded numeric signal against time, up to 4 panels a row
    (text columns, which read as NaN, are left out)."""
    groups: dict[str, list[str]] = {}
    for name in c:
        if name != "time" and not np.isnan(c[name]).all():
            groups.setdefault(name.split(".", 1)[0], []).append(name)
    written = []
    for comp, names in groups.items():
        cols = min(4, len(names))
        rows = -(-len(names) // cols)
        fig = Figure(figsize=(3.2 * cols, 1.9 * rows + 0.6))
        axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
        for ax, name in zip(axes.flat, names, strict=False):
            ax.plot(c["time"], c[name], lw=1.0)
            ax.set_title(name.split(".", 1)[1], fontsize=8)
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
        for ax in list(axes.flat)[len(names):]:
            ax.set_visible(False)
        for ax in axes[-1]:
            ax.set_xlabel("time [s]", fontsize=8)
        fig.suptitle(f"{comp}: outputs", fontsize=10)
        written.append(_save(fig, out / f"signals_{comp}.png"))
    return written
