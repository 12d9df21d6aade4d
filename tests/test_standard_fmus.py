"""FMUs written to the standard, not to our models (examples/c_fmus: types2, types3, gain), against fmusim.

* every output of every type is recorded as fmusim records it, FMI 2.0 and FMI 3.0, arrays included;
* an FMU that asks to end the simulation ends the run as ``terminated``, exit 0, with the row of the
  time it reached, as fmusim writes it;
* FMI 3.0 arrays connect, element by element, and a connection whose dimensions differ is refused;
* algebraic loops between direct feedthroughs are solved to their closed form;
* the default output interval follows the step.
"""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cosim import Component, Connection, RunOptions, System, SystemCheckError, simulate, write_ssp
from cosim.engine.loops import LoopSettings
from cosim.observe.recorder import read_columns

from .c_fmus import build_c_fmu

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    out = tmp_path_factory.mktemp("standard")
    return {n: build_c_fmu(n, out) for n in ("types2", "types3", "gain")}


def fmusim_columns(fmusim, fmu: Path, out: Path, stop: float, step: float, start: dict) -> dict[str, list[str]]:
    """fmusim's results of ``fmu`` alone: column -> its cells as text (an array's values in one cell, row-major).
    A start value given as text (an array's values) goes to fmusim as it is, a number as its ``repr``."""
    args = [str(fmusim), "--interface-type", "cs", "--stop-time", repr(stop), "--output-interval", repr(step),
            "--output-file", str(out)]
    for name, value in start.items():
        args += ["--start-value", name, value if isinstance(value, str) else repr(value)]
    subprocess.run([*args, str(fmu)], check=True, capture_output=True, timeout=120)
    with open(out, encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh))
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(rows[0])}


def ours(fmu: Path, out: Path, stop: float, step: float, start: dict, **options) -> tuple[dict, dict]:
    s = simulate(System("alone", {"c": Component("c", fmu, dict(start))}, [], 0.0, stop, step), out,
                 RunOptions(**options))
    return s, read_columns(out / "results.csv")


@pytest.mark.parametrize(("name", "tolerances"), [
    ("types2", {}),
    ("types3", {"y32": 1e-7}),  # fmusim prints a Float32 with 7 digits
])
def test_every_output_of_every_type_is_recorded_as_fmusim_records_it_and_the_run_ends_where_the_fmu_asks(
        fmus, fmusim, tmp_path, name, tolerances):
    start = {"terminate_at": 0.45}
    theirs = fmusim_columns(fmusim, fmus[name], tmp_path / "fmusim.csv", 1.0, 0.1, start)
    s, mine = ours(fmus[name], tmp_path / "ours", 1.0, 0.1, start)
    assert s["status"] == "terminated" and s["failed_component"] == "c" and s["t_end"] == pytest.approx(0.5)
    assert s["message"].startswith("c: asked to end the simulation")
    np.testing.assert_allclose(mine["time"], [float(t) for t in theirs["time"]], rtol=0, atol=1e-12)
    assert len(mine["time"]) == 6  # 0 to 0.5, the row of the time reached included, as fmusim writes it
    compared = 0
    for column, cells in theirs.items():
        if column == "time":
            continue
        elements = [n for n in mine if n.startswith(f"c.{column}[")]
        if elements:  # an array: fmusim writes its values in one cell, row-major; ours a column per element
            for k, element in enumerate(elements):
                np.testing.assert_allclose(mine[element], [float(c.split(" ")[k]) for c in cells], rtol=1e-12)
            compared += 1
            continue
        got = mine[f"c.{column}"]
        if got.dtype == object:  # a string; a binary, of which fmusim prints 3 bytes: all of them here
            assert list(got) == cells, column
        elif got.dtype.kind == "f":
            np.testing.assert_allclose(got, [float(v) for v in cells], rtol=tolerances.get(column, 5e-12), atol=0)
        else:
            assert [int(v) for v in got] == [int(v) for v in cells], column  # integers exactly, every width
        compared += 1
    assert compared == len(theirs) - 1  # every column of fmusim's


