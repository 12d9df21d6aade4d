"""The run summary's keys come from one dataclass; a sweep's metric columns from the observers it is given."""

from __future__ import annotations

import json

from cosim import GENERIC_FIELDS
from cosim.engine.summary import RunSummary
from cosim.observe.protocol import Metric, metrics_of
from cosim.quadrotor import MISSION
from cosim.sweeps.runs import COLUMNS, columns, result_values

from .fakes import instantiated
from .test_engine import LINK, counter, execute, follower


def test_summary_json_lists_the_dataclass_fields_in_order_with_the_sections_in_their_place(tmp_path):
    s = RunSummary("completed", "", None, "gauss-seidel", 0.1, {"a": 0.1}, 3, 0.3, sections={"mine": {"k": 1}},
                   step_loop_wall_time_s=0.5, rows=4, wall_time_s=1.0)
    s.write(tmp_path / "summary.json")
    keys = list(json.loads((tmp_path / "summary.json").read_text()))
    assert keys == ["status", "message", "failed_component", "algorithm", "step", "rates", "steps", "t_end", "mine",
                    "step_loop_wall_time_s", "rows", "results", "fmus", "parameters", "warnings", "notes",
                    "wall_time_s"]
    assert set(keys) - {"mine"} <= set(GENERIC_FIELDS) and "sections" not in GENERIC_FIELDS


def test_a_run_reports_its_summary_as_the_dataclass_has_it(tmp_path):
    s, _, _ = execute(instantiated(counter(), follower()), LINK, tmp_path, 0.3, 0.1, output_interval=0.1)
    assert list(s)[:8] == list(GENERIC_FIELDS[:8]) and "step_control" not in s and "loops" not in s
    assert (s["status"], s["steps"], s["rows"]) == ("completed", 3, 4)


def test_a_sweep_tabulates_the_metrics_its_observers_declare_and_no_other():
    assert columns(()) == COLUMNS == ("status", "message", "t_end")
    assert columns((MISSION,)) == COLUMNS + (
        "max_abs_error_x", "max_abs_error_y", "max_abs_error_z", "max_abs_error_psi", "rms_error_x", "rms_error_y",
        "rms_error_z", "max_tilt_deg", "rotor_speed_sq_min_rpm2", "rotor_speed_sq_max_rpm2", "clipped_samples")
    summary = {"status": "diverged", "message": "tilt", "t_end": 1.5,
               "mission": {"max_abs_error": {"x": 0.25, "y": None, "z": 1e-3, "psi": 0.0},
                           "rms_error": {"x": 0.125, "y": None, "z": 5e-4, "psi": 0.0}, "max_tilt_deg": 81.0,
                           "rotor_speed_sq_min_rpm2": 0.0, "rotor_speed_sq_max_rpm2": 4e6, "clipped_samples": 2}}
    assert result_values(summary, (MISSION,)) == ["diverged", "tilt", "1.5", "0.25", "", "0.001", "0.0", "0.125", "",
                                                  "0.0005", "81.0", "0.0", "4000000.0", 2]
    assert result_values(summary) == ["diverged", "tilt", "1.5"]
    assert Metric("a", ("x", "y")).value({"x": {"y": 3}}) == 3 and Metric("a", ("x", "y")).value({"x": None}) is None
    assert metrics_of(object()) == ()
