"""Every notebook in examples/ runs end to end (headless, a shorter mission)."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
STOP = {"robustness_sweep.ipynb": "5"}  # 18 missions: the climb's first half is enough to run them all


@pytest.mark.slow
@pytest.mark.parametrize("notebook", sorted(p.name for p in EXAMPLES.glob("*.ipynb")))
def test_notebook_runs(notebook, tmp_path, monkeypatch):
    monkeypatch.setenv("QUADFMU_NOTEBOOK_STOP", STOP.get(notebook, "10"))
    monkeypatch.setenv("QUADFMU_NOTEBOOK_WORKERS", "2")
    monkeypatch.setenv("QUADFMU_NOTEBOOK_DRAWS", "300")  # vehicles per gain set for the batch engine
    monkeypatch.setenv("QUADFMU_NOTEBOOK_SEEDS", "20")  # vehicles hovering in turbulence
    monkeypatch.setenv("QUADFMU_NOTEBOOK_HOVER", "20")  # [s] each
    monkeypatch.setenv("QUADFMU_NOTEBOOK_MISSION_SEEDS", "3")  # turbulence seeds per level and gain set
    nb = nbformat.read(EXAMPLES / notebook, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any(o.get("data", {}).get("image/png") for o in outputs), "the notebook draws its figure"
