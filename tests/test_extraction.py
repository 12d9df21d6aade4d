"""One extraction per FMU file per process: folders shared by digest, exclusive slots, and a flat RSS."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from cosim.errors import ArchiveError
from cosim.fmi.archive import ExtractionCache

ROOT = Path(__file__).resolve().parents[1]


def _archive(path: Path, text: str) -> Path:
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("modelDescription.xml", text)
        zf.writestr("resources/data.txt", text)
    return path


def test_the_same_bytes_share_one_folder_and_new_bytes_get_their_own(tmp_path):
    cache = ExtractionCache(tmp_path / "cache")
    a = _archive(tmp_path / "a.fmu", "one")
    copy = tmp_path / "copy.fmu"
    shutil.copy(a, copy)
    first, second, third = cache.lease(a, "a"), cache.lease(a, "a"), cache.lease(copy, "copy")
    assert first.folder == second.folder == third.folder and cache.extractions() == 1
    assert (first.folder / "resources" / "data.txt").read_text() == "one"
    _archive(a, "two")  # the file changed: its digest, and so its folder
    changed = cache.lease(a, "a")
    assert changed.folder != first.folder and (changed.folder / "resources" / "data.txt").read_text() == "two"
    assert cache.extractions() == 2


def test_an_exclusive_lease_takes_a_slot_no_live_instance_holds_and_slots_are_reused(tmp_path):
    cache = ExtractionCache(tmp_path / "cache")
    fmu = _archive(tmp_path / "once.fmu", "x")
    one, two = cache.lease(fmu, "one", exclusive=True), cache.lease(fmu, "two", exclusive=True)
    assert one.folder != two.folder
    cache.release(two)
    assert cache.lease(fmu, "three", exclusive=True).folder == two.folder
    assert cache.extractions() == 2


def test_an_unsafe_archive_is_refused_and_leaves_nothing(tmp_path):
    cache = ExtractionCache(tmp_path / "cache")
    bad = tmp_path / "bad.fmu"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("../escape.txt", "x")
    with pytest.raises(ArchiveError, match=r"is a path with '\.\.'"):
        cache.lease(bad, "bad")
    assert list((tmp_path / "cache").iterdir()) == [] and cache.extractions() == 0
    assert not (tmp_path / "escape.txt").exists()


RSS = """
import json, os, sys, tempfile
from pathlib import Path
from cosim import RunOptions, simulate
from cosim.fmi.archive import EXTRACTIONS
from cosim.quadrotor import quadrotor_system

fmus = {n: Path(sys.argv[1]) / f"{n}.fmu" for n in ("plant", "controller", "trajectory", "wind")}
out = Path(tempfile.mkdtemp())
marks = {}
for i in range(1, 201):
    s = simulate(quadrotor_system(fmus), out, RunOptions(stop=0.01, step=1e-3, output_interval=0.01))
    assert s["status"] == "completed", s
    if i in (20, 200):
        marks[i] = int(open("/proc/self/statm").read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
print(json.dumps({"rss": marks, "extractions": EXTRACTIONS.extractions()}))
"""


@pytest.mark.slow
def test_rss_stays_flat_over_200_simulations_in_one_process(built_fmus, tmp_path):
    """Each fresh extraction of a pythonfmu binary used to map one more copy (0.96 MB per simulate() of
    the three FMUs, measured); with one extraction per file the process stays within a few MB."""
    proc = subprocess.run([sys.executable, "-c", RSS, str(built_fmus["plant"].parent)], capture_output=True,
                          text=True, timeout=600, cwd=ROOT, env={"TMPDIR": str(tmp_path), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr
    found = json.loads(proc.stdout.strip().splitlines()[-1])
    assert found["extractions"] == 4  # one per FMU
    growth = found["rss"]["200"] - found["rss"]["20"]
    assert growth < 10 * 2**20, f"RSS grew {growth / 2**20:.1f} MB over 180 simulate() calls"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith("quadfmu-fmus-")] == []  # removed at exit
