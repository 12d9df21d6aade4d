"""Plots of a sweep: each metric against each parameter, and histograms for sampled parameters."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..observe.protocol import Metric

__all__ = ["plot_sweep"]


def _number(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _margins(fig: Figure, left: float, right: float, top: float, bottom: float, **space: float) -> None:
    """Margins in inches (fixed, for labels of known length): ``tight_layout`` would draw the figure
    once more to measure them, which costs as much as drawing it."""
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=left / w, right=1.0 - right / w, top=1.0 - top / h, bottom=bottom / h, **space)


def plot_sweep(rows: list[dict], names: list[str], sampled: set[str], out_dir: Path,
               metrics: Sequence[Metric] = ()) -> list[Path]:
    """Write the plots into ``out_dir``: each of the ``metrics`` that has a label against each parameter, and the
    histograms of those metrics over the runs when parameters are sampled; returns the files written."""
    written: list[Path] = []
    plotted = [(m.name, m.label, m.scale) for m in metrics if m.label]
    if not plotted:
        return written
    ok = [r for r in rows if r["status"] == "completed"]
    failed = [r for r in rows if r["status"] != "completed"]
    for name in names:
        x_ok = np.array([_number(r.get(name)) for r in ok])
        if not np.isfinite(x_ok).any() or len(set(x_ok[np.isfinite(x_ok)])) < 2:
            continue
        fig = Figure(figsize=(7, 2.0 * len(plotted)))
        axes = fig.subplots(len(plotted), 1, sharex=True)
        for ax, (metric, label, scale) in zip(axes, plotted, strict=True):
            y = np.array([_number(r[metric]) for r in ok]) * scale
            order = np.argsort(x_ok)
            style = "o" if name in sampled or len(names) > 1 else "o-"
            ax.plot(x_ok[order], y[order], style, ms=4, label="completed")
            if failed:
                xf = [_number(r.get(name)) for r in failed]
                ax.plot(xf, [ax.get_ylim()[1]] * len(xf), "rx", label="failed")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].set_title(f"Metrics against {name}" + (f" ({len(failed)} failed)" if failed else ""))
        axes[-1].set_xlabel(name)
        if failed:
            axes[0].legend(fontsize=8)
        _margins(fig, left=0.95, right=0.2, top=0.35, bottom=0.5, hspace=0.15)
        path = out_dir / f"metrics_vs_{name.replace('.', '_')}.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    if sampled and ok:
        fig = Figure(figsize=(3.2 * len(plotted), 3))
        axes = fig.subplots(1, len(plotted))
        for ax, (metric, label, scale) in zip(axes, plotted, strict=True):
            y = np.array([_number(r[metric]) for r in ok]) * scale
            ax.hist(y[np.isfinite(y)], bins=min(30, max(5, len(y) // 5)))
            ax.set_xlabel(label)
            ax.grid(alpha=0.3)
        axes[0].set_ylabel("runs")
        fig.suptitle(f"{len(ok)} completed runs" + (f", {len(failed)} failed" if failed else ""))
        _margins(fig, left=0.6, right=0.15, top=0.45, bottom=0.55, wspace=0.3)
        path = out_dir / "histograms.png"
        fig.savefig(path, dpi=110)
        written.append(path)
    return written
