"""Shared fixtures: default parameters and a central-difference Jacobian."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from fmus.core.params import ControllerParams, MissionParams, PlantParams

HOVER_RPM = 1254.8965  # docs/model.md §2.5, sqrt(m g / (4 Cf))
FMUSIM = Path(__file__).resolve().parents[2] / "shared" / "tools" / "fmusim" / "fmusim"
LONGEST_FIRST = ("test_windows_package.py", "test_docs_site.py", "test_batch.py", "test_sweep.py",
                 "test_windows_fmus.py", "test_bundled_python.py", "test_master.py", "test_system_fmu.py",
                 "test_native_hosts.py")
"""The files that take over a minute on a 2-core machine, longest first (2026-12-21): the test processes
take whole files in the order collected (``--dist loadfile --no-loadscope-reorder``), and the longest
files first let them end together; by the number of tests, the site's three came last and ran alone."""


FAST = ("test_layout.py", "test_controller.py", "test_slaves.py", "test_engine.py", "test_trajectory.py",
        "test_params.py", "test_plant.py", "test_spline_stdlib.py", "test_platforms.py", "test_integrators.py",
        "test_rotation_mixer.py", "test_summary.py", "test_properties.py", "test_algorithms.py", "test_lint.py",
        "test_checks.py", "test_bundle.py", "test_result.py")
"""The fast tier, ``pytest -m "not slow"``: the files that build no FMU in bulk, fly no mission and start no
wine, compiler, numba, Sphinx or browser (the core, the slaves in-process, the engine on its fakes, the checks,
the layout). Every other file is marked ``slow``, a new one too until it is listed here. Measured 2026-12-25:
337 of 707 tests in 26 to 31 s with three processes on the 2-core machine."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The files of :data:`LONGEST_FIRST` first, in that order; the others after them as collected. Every test
    outside :data:`FAST` is marked ``slow``."""
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: collection order within a rank
    for item in items:
        if item.path.name not in FAST:
            item.add_marker(pytest.mark.slow)


IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


def needs_in_ci(what: str) -> None:
    """Skip for want of ``what``, or fail under CI=true, where every tool must be there (``.ci/run`` installs them)."""
    if IN_CI:
        pytest.fail(f"the Windows tests must run in CI: {what}")
    pytest.skip(what)


@pytest.fixture(scope="module")
def wine():
    """wine with its prefix made and its server started, for the Windows C host and the Windows Pythons; the
    Windows binaries need mingw-w64 or zig (skipped where either is missing, but required in CI)."""
    from builders import native
    from builders.platforms import WINDOWS
    from cosim.wine import find_wine

    if native.compiler(WINDOWS) is None:
        needs_in_ci(f"no mingw-w64 ({native.MINGW_HINT})")
    found = find_wine()
    if found is None:
        needs_in_ci("wine is not installed (Debian: apt-get install wine wine64)")
    found.start()
    return found


@pytest.fixture(scope="session")
def fmusim() -> Path:
    """The reference FMI host beside the repository (skipped where it is missing, but required in CI)."""
    if FMUSIM.is_file() and os.access(FMUSIM, os.X_OK):
        return FMUSIM
    if os.environ.get("CI"):
        pytest.fail(f"fmusim is required in CI and is not at {FMUSIM}")
    pytest.skip(f"fmusim is not at {FMUSIM} (it comes with the project's shared tools, beside the repository)")


@pytest.fixture
def plant_params() -> PlantParams:
    return PlantParams()


@pytest.fixture
def controller_params() -> ControllerParams:
    return ControllerParams()


@pytest.fixture
def mission_params() -> MissionParams:
    return MissionParams()


def jacobian(f, x0, rel=1e-6, abs_=1e-6) -> np.ndarray:
    """Central differences of ``f`` (sequence -> sequence) at ``x0``, step scaled to each entry."""
    x0 = np.asarray(x0, dtype=float)
    f0 = np.asarray(f(x0.tolist()), dtype=float)
    jac = np.zeros((f0.size, x0.size))
    for j in range(x0.size):
        h = max(abs_, rel * abs(x0[j]))
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        jac[:, j] = (np.asarray(f(xp.tolist())) - np.asarray(f(xm.tolist()))) / (2.0 * h)
    return jac


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    """The FMU of every component, built once per test session into a temporary folder."""
    from builders.fmu import build_all

    out = tmp_path_factory.mktemp("fmus")
    return {p.stem: p for p in build_all(None, out)}


@pytest.fixture(scope="session")
def built_fmus3(tmp_path_factory):
    """The FMU of every component built as FMI 3.0 with pythonfmu3, once per test session."""
    from builders.fmu import build_all

    out = tmp_path_factory.mktemp("fmus3")
    return {p.stem: p for p in build_all(None, out, fmi=3)}


@pytest.fixture(scope="session")
def c_fmus(tmp_path_factory):
    """The hand-written C test FMUs (motor, fault), compiled once per session."""
    from .c_fmus import build_c_fmu

    out = tmp_path_factory.mktemp("c_fmus")
    return {n: build_c_fmu(n, out) for n in ("motor", "fault")}


@pytest.fixture(scope="session")
def mission_reference(tmp_path_factory):
    """The paper's 70 s mission flown by the monolithic reference (RK4 at 1 ms, rows every 10 ms):
    ``(summary, folder)``. Computed once for the suite (about 10 s)."""
    from cosim.quadrotor import run_reference
    from fmus.core.closed_loop import ClosedLoop
    from fmus.core.trajectory import Mission

    out = tmp_path_factory.mktemp("mission-reference")
    summary = run_reference(ClosedLoop(PlantParams(), ControllerParams(), Mission()), out, method="rk4", step=1e-3,
                            output_interval=0.01)
    return summary, out
