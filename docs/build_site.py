"""Build the documentation site: the guide, the executed notebooks, the API and CLI reference, the video.

Usage::

    .venv/bin/pip install -e ".[docs]" && .venv/bin/python docs/build_site.py [--out build/site]

Assembles a staging folder (docs/site/ for the configuration, the front page and the reference
pages; docs/*.md as the guide; the notebooks of examples/; the paper's mission flown once and drawn
by ``cosim.quadrotor.animate``), then runs Sphinx on it: myst-nb executes every notebook, autodoc
reads the docstrings, sphinx-argparse the command line. ``QUADFMU_NOTEBOOK_STOP`` (seconds)
shortens the notebooks' missions and the video's, as in the tests. Prints the site's front page.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS, SITE, EXAMPLES = ROOT / "docs", ROOT / "docs" / "site", ROOT / "examples"
NOTEBOOK_ORDER = ("paper_mission", "adaptation", "linearization_hover", "swapping_components", "own_controller",
                  "robustness_sweep")


def _notebooks() -> list[str]:
    found = sorted(p.stem for p in EXAMPLES.glob("*.ipynb"))
    return [n for n in NOTEBOOK_ORDER if n in found] + [n for n in found if n not in NOTEBOOK_ORDER]


def _flight(static: Path, stop: float | None, work: Path) -> str:
    """Fly the mission, draw it; the front page's markup for the video (or the GIF without ffmpeg)."""
    from cosim import RunOptions, simulate
    from cosim.quadrotor import MISSION, default_fmus, quadrotor_system
    from cosim.quadrotor.animate import animate_run

    run = work / "mission"
    summary = simulate(quadrotor_system(default_fmus(report=lambda line: print(line, file=sys.stderr))), run,
                       RunOptions(stop=stop, observers=(MISSION,)))
    if summary["status"] != "completed":
        raise SystemExit(f"build_site: the mission did not complete: {summary['status']}: {summary['message']}")
    try:
        import imageio_ffmpeg
    except ImportError:
        animate_run(run, static / "flight.gif", gif=True, fps=10)
        return '<img src="_static/flight.gif" alt="the paper\'s mission in 3D" width="640">'
    video = animate_run(run, static / "flight.mp4")
    subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error", "-ss",
                    f"{summary['t_end'] / 2:.2f}", "-i", str(video), "-frames:v", "1", str(static / "flight.png")],
                   check=True)
    return ('<video controls width="800" poster="_static/flight.png" preload="metadata">\n'
            '  <source src="_static/flight.mp4" type="video/mp4">\n'
            '  <img src="_static/flight.png" alt="the paper\'s mission in 3D">\n</video>')


def stage(folder: Path, stop: float | None) -> Path:
    """The Sphinx source folder: configuration, front page, guide, notebooks, reference, video."""
    for page in SITE.iterdir():
        if page.is_file():
            shutil.copy2(page, folder / page.name)
    shutil.copytree(DOCS, folder / "guide", ignore=shutil.ignore_patterns("site", "build_site.py", "__pycache__"))
    (folder / "notebooks").mkdir()
    for name in _notebooks():
        shutil.copy2(EXAMPLES / f"{name}.ipynb", folder / "notebooks" / f"{name}.ipynb")
    static = folder / "_static"
    static.mkdir()
    media = _flight(static, stop, folder.parent / "work")
    index = folder / "index.md"
    index.write_text(index.read_text(encoding="utf-8").replace("FLIGHT_MEDIA", media)
                     .replace("NOTEBOOKS", "\n".join(f"notebooks/{n}" for n in _notebooks())), encoding="utf-8")
    return folder


def build(out: Path, stop: float | None = None) -> Path:
    """Stage and build the site into ``out``; returns its front page."""
    with tempfile.TemporaryDirectory(prefix="quadfmu-site-") as tmp:
        source = Path(tmp) / "source"
        source.mkdir()
        (Path(tmp) / "work").mkdir()
        stage(source, stop)
        env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}  # the kernels draw inline
        proc = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", "-j", "1", str(source), str(out)],
                              env=env, cwd=tmp)
        if proc.returncode != 0:
            raise SystemExit(f"build_site: sphinx-build failed (exit {proc.returncode}); its messages are above")
    return out / "index.html"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "build" / "site", help="the site's folder (default "
                        "build/site)")
    args = parser.parse_args()
    stop = os.environ.get("QUADFMU_NOTEBOOK_STOP")
    t0 = time.perf_counter()
    front = build(args.out.resolve(), float(stop) if stop else None)
    pages = len(list(args.out.rglob("*.html")))
    print(f"site: {front} ({pages} pages, {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
