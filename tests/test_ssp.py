"""SSP 1.0 files: what export writes is schema-valid, readable by fmpy, and reads back the same."""

from __future__ import annotations

import re
import shutil
import zipfile

import pytest
from fmpy.ssp.ssd import read_ssd, validate_tree
from lxml import etree

from cosim import read_ssp, write_ssp
from cosim.errors import SspError
from cosim.quadrotor import quadrotor_system


@pytest.fixture
def exported(built_fmus, tmp_path):
    return write_ssp(quadrotor_system(built_fmus), tmp_path / "quadrotor.ssp")


def test_export_is_schema_valid_and_self_contained(exported, tmp_path):
    with zipfile.ZipFile(exported) as zf:
        names = set(zf.namelist())
        zf.extractall(tmp_path / "x")
    assert {"SystemStructure.ssd", "resources/plant.fmu", "resources/controller.fmu", "resources/trajectory.fmu",
            "resources/wind.fmu", "resources/plant.ssv", "resources/controller.ssv", "resources/trajectory.ssv",
            "resources/wind.ssv"} <= names
    validate_tree(etree.parse(str(tmp_path / "x" / "SystemStructure.ssd")).getroot(),
                  "SystemStructureDescription.xsd")
    for comp in ("plant", "controller", "trajectory", "wind"):
        validate_tree(etree.parse(str(tmp_path / "x" / "resources" / f"{comp}.ssv")).getroot(),
                      "SystemStructureParameterValues.xsd")
    ssd = read_ssd(str(exported))  # fmpy reads it too
    assert {e.name for e in ssd.system.elements} == {"plant", "controller", "trajectory", "wind"}
    assert len(ssd.system.connections) == 31


def test_round_trip(built_fmus, exported):
    original = quadrotor_system(built_fmus)
    system, extracted = read_ssp(exported)
    try:
        assert system.name == "quadrotor" and (system.start, system.stop, system.step) == (0.0, 70.0, 0.001)
        assert system.connections == original.connections
        for name, comp in original.components.items():
            assert system.components[name].parameters == comp.parameters
            assert system.components[name].source.is_file()
        assert system.components["plant"].parameters["m"] == 0.8
        assert system.components["plant"].parameters["flap_omega"] == "rms"
        assert system.components["plant"].parameters["flap_on"] is True
    finally:
        shutil.rmtree(extracted)


def test_bad_system_files(tmp_path):
    with pytest.raises(SspError, match="no such file"):
        read_ssp(tmp_path / "none.ssp")
    (tmp_path / "bad.ssd").write_text("<nonsense")
    with pytest.raises(SspError, match="cannot read the system structure"):
        read_ssp(tmp_path / "bad.ssd")
    (tmp_path / "other.ssd").write_text("<root/>")
    with pytest.raises(SspError, match="not an SSP system structure description"):
        read_ssp(tmp_path / "other.ssd")
    with zipfile.ZipFile(tmp_path / "evil.ssp", "w") as zf:
        zf.writestr("../escape.txt", "x")
    with pytest.raises(SspError, match=r"refused: the archive entry '\.\./escape\.txt' is a path with '\.\.'"):
        read_ssp(tmp_path / "evil.ssp")
    assert not (tmp_path.parent / "escape.txt").exists()


def _with_source(ssp, out, new_source, extra=None):
    """A copy of ``ssp`` whose plant component runs ``new_source``, and ``extra`` entries added."""
    with zipfile.ZipFile(ssp) as zin, zipfile.ZipFile(out, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == "SystemStructure.ssd":
                text = data.decode()
                data = text.replace('source="resources/plant.fmu"', f'source="{new_source}"', 1).encode()
            zout.writestr(info, data)
        for info, data in extra or []:
            zout.writestr(info, data)
    return out


@pytest.mark.parametrize("kind", ["dotdot", "absolute", "symlink entry", "link to outside"])
def test_an_archive_cannot_run_code_from_outside(built_fmus, exported, tmp_path, kind):
    outside = built_fmus["plant"].resolve()  # a real FMU, so that only the rule can stop it
    if kind == "dotdot":
        ssp = _with_source(exported, tmp_path / "x.ssp", "../" * 12 + str(outside).lstrip("/"))
        expected = "component plant: refused: its source"
    elif kind == "absolute":
        ssp = _with_source(exported, tmp_path / "x.ssp", str(outside))
        expected = f"component plant: refused: its source '{outside}' lies outside the archive"
    else:
        link = zipfile.ZipInfo("resources/link.fmu")
        link.external_attr = (0o120777 << 16)  # a symbolic link entry
        target = str(outside) if kind == "symlink entry" else "../" * 12 + str(outside).lstrip("/")
        ssp = _with_source(exported, tmp_path / "x.ssp", "resources/link.fmu", [(link, target)])
        expected = "refused: the archive entry 'resources/link.fmu' is a symbolic link"
    with pytest.raises(SspError, match=re.escape(expected)):
        read_ssp(ssp)
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "cosim", "simulate", str(ssp), "--stop", "0.01", "--quiet",
                           "--no-plots", "--out", str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "refused" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "out" / "results.csv").exists()  # nothing ran


def test_an_ssd_on_disk_may_use_files_beside_it(built_fmus, exported, tmp_path):
    folder = tmp_path / "system"
    with zipfile.ZipFile(exported) as zf:
        zf.extractall(folder)
    ssd = folder / "SystemStructure.ssd"
    shutil.copy(built_fmus["plant"], tmp_path / "plant elsewhere.fmu")
    ssd.write_text(ssd.read_text().replace('source="resources/plant.fmu"', 'source="../plant elsewhere.fmu"', 1))
    system, extracted = read_ssp(ssd)
    assert extracted is None and system.components["plant"].source == (tmp_path / "plant elsewhere.fmu").resolve()
