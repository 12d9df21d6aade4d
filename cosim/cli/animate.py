"""``quadfmu animate``: a run's flight as an MP4 (or a GIF) of the vehicle in 3D."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .common import EXIT_OK

__all__ = ["add", "animation_arguments", "run", "write_animation"]


def animation_arguments(p: argparse.ArgumentParser) -> None:
    """How a flight becomes a video (shared by animate and simulate --animate)."""
    p.add_argument("--speed", type=float, default=1.0, help="seconds of flight per second of video (default 1: "
                   "real time)")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second of video (default 25)")
    p.add_argument("--gif", action="store_true", help="an animated GIF (Pillow) instead of an MP4 (imageio-ffmpeg)")


def add(sub: argparse._SubParsersAction) -> None:
    anim = sub.add_parser(
        "animate", help="a run's flight as a video: the vehicle in 3D, rotors, thrust, paths, clock, error",
        description="Writes the flight recorded in RUN_DIR/results.csv (a `quadfmu simulate` run) as an MP4, "
                    "with imageio-ffmpeg's bundled ffmpeg, or as a GIF with --gif: the vehicle in 3D with its "
                    "body frame, arms and rotors coloured by rotor speed, the flapping-tilted thrust vectors, the "
                    "reference path and the flown trail, a clock and the tracking error. Real time by default.")
    anim.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="the folder of a run (its --out)")
    anim.add_argument("--out", type=Path, default=None, help="the video (default RUN_DIR/flight.mp4, or .gif)")
    animation_arguments(anim)
    anim.set_defaults(func=run, paths={"out": ("file", "--out")})


def write_animation(run_dir: Path, out: Path | None, args: argparse.Namespace, command: str) -> Path:
    """Render the animation with a progress bar on standard error; prints its path and time."""
    from tqdm import tqdm

    from ..quadrotor.animate import animate_run

    t0 = time.perf_counter()
    with tqdm(desc="animation", unit="frame", disable=getattr(args, "quiet", False) or not sys.stderr.isatty(),
              leave=False) as bar:
        def progress(done: int, total: int) -> None:
            bar.total = total
            bar.update(done - bar.n)

        path = animate_run(run_dir, out, speed=args.speed, fps=args.fps, gif=args.gif, progress=progress)
    print(f"animation: {path} ({path.stat().st_size / 1e6:.2f} MB, {time.perf_counter() - t0:.1f} s to render)")
    return path


def run(args: argparse.Namespace) -> int:
    write_animation(args.run_dir, args.out, args, "animate")
    return EXIT_OK
