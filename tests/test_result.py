"""What a run gives back (cosim.engine.result.Run): the summary as it was, with the folder, the columns by name,
the observers' sections by attribute and their figures."""

from __future__ import annotations

import json
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from cosim import Run

SUMMARY = {"status": "completed", "t_end": 0.02, "results": "results.csv", "rows": 3,
           "mission": {"max_tilt_deg": 1.5, "max_abs_error": {"x": 0.01, "z": 0.002}}}


@dataclass(frozen=True)
class Drawer:
    name: str = "drawer"

    def plots(self, results: Path, out_dir: Path) -> list[Path]:
        out = out_dir / "figure.txt"
        out.write_text(results.read_text(encoding="utf-8").splitlines()[0], encoding="utf-8")
        return [out]


def _run(tmp_path: Path, observers=()) -> Run:
    (tmp_path / "results.csv").write_text("time,plant.z,plant.x\n0,0,1\n0.01,0.5,1\n0.02,1.0,1\n", encoding="utf-8")
    return Run(SUMMARY, tmp_path / "." / "", observers)


def test_a_run_reads_as_its_summary_and_gives_its_columns_by_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    run = Run(SUMMARY, Path("."))  # a relative folder is made absolute
    (tmp_path / "results.csv").write_text("time,plant.z\n0,0\n0.5,2\n", encoding="utf-8")
    assert run == SUMMARY and run["status"] == "completed" and json.loads(json.dumps(run)) == SUMMARY
    assert run.folder == tmp_path.resolve() and run.results == tmp_path.resolve() / "results.csv"
    assert run.results.is_absolute() and run.summary_file.name == "summary.json"
    np.testing.assert_array_equal(run.column("plant.z"), [0.0, 2.0])
    np.testing.assert_array_equal(run.time, [0.0, 0.5])
    assert run.columns == ["time", "plant.z"]
    with pytest.raises(KeyError, match=r"no column 'plant\.zz'; did you mean plant\.z\?"):
        run.column("plant.zz")


def test_an_observers_section_reads_by_attribute(tmp_path):
    run = _run(tmp_path)
    assert run.mission.max_tilt_deg == 1.5 and run.mission.max_abs_error.z == 0.002
    assert run.mission.max_abs_error["x"] == 0.01
    with pytest.raises(AttributeError, match=r"no section of this run's summary 'misson'; did you mean mission\?"):
        run.misson  # noqa: B018
    with pytest.raises(AttributeError, match="did you mean max_tilt_deg"):
        run.mission.max_tilt  # noqa: B018


def test_plot_draws_what_the_runs_observers_draw_and_says_when_none_does(tmp_path):
    with pytest.raises(ValueError, match=r"no observer of this run draws figures \(its observers: none\)"):
        _run(tmp_path).plot()
    drawn = _run(tmp_path, (Drawer(),)).plot()
    assert drawn == [tmp_path.resolve() / "figure.txt"] and drawn[0].read_text() == "time,plant.z,plant.x"
    elsewhere = tmp_path / "figures"
    elsewhere.mkdir()
    assert _run(tmp_path, (Drawer(),)).plot(elsewhere) == [elsewhere / "figure.txt"]


def test_a_run_pickles_as_what_it_is_made_of(tmp_path):
    run = _run(tmp_path, (Drawer(),))
    run.column("plant.z")  # the table read is not carried
    back = pickle.loads(pickle.dumps(run))
    assert isinstance(back, Run) and back == run and back.folder == run.folder and back.observers == run.observers
    np.testing.assert_array_equal(back.column("plant.x"), [1.0, 1.0, 1.0])


def test_a_run_that_wrote_no_results_says_so(tmp_path):
    run = Run({"status": "error", "results": "results.csv"}, tmp_path)
    with pytest.raises(FileNotFoundError, match=r"the run wrote no results \(error\)"):
        run.column("time")


def test_a_sweeps_table_gives_the_columns_of_runs_csv_by_name(tmp_path):
    from cosim.sweeps import SweepResult

    runs = tmp_path / "runs.csv"
    runs.write_text("run,plant.m,status,message,t_end,rms_error_z\n0,0.8,completed,,70,0.001\n"
                    "1,0.9,diverged,tilt 81 deg,12.5,0.2\n", encoding="utf-8")
    table = SweepResult(runs, {}, []).table()
    assert list(table) == ["run", "plant.m", "status", "message", "t_end", "rms_error_z"]
    np.testing.assert_array_equal(table["run"], [0, 1])
    np.testing.assert_array_equal(table["plant.m"], [0.8, 0.9])
    assert list(table["status"]) == ["completed", "diverged"] and table["t_end"][1] == 12.5
