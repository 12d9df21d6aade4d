"""What a sweep runs: grids and random samples of ``component.parameter`` values, and the plan of runs.

The plan is the Cartesian product of the grid parameters (``plant.m=0.6:1.0:9`` for 9 values
from 0.6 to 1.0, or ``a,b,c``), each point with ``runs`` random draws of the sampled parameters
(``plant.A1c=uniform:0:3``) from a generator seeded with ``seed``: the same specification gives
the same runs.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..errors import OptionsError, SweepError
from ..system.settings import split_setting

__all__ = ["DISTRIBUTIONS", "parse_grid", "parse_sample", "plan"]

DISTRIBUTIONS = {
    "uniform": lambda rng, a, b: rng.uniform(a, b),
    "normal": lambda rng, mu, sigma: rng.normal(mu, sigma),
    "loguniform": lambda rng, a, b: float(np.exp(rng.uniform(np.log(a), np.log(b)))),
}


def _name(spec: str, flag: str) -> tuple[str, str]:
    try:
        comp, par, rhs = split_setting(spec, flag, "VALUES", allow_empty=False)
    except OptionsError as exc:
        raise SweepError(str(exc)) from None
    return f"{comp}.{par}", rhs


def parse_grid(spec: str) -> tuple[str, list[str]]:
    """``comp.par=start:stop:count`` (evenly spaced, ends included) or ``comp.par=a,b,c``.

    A range of whole numbers written as such (``wind.seed=1:200:200``) gives whole numbers, as an Integer
    parameter takes them; any other range gives floats."""
    name, rhs = _name(spec, "--param")
    if ":" in rhs:
        parts = rhs.split(":")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except (ValueError, IndexError):
            raise SweepError(f"--param {spec!r}: expected start:stop:count with a whole count") from None
        if len(parts) != 3 or count < 1:
            raise SweepError(f"--param {spec!r}: expected start:stop:count with count >= 1")
        values = np.linspace(start, stop, count)
        if parts[0].strip().lstrip("+-").isdigit() and parts[1].strip().lstrip("+-").isdigit() and all(
                float(v).is_integer() for v in values):
            return name, [str(int(v)) for v in values]
        return name, [repr(float(v)) for v in values]
    return name, [v.strip() for v in rhs.split(",") if v.strip()]


def parse_sample(spec: str) -> tuple[str, str, tuple[float, float]]:
    """``comp.par=uniform:lo:hi``, ``normal:mean:sd`` or ``loguniform:lo:hi``."""
    name, rhs = _name(spec, "--sample")
    parts = rhs.split(":")
    if len(parts) != 3 or parts[0] not in DISTRIBUTIONS:
        raise SweepError(f"--sample {spec!r}: expected DIST:a:b with DIST one of {', '.join(DISTRIBUTIONS)}")
    try:
        a, b = float(parts[1]), float(parts[2])
    except ValueError:
        raise SweepError(f"--sample {spec!r}: {parts[1]!r} and {parts[2]!r} must be numbers") from None
    if parts[0] == "loguniform" and not 0 < a < b:
        raise SweepError(f"--sample {spec!r}: loguniform needs 0 < lo < hi")
    return name, parts[0], (a, b)


def plan(grid: list[tuple[str, list[str]]], samples: list[tuple[str, str, tuple[float, float]]],
         runs: int = 1, seed: int = 0) -> list[dict[str, str]]:
    """The settings of every run: grid points in order, each with ``runs`` draws of the samples."""
    names = [n for n, _ in grid]
    points = [dict(zip(names, values, strict=True)) for values in itertools.product(*(v for _, v in grid))]
    if not samples:
        return points
    rng = np.random.default_rng(seed)
    out = []
    for point in points:
        for _ in range(runs):
            draw = dict(point)
            for name, dist, (a, b) in samples:
                draw[name] = repr(float(DISTRIBUTIONS[dist](rng, a, b)))
            out.append(draw)
    return out
