"""A flight as a video, from a run's ``results.csv``: the vehicle in 3D, its rotors and thrust, the paths.

Each frame shows the vehicle at its position and attitude (body frame, the four arms of the X
layout of docs/model.md §1, rotor discs coloured by rotor speed), the thrust vector of each rotor
tilted by the blade flapping (the direction of the plant's force model, ``(beta cos alpha + beta_perp
sin alpha, beta sin alpha - beta_perp cos alpha, 1)`` in the body frame, tilt exaggerated as the
legend says, length by the square of the rotor speed), the reference path and the flown trail,
a clock and the tracking error. The frames are sampled from the recorded rows (linear
interpolation) at ``fps`` frames per second of video, ``speed`` seconds of flight per second of
video: real time by default.

An MP4 is encoded by the ffmpeg that imageio-ffmpeg bundles; a GIF (``gif=True``) needs only Pillow.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from fmus.core.rotation import rotation

from ..errors import UsageError
from ..observe.recorder import read_float_columns

__all__ = ["ARM", "TILT_GAIN", "animate_run", "frame_times"]

ARM = 0.5  # m, the plant's default arm l (drawn to scale)
ROTOR_RADIUS = 0.12  # m, as drawn (the blade radius r is 0.1 m)
TILT_GAIN = 20.0  # the flapping tilt as drawn: the angles are a few hundredths of a radian
# rotor k (1..4): front left, front right, rear right, rear left (docs/model.md §1), on the diagonals
# (body x forward, y to the left, z up)
ROTOR_ANGLES = (math.radians(45.0), math.radians(-45.0), math.radians(-135.0), math.radians(135.0))
REQUIRED = ("time", "plant.x", "plant.y", "plant.z", "plant.phi", "plant.theta", "plant.psi")


def frame_times(t0: float, t1: float, speed: float, fps: float) -> np.ndarray:
    """The flight time of each frame: ``t0 + k * speed / fps`` up to ``t1`` [s]."""
    if not speed > 0.0 or not fps > 0.0:
        raise UsageError(f"--speed {speed!r} and --fps {fps!r} must be > 0")
    n = math.floor((t1 - t0) * fps / speed + 1e-9) + 1
    return t0 + np.arange(n) * (speed / fps)


def _columns(run_dir: Path) -> dict[str, np.ndarray]:
    results = Path(run_dir) / "results.csv"
    if not results.is_file():
        raise UsageError(f"{run_dir}: no results.csv (give the folder of a run, e.g. results/mission)")
    c = read_float_columns(results)
    missing = [n for n in REQUIRED if n not in c]
    if missing:
        raise UsageError(f"{results}: the animation needs {', '.join(missing)}, which the run did not record")
    if len(c["time"]) < 2:
        raise UsageError(f"{results}: {len(c['time'])} row(s); the animation needs at least two")
    return c


def _sampled(c: dict[str, np.ndarray], times: np.ndarray) -> dict[str, np.ndarray]:
    t = c["time"]
    return {n: np.interp(times, t, v) for n, v in c.items() if n != "time" and np.issubdtype(v.dtype, np.number)}


class _Scene:
    """The figure and its artists, updated frame by frame."""

    def __init__(self, c: dict[str, np.ndarray], size: tuple[float, float], dpi: int) -> None:
        self.fig = Figure(figsize=size, dpi=dpi)
        FigureCanvasAgg(self.fig)  # draws into memory, whatever backend pyplot has
        self.ax = self.fig.add_axes((0.0, 0.22, 1.0, 0.78), projection="3d")
        self.err_ax = self.fig.add_axes((0.1, 0.06, 0.85, 0.13))
        ax = self.ax
        pad = ARM * 2.0
        self.has_ref = all(f"trajectory.{q}_d" in c for q in "xyz")
        paths = [np.stack([c[f"plant.{q}"] for q in "xyz"])]
        if self.has_ref:
            paths.append(np.stack([c[f"trajectory.{q}_d"] for q in "xyz"]))
        points = np.concatenate(paths, axis=1)
        lo, hi = points.min(axis=1) - pad, points.max(axis=1) + pad
        span = float(np.max(hi - lo))
        centre = (lo + hi) / 2.0
        ax.set_xlim(centre[0] - span / 2, centre[0] + span / 2)
        ax.set_ylim(centre[1] - span / 2, centre[1] + span / 2)
        ax.set_zlim(max(lo[2], centre[2] - span / 2), max(lo[2], centre[2] - span / 2) + span)
        ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
        if self.has_ref:
            ax.plot(c["trajectory.x_d"], c["trajectory.y_d"], c["trajectory.z_d"], "k:", lw=0.8, label="reference")
        (self.trail,) = ax.plot([], [], [], "C0", lw=1.2, label="flown")
        self.arms = [ax.plot([], [], [], "k", lw=2.0)[0] for _ in range(2)]
        self.body = [ax.plot([], [], [], c, lw=1.5)[0] for c in ("r", "g", "b")]
        self.discs = [ax.plot([], [], [], lw=2.0)[0] for _ in range(4)]
        self.thrust = [ax.plot([], [], [], "m", lw=1.2)[0] for _ in range(4)]
        self.thrust[0].set_label(f"thrust, flapping tilt x{TILT_GAIN:g}")
        ax.legend(loc="upper right", fontsize=7)
        self.clock = self.fig.text(0.02, 0.96, "", fontsize=10, family="monospace")
        self.error = self._error(c)
        self.cmap = colormaps["viridis"]
        speeds = np.concatenate([c[f"controller.omega{k}"] for k in range(1, 5) if f"controller.omega{k}" in c]
                                or [np.zeros(1)])
        self.w_lo, self.w_hi = float(speeds.min()), float(max(speeds.max(), speeds.min() + 1e-9))
        self.w_ref = float(np.median(speeds)) or 1.0
        self.fig.text(0.02, 0.935, f"rotor discs: {self.w_lo:.0f} rpm dark to {self.w_hi:.0f} rpm light", fontsize=7)
        self.moving = [self.trail, *self.arms, *self.body, *self.discs, *self.thrust, self.clock, self.error]
        for artist in self.moving:
            artist.set_animated(True)  # left out of the background, drawn per frame
        self.background = None
        angles = np.linspace(0.0, 2.0 * math.pi, 25)
        self.circle = np.stack([ROTOR_RADIUS * np.cos(angles), ROTOR_RADIUS * np.sin(angles), np.zeros_like(angles)])
        self.hubs = np.array([[ARM * math.cos(a), ARM * math.sin(a), 0.0] for a in ROTOR_ANGLES])

    def _error(self, c: dict[str, np.ndarray]):
        ax, t = self.err_ax, c["time"]
        if self.has_ref:
            e = np.sqrt(sum((c[f"plant.{q}"] - c[f"trajectory.{q}_d"]) ** 2 for q in "xyz"))
            ax.plot(t, e, "C3", lw=1.0)
            ax.set_ylim(0.0, max(float(e.max()) * 1.1, 1e-6))
        ax.set_xlim(t[0], t[-1])
        ax.set_xlabel("t [s]", fontsize=8, labelpad=1)
        ax.set_ylabel("|e| [m]", fontsize=8)
        ax.tick_params(labelsize=7)
        return ax.axvline(t[0], color="k", lw=0.8)

    def draw(self, s: dict[str, np.ndarray], k: int, t: float) -> np.ndarray:
        pos = np.array([s["plant.x"][k], s["plant.y"][k], s["plant.z"][k]])
        R = np.array(rotation(s["plant.phi"][k], s["plant.theta"][k], s["plant.psi"][k])).reshape(3, 3)
        hubs = pos + self.hubs @ R.T
        for line, (a, b) in zip(self.arms, ((0, 2), (1, 3)), strict=True):
            line.set_data_3d(*np.stack([hubs[a], hubs[b]]).T)
        for line, axis in zip(self.body, R.T, strict=True):
            line.set_data_3d(*np.stack([pos, pos + 0.4 * ARM * axis]).T)
        beta, beta_perp, alpha = (s.get(n, np.zeros(k + 1))[k] for n in ("plant.beta", "plant.beta_perp",
                                                                            "plant.alpha"))
        tilt = np.array([TILT_GAIN * (beta * math.cos(alpha) + beta_perp * math.sin(alpha)),
                         TILT_GAIN * (beta * math.sin(alpha) - beta_perp * math.cos(alpha)), 1.0])
        direction = R @ (tilt / np.linalg.norm(tilt))
        for r in range(4):
            w = s.get(f"controller.omega{r + 1}", np.full(k + 1, self.w_ref))[k]
            disc = hubs[r][:, None] + R @ self.circle
            self.discs[r].set_data_3d(*disc)
            self.discs[r].set_color(self.cmap((w - self.w_lo) / (self.w_hi - self.w_lo)))
            length = 0.6 * ARM * (w / self.w_ref) ** 2
            self.thrust[r].set_data_3d(*np.stack([hubs[r], hubs[r] + length * direction]).T)
        upto = max(k + 1, 2)
        self.trail.set_data_3d(s["plant.x"][:upto], s["plant.y"][:upto], s["plant.z"][:upto])
        err = ""
        if self.has_ref:
            e = math.sqrt(sum((s[f"plant.{q}"][k] - s[f"trajectory.{q}_d"][k]) ** 2 for q in "xyz"))
            err = f"   |e| = {e * 1000:7.2f} mm" if e >= 1e-3 else f"   |e| = {e * 1e6:7.2f} um"
        self.clock.set_text(f"t = {t:6.2f} s{err}")
        self.error.set_xdata([t, t])
        canvas = self.fig.canvas
        if self.background is None:  # the axes, panes, ticks and the static lines: drawn once
            canvas.draw()
            self.background = canvas.copy_from_bbox(self.fig.bbox)
        canvas.restore_region(self.background)
        for artist in self.moving:
            artist.axes.draw_artist(artist) if artist.axes else self.fig.draw_artist(artist)
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


def animate_run(run_dir: Path, out: Path | None = None, *, speed: float = 1.0, fps: float = 25.0, gif: bool = False,
                size: tuple[float, float] = (8.0, 6.0), dpi: int = 100,
                progress: Callable[[int, int], None] | None = None) -> Path:
    """Write the flight recorded in ``run_dir/results.csv`` as a video; returns its path.

    Parameters
    ----------
    run_dir : Path
        A run's folder (``quadfmu simulate --out``).
    out : Path, optional
        The video to write (default ``run_dir/flight.mp4``, or ``flight.gif``).
    speed : float
        Seconds of flight per second of video (1: real time).
    fps : float
        Frames per second of video.
    gif : bool
        Write an animated GIF with Pillow instead of an MP4 with imageio-ffmpeg's ffmpeg.
    size, dpi : tuple of float, int
        Frame size [in] and resolution [dots per inch] (default 800 x 600 pixels).
    progress : callable, optional
        Called with ``(frames done, frames)`` after each frame.

    Raises
    ------
    UsageError
        No results, a column the animation needs, bad speed or rate, or no ffmpeg for an MP4.
    """
    run_dir = Path(run_dir)
    out = Path(out) if out is not None else run_dir / ("flight.gif" if gif else "flight.mp4")
    c = _columns(run_dir)
    times = frame_times(float(c["time"][0]), float(c["time"][-1]), speed, fps)
    s = _sampled(c, times)
    scene = _Scene(c, size, dpi)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.partial{out.suffix}")
    frames = (scene.draw(s, k, float(t)) for k, t in enumerate(times))
    try:
        (_write_gif if gif else _write_mp4)(partial, frames, fps, len(times), progress)
        partial.replace(out)
    finally:
        partial.unlink(missing_ok=True)
    return out


def _write_mp4(path: Path, frames, fps: float, total: int, progress) -> None:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise UsageError("an MP4 needs imageio-ffmpeg's ffmpeg: pip install imageio-ffmpeg "
                         "(or '.[animate]'), or write a GIF with --gif") from None
    writer = None
    try:
        for k, frame in enumerate(frames, start=1):
            if writer is None:
                height, width = frame.shape[:2]
                writer = imageio_ffmpeg.write_frames(str(path), (width, height), fps=fps, codec="libx264",
                                                     pix_fmt_out="yuv420p", macro_block_size=8, quality=7,
                                                     output_params=["-movflags", "+faststart"])
                writer.send(None)
            writer.send(np.ascontiguousarray(frame))
            if progress:
                progress(k, total)
    finally:
        if writer is not None:
            writer.close()


def _write_gif(path: Path, frames, fps: float, total: int, progress) -> None:
    from PIL import Image

    images = []
    for k, frame in enumerate(frames, start=1):
        images.append(Image.fromarray(frame).convert("P", palette=Image.Palette.ADAPTIVE, colors=128))
        if progress:
            progress(k, total)
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0)