def test_the_recorded_columns_name_array_elements_and_write_each_type_as_its_kind(fmus, tmp_path):
    _, mine = ours(fmus["types3"], tmp_path, 0.2, 0.1, {})
    names = list(mine)
    assert names[:4] == ["time", "c.y64", "c.y32", "c.i8"]
    assert [n for n in names if n.startswith(("c.ya", "c.ia"))] == [
        "c.ya[1]", "c.ya[2]", "c.ya[3]", "c.ia[1,1]", "c.ia[1,2]", "c.ia[2,1]", "c.ia[2,2]"]
    assert list(mine["c.u64"]) == [10**19, 10**19 + 1, 10**19 + 2]  # beyond 64-bit floats and signed integers
    assert list(mine["c.s"]) == ["step 0", "step 1", "step 2"] and list(mine["c.bin"]) == ["00abff", "01abfe", "02abfd"]
    assert list(mine["c.b"]) == [0, 1, 0] and list(mine["c.e"]) == [1, 2, 3]
    text = (tmp_path / "results.csv").read_text()
    assert ',"step 1",01abfe,' in text  # a string quoted, a binary as hex
    chosen = simulate(System("alone", {"c": Component("c", fmus["types3"])}, [], 0.0, 0.2, 0.1), tmp_path / "chosen",
                      RunOptions(record=["c.ia[2,1]", "c.s", "c.ya"]))
    assert chosen["status"] == "completed"
    assert list(read_columns(tmp_path / "chosen" / "results.csv")) == [
        "time", "c.ia[2,1]", "c.s", "c.ya[1]", "c.ya[2]", "c.ya[3]"]


def test_a_string_with_a_comma_and_quotes_survives_the_csv(fmus, tmp_path):
    _, mine = ours(fmus["types2"], tmp_path, 0.3, 0.1, {})
    assert list(mine["c.s"]) == ["step 0, even", "step 1, odd", "step 2, even", "step 3, odd"]
    from cosim.observe.recorder import CsvRecorder

    with CsvRecorder(tmp_path / "q.csv", ["x.s", "x.n"], ["String", "Integer"]) as rec:
        rec.write(0.0, ['say "hi", then go', 7])
    assert list(read_columns(tmp_path / "q.csv")["x.s"]) == ['say "hi", then go']


def test_fmi3_arrays_connect_element_by_element_and_other_dimensions_are_refused(fmus, tmp_path):
    comps = {"a": Component("a", fmus["types3"]), "b": Component("b", fmus["types3"])}
    s = simulate(System("arrays", comps, [Connection("a", "ya", "b", "ua")], 0.0, 0.5, 0.1), tmp_path / "run",
                 RunOptions(record=["a.ya", "b.ya"]))
    assert s["status"] == "completed"
    got = read_columns(tmp_path / "run" / "results.csv")
    t = got["time"]
    for k in range(3):  # a.ua = 0: a.ya = t; b.ua = a.ya: b.ya[k] = (k + 1) t + t
        np.testing.assert_allclose(got[f"a.ya[{k + 1}]"], t, atol=1e-15)
        np.testing.assert_allclose(got[f"b.ya[{k + 1}]"], (k + 2) * t, atol=1e-14)
    comps["g"] = Component("g", fmus["gain"])
    with pytest.raises(SystemCheckError, match=r"g\.u: cannot connect a\.ya -> g\.u: a\.ya is an array of "
                                               r"dimensions 3, g\.u a scalar"):
        simulate(System("bad", comps, [Connection("a", "ya", "g", "u")], 0.0, 0.5, 0.1), tmp_path / "bad")


def _loop(fmus, g1, o1, g2, o2):
    comps = {"src": Component("src", fmus["types2"]), "a": Component("a", fmus["gain"]),
             "b": Component("b", fmus["gain"])}
    links = [Connection("src", "r", "a", "w"), Connection("a", "y", "b", "u", transform=(g1, o1)),
             Connection("b", "y", "a", "u", transform=(g2, o2))]
    return System("loop", comps, links, 0.0, 1.0, 0.1)


@pytest.mark.parametrize("method", ["aitken", "newton"])
@pytest.mark.parametrize(("g1", "g2"), [(0.5, 0.8), (-1.5, 1.2)])  # loop gains 0.4 and -1.8
def test_an_algebraic_loop_of_c_gains_closed_through_linear_transformations_meets_its_closed_form(
        fmus, tmp_path, method, g1, g2):
    """a.y = w + a.u, b.y = b.u; b.u = g1 a.y + o1, a.u = g2 b.y + o2: a.y = (w + g2 o1 + o2) / (1 - g1 g2)."""
    o1, o2 = 0.25, -0.5
    s = simulate(_loop(fmus, g1, o1, g2, o2), tmp_path, RunOptions(loops=LoopSettings(method, 1e-12)))
    assert s["status"] == "completed", s["message"]
    got = read_columns(tmp_path / "results.csv")
    exact = (got["src.r"] + g2 * o1 + o2) / (1.0 - g1 * g2)
    np.testing.assert_allclose(got["a.y"], exact, rtol=1e-11, atol=1e-12)  # t = 0 (initialisation) included
    steps = s["loops"]["steps"][0]
    assert steps["solves"] == 10 and steps["torn"] == ["b.y -> a.u"] and steps["largest_residual"] <= 1e-12
    assert steps["mean_iterations"] <= 3 and s["loops"]["initialisation"][0]["residual"] <= 1e-12
    assert any("algebraic loop a.u -> a.y -> b.u -> b.y -> a.u" in n for n in s["notes"])


