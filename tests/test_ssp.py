"""SSP 1.0 files: what export writes is schema-valid, readable by fmpy, and reads back the same."""

from __future__ import annotations

import shutil
import zipfile

import pytest
from fmpy.ssp.ssd import read_ssd, validate_tree
from lxml import etree

from cosim.defaults import quadrotor_system
from cosim.ssp import SspError, read_ssp, write_ssp


@pytest.fixture
def exported(built_fmus, tmp_path):
    return write_ssp(quadrotor_system(built_fmus), tmp_path / "quadrotor.ssp")


def test_export_is_schema_valid_and_self_contained(exported, tmp_path):
    with zipfile.ZipFile(exported) as zf:
        names = set(zf.namelist())
        zf.extractall(tmp_path / "x")
    assert {"SystemStructure.ssd", "resources/plant.fmu", "resources/controller.fmu", "resources/trajectory.fmu",
            "resources/plant.ssv", "resources/controller.ssv", "resources/trajectory.ssv"} <= names
    validate_tree(etree.parse(str(tmp_path / "x" / "SystemStructure.ssd")).getroot(),
                  "SystemStructureDescription.xsd")
    for comp in ("plant", "controller", "trajectory"):
        validate_tree(etree.parse(str(tmp_path / "x" / "resources" / f"{comp}.ssv")).getroot(),
                      "SystemStructureParameterValues.xsd")
    ssd = read_ssd(str(exported))  # fmpy reads it too
    assert {e.name for e in ssd.system.elements} == {"plant", "controller", "trajectory"}
    assert len(ssd.system.connections) == 28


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
    with pytest.raises(SspError, match="points outside the archive"):
        read_ssp(tmp_path / "evil.ssp")
    assert not (tmp_path.parent / "escape.txt").exists()
