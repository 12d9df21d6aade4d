"""The FMUs in independent FMI tools: fmpy's validator, the fmu-manipulation-toolbox checker,
and the libcosim co-simulation engine (through libcosimpy) flying the closed loop."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

HOSTS = Path(__file__).resolve().parent / "hosts"
BIN = Path(sys.executable).parent


@pytest.fixture(params=[2, 3], ids=["fmi2", "fmi3"])
def fmus_of_each_version(request):
    """The project's FMUs as FMI 2.0, then as FMI 3.0: ``(version, paths)``."""
    return request.param, request.getfixturevalue("built_fmus" if request.param == 2 else "built_fmus3")


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_fmpy_validate_command(fmus_of_each_version, name):
    _, fmus = fmus_of_each_version
    proc = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmus[name])],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "No problems found" in proc.stdout


@pytest.mark.parametrize("name", ["plant", "controller", "trajectory"])
def test_fmu_manipulation_toolbox_checker(fmus_of_each_version, name):
    """fmutool checks the model description against the schema of its FMI version, then its semantics."""
    version, fmus = fmus_of_each_version
    fmutool = shutil.which("fmutool", path=str(BIN)) or shutil.which("fmutool")
    assert fmutool, "fmutool comes with the test extras (fmu-manipulation-toolbox)"
    proc = subprocess.run([fmutool, "-input", str(fmus[name]), "-check"],
                          capture_output=True, text=True, timeout=300)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    assert f"This FMU seems to be compliant with FMI-{version}.0." in out
    assert f"No semantic error against the FMI-{version} standard." in out
    assert "ERROR" not in out and "WARNING" not in out


def test_libcosim_flies_the_closed_loop(built_fmus):
    folder = built_fmus["plant"].parent
    proc = subprocess.run([sys.executable, str(HOSTS / "libcosim_loop.py"), str(folder), "15", "0.002"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["ok"] and result["time"] == pytest.approx(15.0)
    # libcosim's count of each FMU's variables equals fmpy's reading of the model description
    from fmpy import read_model_description

    assert result["variables"] == {n: len(read_model_description(str(p)).modelVariables) for n, p in built_fmus.items()}
    assert max(abs(e) for e in result["errors"]) < 0.02  # tracking mid-circle, as in the reference run
    assert result["position"][2] == pytest.approx(4.0, abs=0.02)


def test_pythonfmu_deploy_finds_the_requirements(built_fmus):
    pythonfmu = shutil.which("pythonfmu", path=str(BIN)) or shutil.which("pythonfmu")
    assert pythonfmu
    proc = subprocess.run([pythonfmu, "deploy", "-f", str(built_fmus["trajectory"])],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "Collecting" not in proc.stdout  # the FMU needs nothing but the standard library