def test_jacobi_runs_the_loop_of_c_gains_with_a_step_of_delay(fmus, tmp_path):
    s = simulate(_loop(fmus, 0.5, 0.25, 0.8, -0.5), tmp_path, RunOptions(algorithm="jacobi"))
    assert s["status"] == "completed" and s["loops"]["steps"] == []
    got = read_columns(tmp_path / "results.csv")
    w, ya, yb = got["src.r"], got["a.y"], got["b.y"]
    # each gain reads its output from the inputs it was given at the start of the step
    np.testing.assert_allclose(ya[1:], w[:-1] + 0.8 * yb[:-1] - 0.5, atol=1e-12)
    np.testing.assert_allclose(yb[1:], 0.5 * ya[:-1] + 0.25, atol=1e-12)


def quadfmu(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cosim", *args], capture_output=True, text=True, timeout=300, cwd=ROOT)


def test_the_command_line_ends_an_fmus_run_with_exit_0_and_rows_every_coarse_step(fmus, tmp_path):
    ssp = write_ssp(System("alone", {"c": Component("c", fmus["types2"], {"terminate_at": 0.55})}, [], 0.0, 2.0, 0.1),
                    tmp_path / "alone.ssp")
    proc = quadfmu("simulate", str(ssp), "--out", str(tmp_path / "out"), "--quiet", "--step", "0.1")
    assert proc.returncode == 0, proc.stderr
    assert "status: terminated (c: asked to end the simulation (fmi2DoStep returned discard with fmi2Terminated) " \
           "at t = 0.6 s" in proc.stdout
    got = read_columns(tmp_path / "out" / "results.csv")
    np.testing.assert_allclose(got["time"], np.arange(7) * 0.1, atol=1e-12)  # a row every step of 0.1 s
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["t_end"] == pytest.approx(0.6) and summary["rows"] == 7
    assert (tmp_path / "out" / "signals_c.png").is_file()  # the numeric outputs plotted, the string left out


@pytest.mark.parametrize(("method", "mean_iterations"), [("aitken", 40), ("newton", 2)])
def test_an_fmi3_loop_through_arrays_meets_its_closed_form_element_by_element(fmus, tmp_path, method,
                                                                               mean_iterations):
    """Two types3 closed through their array feedthroughs: a.ya -> b.ua, and b.ya -> a.ua at half gain.
    With ya[k] = (k + 1) ua[k] + t: a.ua[k] = t (k + 2) / 2 / (1 - (k + 1)^2 / 2), loop gains 0.5, 2, 4.5."""
    comps = {"a": Component("a", fmus["types3"]), "b": Component("b", fmus["types3"])}
    links = [Connection("a", "ya", "b", "ua"), Connection("b", "ya", "a", "ua", transform=(0.5, 0.0))]
    s = simulate(System("loop3", comps, links, 0.0, 0.5, 0.1), tmp_path,
                 RunOptions(loops=LoopSettings(method, 1e-12), record=["a.ua", "b.ua"]))
    assert s["status"] == "completed", s["message"]
    got = read_columns(tmp_path / "results.csv")
    for k in range(3):
        exact = 0.5 * got["time"] * (k + 2) / (1.0 - 0.5 * (k + 1) ** 2)
        np.testing.assert_allclose(got[f"a.ua[{k + 1}]"], exact, rtol=1e-10, atol=1e-12)
    assert s["loops"]["steps"][0]["mean_iterations"] <= mean_iterations


def test_a_rate_of_its_own_for_a_member_of_a_loop_is_refused_before_anything_runs(fmus, tmp_path):
    from cosim import OptionsError

    with pytest.raises(OptionsError, match=r"^b: a communication step of 2 base steps, but it is in the algebraic "
                                           r"loop a\.u -> a\.y -> b\.u -> b\.y -> a\.u"):
        simulate(_loop(fmus, 0.5, 0.25, 0.8, -0.5), tmp_path, RunOptions(rates={"b": 0.2}))
    assert not (tmp_path / "results.csv").exists()
