"""The paper's claims, one test each, as docs/validation.md lists them: the 70 s mission by the
monolithic reference with the paper's adaptation gain (``mission_reference``) and with Γ = 7e-3, cut
into its phases (``cosim.quadrotor.phases``)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from cosim.quadrotor import run_reference
from cosim.quadrotor.phases import columns, mission_phases, phase_table, y_lag
from fmus.core.closed_loop import ClosedLoop
from fmus.core.params import ControllerParams, PlantParams
from fmus.core.trajectory import Mission

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
LEARNING = 7e-3  # docs/model.md §6: the gain at which the estimate follows the flapping angle


@pytest.fixture(scope="module")
def paper(mission_reference):
    summary, folder = mission_reference
    return summary, folder, phase_table(columns(folder))


@pytest.fixture(scope="module")
def learning(tmp_path_factory):
    """The mission at Γ = 7e-3: RK4 at 2 ms, rows every 20 ms (the hover's oscillation is seen at 50 Hz)."""
    folder = tmp_path_factory.mktemp("learning")
    loop = ClosedLoop(PlantParams(), ControllerParams(Gamma1=LEARNING, Gamma2=LEARNING), Mission())
    summary = run_reference(loop, folder, step=2e-3, output_interval=0.02)
    assert summary["status"] == "completed"
    return summary, folder, phase_table(columns(folder))


def test_the_phases_are_the_missions():
    phases = mission_phases()
    assert phases["climb"] == (0.0, 10.0) and phases["circle"] == (10.0, 60.0) and phases["cruise"] == (15.0, 55.0)
    assert phases["hover"][0] == 60.0


def test_y_is_behind_the_reference_from_ten_seconds_and_errs_most(paper):
    """Paper: 'the response in the y-axis is lagged ... approximately from t = 10 s and has larger tracking
    error'. The climb is straight up, so nothing errs sideways before the circle sets off along +y at 10 s;
    from there y_d - y is positive (behind) for the next 10 s, and y's error is the largest of the three."""
    _, folder, table = paper
    lag = y_lag(columns(folder))
    assert lag["before"] < 1e-12
    assert lag["min_after"] > 0.0 and 15.0 < lag["t_max"] < 20.0
    circle = table["circle"]
    assert circle["e_y"] > max(circle["e_x"], circle["e_z"])
    assert circle["e_y"] == pytest.approx(0.0158, abs=2e-4)  # the paper's 0.23 m is not reproduced (docs)


def test_with_the_papers_gain_the_hover_is_calmer_than_the_cruise(paper):
    """Not reproduced at the printed Γ = 7e-5: the estimate stays near zero, so the hover (no flapping)
    needs almost no tilt and the estimate's error is the true angle, which vanishes in hover."""
    _, _, table = paper
    cruise, hover = table["cruise"], table["hover"]
    assert hover["tilt_deg"] < 0.1 * cruise["tilt_deg"]
    for angle in ("beta", "beta_perp"):
        assert hover[f"{angle}_hat_rms"] < 0.1 * cruise[f"{angle}_hat_rms"]


def test_a_learning_estimator_tilts_more_and_errs_more_in_the_hover(learning):
    """Reproduced at Γ = 7e-3: the estimate learnt in the cruise outlives the flapping in the hover, so the
    controller tilts against a drag that is gone (more than in the cruise), and the estimate errs more."""
    _, _, table = learning
    cruise, hover = table["cruise"], table["hover"]
    assert hover["tilt_deg"] > 1.3 * cruise["tilt_deg"]
    assert cruise["tilt_deg"] == pytest.approx(6.05, abs=0.05)  # the flapping drag's tilt, as at Γ = 7e-5
    for angle in ("beta", "beta_perp"):
        assert hover[f"{angle}_hat_rms"] > cruise[f"{angle}_hat_rms"]
        assert hover[f"{angle}_hat_rms"] > 3 * hover[angle]  # the estimate, not the angle, makes the error


def test_a_learning_estimator_follows_the_flapping_angles(learning):
    """docs/model.md §6: Γ of about 7e-3 makes the estimate follow the flapping angle by 50 s."""
    summary, _, _ = learning
    assert 0.7 < summary["mission"]["flapping_estimate_ratio"]["beta"] < 1.1
    assert summary["mission"]["max_abs_error"]["y"] < 0.23 and summary["mission"]["clipped_samples"] == 0


def test_the_validation_figure_is_drawn_from_the_runs(paper, learning, tmp_path, capsys):
    spec = importlib.util.spec_from_file_location("plot_validation", ROOT / "examples" / "plot_validation.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    out = tmp_path / "validation.png"
    assert script.main([str(out), "--runs", str(paper[1]), str(learning[1])]) == 0
    assert out.stat().st_size > 50_000
    printed = capsys.readouterr().out
    assert "hover" in printed and "y lag" in printed


def test_the_page_quotes_the_runs_figures(paper):
    """docs/validation.md's figures at the paper's gain, formatted as the page writes them, are this run's."""
    _, folder, table = paper
    page = (ROOT / "docs" / "validation.md").read_text(encoding="utf-8")
    circle, cruise, hover = table["circle"], table["cruise"], table["hover"]
    quoted = [f"{1e3 * circle['e_x']:.1f} mm in x", f"{1e3 * circle['e_y']:.1f} mm in y",
              f"{1e3 * circle['e_z']:.1f} mm in z", f"largest at {y_lag(columns(folder))['t_max']:.1f} s",
              f"largest tilt {circle['tilt_deg']:.2f}°", f"{hover['tilt_deg']:.2f}° in the hover against "
              f"{cruise['tilt_deg']:.2f}° in the cruise", f"Γ = 7e-5, {cruise['beta_hat_rms']:.4f} against "
              f"{hover['beta_hat_rms']:.4f} rad"]
    for text in quoted:
        assert text in page, text
