"""Every command's exit codes against the README's table: 0 done, 1 a run that did not complete, 2 refused.

The interrupted code (130) is tested where a run can be interrupted (tests/test_master.py, tests/test_sweep.py),
a discarded step in tests/test_simulate_cli.py, ``animate``'s success in tests/test_animate.py.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

OK, RUN_FAILED, REFUSED = 0, 1, 2  # the README's table
FAR = "trajectory.x0=2000"  # a mission that starts beyond the box guard (1000 m): diverged at the first sample


def quadfmu(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=600,
                          cwd=cwd)


@pytest.fixture(scope="module")
def fmu_dir(built_fmus) -> str:
    return str(built_fmus["plant"].parent)


def cases(fmu_dir: str, out: str) -> list[tuple[str, tuple[str, ...], int]]:
    fmus = ("--fmu-dir", fmu_dir)
    run = ("--stop", "0.05", "--no-plots", "--quiet")
    return [
        ("simulate completes", ("simulate", *fmus, *run, "--out", f"{out}/s0"), OK),
        ("simulate diverges", ("simulate", *fmus, *run, "--set", FAR, "--out", f"{out}/s1"), RUN_FAILED),
        ("simulate refuses a bad value", ("simulate", *fmus, *run, "--set", "plant.m=-1", "--out", f"{out}/s2"),
         REFUSED),
        ("simulate refuses a missing file", ("simulate", f"{out}/none.ssp", *run, "--out", f"{out}/s3"), REFUSED),
        ("reference completes", ("reference", "--stop", "0.1", "--no-plots", "--out", f"{out}/r0"), OK),
        ("reference diverges", ("reference", "--stop", "0.1", "--no-plots", "--set", FAR, "--out", f"{out}/r1"),
         RUN_FAILED),
        ("reference refuses a bad value", ("reference", "--stop", "0.1", "--set", "plant.m=-1", "--out", f"{out}/r2"),
         REFUSED),
        ("sweep ends whatever its runs did", ("sweep", *fmus, "--param", "trajectory.x0=0,2000", "--stop", "0.05",
                                              "--quiet", "--out", f"{out}/w0"), OK),
        ("sweep --strict stops on a failed run", ("sweep", *fmus, "--param", "trajectory.x0=0,2000", "--stop", "0.05",
                                                  "--quiet", "--strict", "--out", f"{out}/w1"), RUN_FAILED),
        ("sweep refuses an unknown parameter", ("sweep", *fmus, "--param", "plant.nope=1,2", "--stop", "0.05",
                                                "--quiet", "--out", f"{out}/w2"), REFUSED),
        ("build builds", ("build", "--out", f"{out}/b0", "wind"), OK),
        ("build refuses an unknown component", ("build", "--out", f"{out}/b1", "rotor"), REFUSED),
        ("check works", ("check", f"{fmu_dir}/wind.fmu"), OK),
        ("check refuses a missing FMU", ("check", f"{out}/none.fmu"), REFUSED),
        ("export-ssp writes", ("export-ssp", *fmus, f"{out}/x0.ssp"), OK),
        ("export-ssp refuses an unknown component's rate", ("export-ssp", *fmus, "--rate", "rotor=0.01",
                                                            f"{out}/x1.ssp"), REFUSED),
        # an option is taken by its whole name only: this is no --fmu-dir (which would build FMUs into "plant=...")
        ("export-ssp refuses an option it does not have", ("export-ssp", "--fmu", f"plant={out}/none.fmu",
                                                           f"{out}/x2.ssp"), REFUSED),
        ("params lists", ("params", "wind"), OK),
        ("params refuses an unknown component", ("params", "rotor"), REFUSED),
        ("linearize writes", ("linearize", "--what", "plant", "--out", f"{out}/l0"), OK),
        ("linearize refuses an unknown operating point", ("linearize", "--at", "upside-down", "--out", f"{out}/l1"),
         REFUSED),
        ("animate refuses a folder without results", ("animate", f"{out}/none"), REFUSED),
    ]


def test_every_command_exits_as_the_table_says(fmu_dir, tmp_path):
    wrong = []
    for label, args, code in cases(fmu_dir, str(tmp_path)):
        proc = quadfmu(*args, cwd=tmp_path)
        if proc.returncode != code:
            wrong.append(f"{label}: exit {proc.returncode}, expected {code}: {proc.stderr.strip()[-300:]}")
    assert not wrong, "\n".join(wrong)
