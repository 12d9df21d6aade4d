"""The paper's claims against this implementation: the figures and the numbers of docs/validation.md.

Usage::

    python examples/plot_validation.py [OUT.png] [--runs PAPER_DIR ADAPTIVE_DIR]

Flies the paper's 70 s mission twice by the monolithic reference (RK4 at 1 ms, rows every 10 ms):
with the paper's adaptation gain Γ = 7e-5 and with Γ = 7e-3, where the estimator learns the
flapping angles. ``--runs`` takes two such run folders instead. Writes ``docs/figures/validation.png``
by default and prints, per phase of the mission, what docs/validation.md quotes.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cosim.quadrotor import run_reference
from cosim.quadrotor.phases import columns, mission_phases, phase_table, tilt_deg, y_lag
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission

ADAPTIVE_GAMMA = 7e-3
PAPER_BOUNDS = {"x": 0.05, "y": 0.23, "z": 0.02}  # m, the paper's simulation section


def fly(out: Path, gamma: float | None = None) -> Path:
    """The mission by the reference run into ``out``, at the paper's Γ or at ``gamma``."""
    gains = ControllerParams() if gamma is None else ControllerParams(Gamma1=gamma, Gamma2=gamma)
    summary = run_reference(ClosedLoop(PlantParams(), gains, Mission()), out, step=1e-3, output_interval=0.01)
    if summary["status"] != "completed":
        raise SystemExit(f"plot_validation: the mission at Gamma = {gamma}: {summary['status']}: {summary['message']}")
    return out


def _shade(ax, phases: dict[str, tuple[float, float]], end: float) -> None:
    lo, _ = phases["hover"]
    ax.axvspan(lo, end, color="0.9", zorder=0)
    ax.axvline(phases["circle"][0], color="0.6", lw=0.6)


def draw(paper: dict[str, np.ndarray], adaptive: dict[str, np.ndarray], out: Path) -> Path:
    """The six panels: errors against the paper's bounds, the y lag, tilt, rotor speeds, estimates."""
    t, phases, end = paper["time"], mission_phases(), paper["time"][-1]
    fig = Figure(figsize=(12, 10))
    ax = fig.subplots(3, 2).ravel()
    for k, a in enumerate("xyz"):
        ax[0].plot(t, 1e3 * np.abs(paper[f"trajectory.{a}_d"] - paper[f"plant.{a}"]), f"C{k}", label=f"|e_{a}|")
        if PAPER_BOUNDS[a] < 0.1:
            ax[0].axhline(1e3 * PAPER_BOUNDS[a], color=f"C{k}", ls="--", lw=0.8, label=f"paper, {a}")
    ax[0].set(ylabel="error [mm]", title="Tracking errors (Fig 4.2); the paper's y: 230 mm")
    window = (t >= 8.0) & (t <= 25.0)
    for k, a in enumerate("xy"):
        ax[1].plot(t[window], 1e3 * (paper[f"trajectory.{a}_d"] - paper[f"plant.{a}"])[window], f"C{k}",
                   label=f"e_{a} = {a}_d - {a}")
    ax[1].axvline(phases["circle"][0], color="0.6", lw=0.6)
    ax[1].set(ylabel="error [mm]", title="From t = 10 s the vehicle is behind in y (Fig 4.1)")
    runs = ((paper, "Γ = 7e-5 (paper)"), (adaptive, f"Γ = {ADAPTIVE_GAMMA:g}"))
    for c, label in runs:
        ax[2].plot(c["time"], tilt_deg(c), label=label)
    ax[2].set(ylabel="tilt [deg]", title="Tilt; shaded: the hover (Fig 4.3)")
    sq = np.vstack([paper[f"controller.omega_sq{k}"] for k in range(1, 5)])
    ax[3].plot(t, 1e-6 * sq.min(axis=0), label="smallest of the four")
    ax[3].plot(t, 1e-6 * sq.max(axis=0), label="largest of the four")
    ax[3].set(ylabel="omega^2 [1e6 rpm^2]", ylim=(0, None), title="Squared rotor speeds, all positive (eq 7)")
    ax[4].plot(t, paper["plant.beta"], "k", lw=1, label="beta, the plant's")
    for k, (c, label) in enumerate(runs):
        ax[4].plot(c["time"], c["controller.beta_hat"], f"C{k}--", label=f"beta_hat, {label}")
    ax[4].set(ylabel="[rad]", title="Flapping angle and its estimates (Fig 4.4)")
    for k, (c, label) in enumerate(runs):
        for angle, style in (("beta", "-"), ("beta_perp", ":")):
            ax[5].plot(c["time"], np.abs(c[f"controller.{angle}_hat"] - c[f"plant.{angle}"]), f"C{k}{style}",
                       label=f"{angle}, {label}")
    ax[5].set(ylabel="|estimate - true| [rad]", title="Estimate errors; shaded: the hover (Fig 4.4)")
    for a in ax:
        if a is not ax[1]:
            _shade(a, phases, end)
        a.set_xlabel("time [s]")
        a.legend(fontsize=7)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=90)
    return out


def report(paper: dict[str, np.ndarray], adaptive: dict[str, np.ndarray]) -> str:
    """The numbers docs/validation.md quotes, per phase and gain."""
    lines = []
    for label, c in (("Gamma = 7e-5 (paper)", paper), (f"Gamma = {ADAPTIVE_GAMMA:g}", adaptive)):
        lines.append(f"{label}:")
        for phase, row in phase_table(c).items():
            lines.append(f"  {phase:7s} " + " ".join(f"{k} {v:.3g}" for k, v in row.items()))
        lag = y_lag(c)
        lines.append("  y lag: " + " ".join(f"{k} {v:.3g}" for k, v in lag.items()))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(__file__).resolve().parents[1] / "docs" / "figures" / "validation.png"
    ap.add_argument("out", nargs="?", type=Path, default=default)
    ap.add_argument("--runs", nargs=2, type=Path, metavar=("PAPER_DIR", "ADAPTIVE_DIR"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="quadfmu-validation-") as tmp:
        folders = args.runs or (fly(Path(tmp) / "paper"), fly(Path(tmp) / "adaptive", ADAPTIVE_GAMMA))
        paper, adaptive = (columns(f) for f in folders)
        print(report(paper, adaptive))
        print(f"figure: {draw(paper, adaptive, args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
