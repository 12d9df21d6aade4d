"""Draw the paper's mission (climb, circle, hover) from the spline reference.

Usage::

    python examples/plot_mission.py [OUT.png]

Writes ``docs/figures/mission.png`` by default: the 3D path with the spline knots marked, and
the desired position, speed and acceleration against time.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from fmus.core.trajectory import Mission


def main(out: Path) -> Path:
    m = Mission()
    t = np.linspace(0.0, m.duration, 7001)
    ref = np.array([m.reference(s) for s in t])
    knots = np.array([m.reference(s) for s in m.knots])
    fig = Figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.plot(ref[:, 0], ref[:, 3], ref[:, 6], "C0")
    ax.plot(knots[:, 0], knots[:, 3], knots[:, 6], "ko", ms=3, label="spline knots")
    cx, cy = m.params.centre
    ax.plot([cx], [cy], [m.params.climb_height], "C3x", label="circle centre")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="Mission path")
    ax.legend(loc="upper left", fontsize=8)
    speed = np.linalg.norm(ref[:, [1, 4, 7]], axis=1)
    acc = np.linalg.norm(ref[:, [2, 5, 8]], axis=1)
    axes = [fig.add_subplot(3, 2, k) for k in (2, 4, 6)]
    for name, col in (("x_d", 0), ("y_d", 3), ("z_d", 6)):
        axes[0].plot(t, ref[:, col], label=name)
    axes[0].set_ylabel("position [m]")
    axes[0].legend(fontsize=8, ncol=3)
    axes[1].plot(t, speed, "C0")
    axes[1].set_ylabel("speed [m/s]")
    axes[2].plot(t, acc, "C1")
    axes[2].set_ylabel("|accel| [m/s2]")
    axes[2].set_xlabel("time [s]")
    for a in axes:
        a.grid(alpha=0.3)
        for k in (m.params.climb_time, m.params.climb_time + m.params.circle_time):
            a.axvline(k, color="k", lw=0.6, ls=":")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


if __name__ == "__main__":
    default = Path(__file__).resolve().parents[1] / "docs" / "figures" / "mission.png"
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else default
    print(main(target))
