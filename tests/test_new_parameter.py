"""Adding a parameter to a component is one edit to its parameter class (docs/architecture.md).

On a copy of the project whose ``ControllerParams`` has one more field, and nothing else changed,
the new field reaches: the core's constants record (``c.k_extra`` in the kernels, and the compiled
twin the batch engine reads), the controller FMU's model description (a parameter with its unit and
description), the command line and ``runs.csv`` (a swept column, the runs completed by the FMUs), the
python-control model's parameters, and the batch engine's vehicles.
"""

from __future__ import annotations

import csv
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FIELD = '    k_extra: float = param(0.25, "1/s", "a gain that the tests add", ge=0.0)\n'
ANCHOR = '    filter_zeta: float = param(0.9, "1", "damping ratio of the command filters", gt=0.0)\n'

CHECKS = textwrap.dedent('''
    import sys
    from pathlib import Path
    import fmpy
    from fmus.core import controller
    from fmus.core.params import ControllerParams
    from cosim.batch.fleet import Fleet, supports
    from cosim.quadrotor import linear
    from cosim.quadrotor.build import default_fmus

    c = controller.constants(ControllerParams(k_extra=0.5))
    assert c.k_extra == 0.5 and "k_extra" in controller.ControllerConstants.compiled._fields
    assert linear.controller_system().params["controller.k_extra"] == 0.25
    assert supports("controller.k_extra")
    fleet = Fleet.of([{"controller.k_extra": 0.75}], 1e-3)
    assert fleet.cc[0, controller.ControllerConstants.compiled._fields.index("k_extra")] == 0.75
    fmu = default_fmus(report=lambda _: None)["controller"]
    var = {v.name: v for v in fmpy.read_model_description(str(fmu)).modelVariables}["k_extra"]
    assert (var.causality, var.variability, var.start, var.unit) == ("parameter", "fixed", "0.25", "1/s"), vars(var)
    assert var.description == "a gain that the tests add"
    print("checked")
''')


@pytest.fixture(scope="module")
def copy_with_a_new_field(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("project")
    for package in ("fmus", "builders", "cosim"):
        shutil.copytree(ROOT / package, root / package, ignore=shutil.ignore_patterns("__pycache__"))
    params = root / "fmus" / "core" / "params.py"
    text = params.read_text()
    assert text.count(ANCHOR) == 1
    params.write_text(text.replace(ANCHOR, ANCHOR + FIELD))  # the one edit
    return root


def _run(root: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(root), "XDG_CACHE_HOME": str(root / "cache"),
           "QUADFMU_CACHE": str(root / "cache")}  # the FMUs of the copy, built once for both tests
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)


def test_a_field_added_to_a_parameter_class_reaches_the_core_the_fmu_python_control_and_the_batch_engine(
        copy_with_a_new_field, tmp_path):
    proc = _run(copy_with_a_new_field, "-c", CHECKS, cwd=tmp_path)
    assert proc.returncode == 0 and proc.stdout.strip().endswith("checked"), proc.stderr[-3000:]


def test_a_field_added_to_a_parameter_class_is_swept_by_the_command_line_into_runs_csv(copy_with_a_new_field,
                                                                                       tmp_path):
    proc = _run(copy_with_a_new_field, "-m", "cosim", "sweep", "--param", "controller.k_extra=0.1,0.5",
                "--stop", "0.01", "--workers", "1", "--out", "sweep", "--quiet", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    with open(tmp_path / "sweep" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["controller.k_extra"], r["status"]) for r in rows] == [("0.1", "completed"), ("0.5", "completed")]
