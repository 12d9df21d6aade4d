"""The engine alone, with in-process fake components (tests/fakes.py), no FMU built.

Each algorithm's macro step is checked by the exact propagation delay of a step counter through a
direct-feedthrough follower (as libcosim's algorithm tests do with mock slaves); the plan by its
transfers of every kind; multi-rate holds by a hand-computed sample-and-hold sequence; loops by the
dependency graph; step doubling by the shape of its attempts and by its accuracy against the exact
solution; and every way a run ends by its outcome and the rows it keeps.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import threading
import time

import numpy as np
import pytest

from cosim import RunOptions, read_csv
from cosim.engine.grid import grid_of
from cosim.engine.loops import LoopSettings
from cosim.engine.plan import Plan
from cosim.engine.run import Execution
from cosim.engine.wiring import Wiring
from cosim.errors import FmiError, Outcome, RunEnded, SystemCheckError
from cosim.system import Component, Connection, System, check_system
from cosim.system.graph import step_order

from .fakes import FakeComponent, Var, instantiated, real


def counter(name: str = "src", fail=None) -> FakeComponent:
    """Output ``y``: the number of steps it has taken; ``fail(comp, t, h)`` may raise or spoil it."""
    def step(c, t, h):
        c.values["y"] += 1.0
        if fail is not None:
            fail(c, t, h)

    return FakeComponent(name, [real("y", "output")], step)


def follower(name: str = "sink", feedthrough: bool = True) -> FakeComponent:
    """Output ``z``: its input ``u`` as it was during the step (a direct feedthrough when declared)."""
    def step(c, t, h):
        c.values["z"] = c.values["u"]

    return FakeComponent(name, [real("u", "input"), real("z", "output")], step,
                         {"z": ["u"]} if feedthrough else {})


def execute(comps: dict, connections: list[Connection], out, stop: float, step: float, system_interval=None,
            **options):
    """One run of the fakes as a session would start it: ``(summary, columns, rows)``."""
    system = System("fakes", {n: Component(n, c.path) for n, c in comps.items()}, connections, 0.0, stop, step,
                    output_interval=system_interval)
    mds = {n: c.md for n, c in comps.items()}
    assert [p for p in check_system(system, mds) if p.level == "error"] == []
    opts = RunOptions(**options).check()
    summary = Execution(system, comps, opts, out, grid_of(system, opts), Wiring.of(system, mds)).execute().as_dict()
    header, data = read_csv(out / "results.csv")
    return summary, header, data


def column(header, data, name) -> list[float]:
    return data[:, header.index(name)].tolist()


LINK = [Connection("src", "y", "sink", "u")]


@pytest.mark.parametrize(("algorithm", "z", "inputs"), [
    # Gauss-Seidel: the follower steps after the counter and sees its new output: no delay
    ("gauss-seidel", [0, 1, 2, 3, 4, 5], [1, 2, 3, 4, 5]),
    # Jacobi: every input is taken from the outputs at t: one step of delay
    ("jacobi", [0, 0, 1, 2, 3, 4], [0, 1, 2, 3, 4]),
])
def test_each_algorithm_delays_a_direct_feedthrough_by_exactly_its_own_delay(tmp_path, algorithm, z, inputs):
    comps = instantiated(counter(), follower())
    s, header, data = execute(comps, LINK, tmp_path, 0.5, 0.1, output_interval=0.1, algorithm=algorithm)
    assert s["status"] == "completed" and s["steps"] == 5 and s["t_end"] == pytest.approx(0.5)
    assert column(header, data, "time") == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4, 0.5], abs=1e-15)
    assert column(header, data, "src.y") == [0, 1, 2, 3, 4, 5]
    assert column(header, data, "sink.z") == z
    assert [e[3]["u"] for e in comps["sink"].log if e[0] == "step"] == inputs
    assert [t for t, _ in comps["src"].steps()] == [k * 0.1 for k in range(5)]  # t0 + k*h, never accumulated


def test_each_step_ends_exactly_on_the_next_grid_point(tmp_path):
    """The step passed is ``t_{k+1} - t_k`` of the grid ``t_k = t0 + k*h``, so that ``t + h`` is the next point to
    the bit, as fmusim steps: an FMU that compares ``t + h`` with its own clock (Reference-FMUs' Roberts does, to
    1e-5 s, against internal steps of 1e-6 s) then takes the internal steps fmusim's run takes. With the nominal
    step, 0.1, ``t + h`` misses the next point in about a third of the steps."""
    comps = instantiated(counter(), follower())
    execute(comps, LINK, tmp_path, 3.0, 0.1, output_interval=0.1)
    steps = comps["src"].steps()
    assert [t + h for t, h in steps] == [(k + 1) * 0.1 for k in range(30)]
    assert sum(h != 0.1 for _, h in steps) > 0 and sum(t + 0.1 != (k + 1) * 0.1 for k, (t, _) in enumerate(steps)) > 5


@pytest.mark.parametrize(("algorithm", "z", "sampled"), [
    # the slow follower samples its input when it steps (k = 0, 3, 6) and holds its output until its step ends
    ("gauss-seidel", [0, 0, 0, 1, 1, 1, 4, 4, 4, 7], [1, 4, 7]),
    ("jacobi", [0, 0, 0, 0, 0, 0, 3, 3, 3, 6], [0, 3, 6]),
])
def test_a_slower_component_samples_when_it_steps_and_holds_until_its_step_ends(tmp_path, algorithm, z, sampled):
    comps = instantiated(counter(), follower())
    s, header, data = execute(comps, LINK, tmp_path, 0.9, 0.1, output_interval=0.1, algorithm=algorithm,
                              rates={"sink": 0.3})
    assert s["rates"] == pytest.approx({"src": 0.1, "sink": 0.3})
    assert column(header, data, "sink.z") == z
    assert column(header, data, "src.y") == list(range(10))
    assert [x for step in comps["sink"].steps() for x in step] == pytest.approx([0.0, 0.3, 0.3, 0.3, 0.6, 0.3])
    assert [e[3]["u"] for e in comps["sink"].log if e[0] == "step"] == sampled


def _mixed() -> tuple[FakeComponent, FakeComponent, list[Connection]]:
    a = FakeComponent("a", [real("r1", "output", 1.0), real("r2", "output", 2.0), real("r3", "output", 3.0),
                            real("r4", "output", 4.0), real("der_r1", "output", 9.0),
                            Var("i", "output", "Integer", 7), Var("b", "output", "Boolean", True),
                            Var("s", "output", "String", "hello")])
    c = FakeComponent("c", [real("x1", "input"), real("x2", "input"), real("x3", "input"), real("x4", "input"),
                            Var("n", "input", "Integer", 0), Var("flag", "input", "Boolean", False),
                            Var("label", "input", "String", "")])
    links = [Connection("a", f"r{k}", "c", f"x{k}") for k in (1, 2, 3)]
    links += [Connection("a", "r4", "c", "x4", transform=(2.0, 1.0)), Connection("a", "i", "c", "n"),
              Connection("a", "b", "c", "flag"), Connection("a", "s", "c", "label")]
    return a, c, links


def test_the_plan_moves_every_kind_copies_runs_as_one_slice_and_scales_what_it_must():
    a, c, links = _mixed()
    comps = instantiated(a, c)
    system = System("mixed", {n: Component(n, x.path) for n, x in comps.items()}, links, 0.0, 1.0, 0.1)
    wiring = Wiring.of(system, {n: x.md for n, x in comps.items()})
    plan = Plan(system, comps, None, wiring.scales)
    assert len(plan.copies["c"]) == 1  # x1..x3 from r1..r3: one slice assignment
    a.values.update(r1=0.5, r2=-1.5, r3=2.25, r4=3.0, i=-42, b=False, s="text")
    plan.getter("a")()
    plan.puller("c")()
    assert c.values == {"x1": 0.5, "x2": -1.5, "x3": 2.25, "x4": 7.0, "n": -42, "flag": False, "label": "text"}
    assert plan.columns == ["a.r1", "a.r2", "a.r3", "a.r4", "a.der_r1"]  # every Real output is watched
    # every output of every type is recorded, but der_*; the others as last read
    assert plan.recorded_columns == ["a.r1", "a.r2", "a.r3", "a.r4", "a.i", "a.b", "a.s"]
    assert plan.recorded_kinds == ["Real"] * 4 + ["Integer", "Boolean", "String"]
    assert plan.others() == [-42, 0, "text"]
    assert plan.pick(plan.row(), plan.others()) == (0.5, -1.5, 2.25, 3.0, -42, 0, "text")
    chosen = Plan(system, comps, ["a.s", "a.r2"], wiring.scales)
    chosen.getter("a")()
    assert chosen.recorded_columns == ["a.s", "a.r2"] and chosen.pick(chosen.row(), chosen.others()) == ("text", -1.5)
    with pytest.raises(SystemCheckError, match=r"a\.nope: cannot record: no such variable"):
        Plan(system, comps, ["a.nope"], wiring.scales)


def test_the_members_of_a_loop_step_together_and_one_broken_edge_orders_the_components():
    def loop(b_feedthrough: bool):
        a, b = follower("a"), follower("b", feedthrough=b_feedthrough)
        links = [Connection("a", "z", "b", "u"), Connection("b", "z", "a", "u")]
        system = System("loop", {n: Component(n, x.path) for n, x in (("a", a), ("b", b))}, links, 0.0, 1.0, 0.1)
        return system, {"a": a.md, "b": b.md}

    system, mds = loop(True)
    assert [str(p) for p in check_system(system, mds) if p.level == "error"] == []
    assert step_order(system, mds) == ["a", "b"]
    system, mds = loop(False)
    assert [p for p in check_system(system, mds) if p.level != "warning"] == []
    assert step_order(system, mds) == ["b", "a"]  # a's output follows b's at once, so b steps first


def oscillator() -> dict[str, FakeComponent]:
    """x'' = -x split in two, each holding its input over a step: x += h v, then v -= h x."""
    def position(c, t, h):
        c.values["x"] += h * c.values["v_in"]

    def velocity(c, t, h):
        c.values["v"] -= h * c.values["x_in"]

    p = FakeComponent("p", [real("v_in", "input"), real("x", "output", 1.0)], position)
    q = FakeComponent("q", [real("x_in", "input", 1.0), real("v", "output")], velocity)
    return instantiated(p, q)


SPRING = [Connection("p", "x", "q", "x_in"), Connection("q", "v", "p", "v_in")]


def test_step_doubling_rolls_back_to_the_saved_state_and_meets_a_tighter_tolerance_more_closely(tmp_path):
    errors, taken = {}, {}
    for tol in (1e-2, 1e-4):
        comps = oscillator()
        out = tmp_path / f"tol{tol:g}"
        out.mkdir()
        s, header, data = execute(comps, SPRING, out, 2.0, 0.1, output_interval=0.5, tolerance=tol, min_step=0.001)
        control = s["step_control"]
        assert s["status"] == "completed" and s["t_end"] == pytest.approx(2.0)
        assert column(header, data, "time") == pytest.approx([0.0, 0.5, 1.0, 1.5, 2.0], abs=1e-12)  # on the grid
        errors[tol] = max(abs(x - math.cos(t)) for t, x in zip(data[:, 0], column(header, data, "p.x"), strict=True))
        taken[tol] = control["steps_taken"]
        # every attempt is the full step and its two halves from one saved state; after a rejection the
        # next attempt starts from the same time, after an acceptance from where the halves ended
        steps = comps["p"].steps()
        attempts = control["steps_taken"] + control["steps_rejected"]
        assert len(steps) == 3 * attempts
        previous = None
        for k in range(0, len(steps), 3):
            (t0, big), (t1, h1), (t2, h2) = steps[k:k + 3]
            assert t1 == pytest.approx(t0, abs=1e-12) and t2 == pytest.approx(t0 + h1, abs=1e-12)
            assert h1 + h2 == pytest.approx(big, abs=1e-12)
            if previous is not None:  # a retry from the same time, or the next step from where the last ended
                assert t0 == pytest.approx(previous[0], abs=1e-12) or t0 == pytest.approx(sum(previous), abs=1e-12)
            previous = (t0, big)
        # put back after each full step, and once more after each rejected pair of halves
        assert sum(e[0] == "set_state" for e in comps["p"].log) == attempts + control["steps_rejected"]
    assert control["steps_rejected"] > 0
    assert taken[1e-4] > taken[1e-2] and errors[1e-4] < errors[1e-2] / 5


def _raising_at(t_fail: float, exc: BaseException):
    def fail(c, t, h):
        if t >= t_fail - 1e-12:
            raise exc

    return fail


@pytest.mark.parametrize(("fail", "status", "message", "component", "t_end", "last_row"), [
    (lambda c, t, h: c.values.update(y=math.nan) if t + h > 0.24 else None, "diverged",
     "non-finite value at t = 0.25 s: src.y, sink.z", "src", 0.25, 0.25),  # the last sample kept, off the grid
    (_raising_at(0.5, FmiError("src", "fakeDoStep", 2, 0.5, "cannot complete")), "discarded",
     "src: fakeDoStep returned discard at t = 0.5 s: cannot complete", "src", 0.5, 0.5),
    (_raising_at(0.5, FmiError("src", "fakeDoStep", 3, 0.5, "broken")), "error",
     "src: fakeDoStep returned error at t = 0.5 s: broken", "src", 0.5, 0.5),
    (_raising_at(0.3, RunEnded(Outcome("terminated", "src: asked to end", "src"))), "terminated",
     "src: asked to end", "src", 0.3, 0.3),
])
def test_a_run_ends_with_its_outcome_and_keeps_the_rows_so_far(tmp_path, fail, status, message, component, t_end,
                                                              last_row):
    comps = instantiated(counter(fail=fail), follower())
    s, _, data = execute(comps, LINK, tmp_path, 1.0, 0.05, output_interval=0.1)
    assert (s["status"], s["message"], s["failed_component"]) == (status, message, component)
    assert s["t_end"] == pytest.approx(t_end) and s["rows"] == data.shape[0]
    assert data[-1, 0] == pytest.approx(last_row)


class _Beyond:
    """An observer spec whose observer ends the run once ``src.y`` passes a bound."""

    name = "beyond"

    def attach(self, columns, drivers):
        index = columns.index("src.y")

        class Watch:
            seen = 0

            def update(self, t, row):
                self.seen += 1
                return f"y = {row[index]:g} beyond 3 at t = {t:.9g} s" if row[index] > 3 else None

            def summary(self):
                return {"samples": self.seen}

        return Watch()


def test_an_observer_ends_a_run_as_diverged_and_reports_its_section(tmp_path):
    comps = instantiated(counter(), follower())
    s, _, data = execute(comps, LINK, tmp_path, 1.0, 0.1, output_interval=0.1, observers=(_Beyond(),))
    assert s["status"] == "diverged" and s["message"] == "y = 4 beyond 3 at t = 0.4 s"
    assert s["failed_component"] is None and s["beyond"] == {"samples": 5} and data[-1, 0] == pytest.approx(0.4)


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signal handlers are installed from the main thread only")
def test_a_signal_ends_the_run_between_steps_as_interrupted(tmp_path):
    def interrupt(c, t, h):
        if abs(t - 0.2) < 1e-9:
            os.kill(os.getpid(), signal.SIGINT)  # the run's handler turns it into a flag

    def mine(signum, frame):  # the process's own handler, whatever it was (nohup and `&` start with SIG_IGN)
        raise AssertionError("the run's handler should have caught the signal")

    before = {sig: signal.signal(sig, mine) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        comps = instantiated(counter(fail=interrupt), follower())
        s, _, data = execute(comps, LINK, tmp_path, 1.0, 0.05, output_interval=0.1)
        after = {sig: signal.getsignal(sig) for sig in before}
    finally:
        for sig, handler in before.items():
            signal.signal(sig, handler)
    assert s["status"] == "interrupted" and s["message"] == "interrupted by SIGINT after t = 0.25 s"
    assert data[-1, 0] == pytest.approx(0.25)
    assert after == {signal.SIGINT: mine, signal.SIGTERM: mine}  # the handlers the process had are put back


def test_a_step_that_overruns_its_timeout_is_given_up_with_the_results_kept(tmp_path):
    release = threading.Event()

    def hang(c, t, h):
        if abs(t - 0.2) < 1e-9:
            release.wait(5.0)

    comps = instantiated(counter(fail=hang), follower())
    began = time.monotonic()
    s, _, data = execute(comps, LINK, tmp_path, 1.0, 0.05, output_interval=0.1, step_timeout=0.2)
    assert time.monotonic() - began < 3.0
    release.set()
    assert s["status"] == "timeout" and s["failed_component"] == "src"
    assert s["message"].startswith("src: fakeDoStep from t = 0.2 s still running after")
    assert data[-1, 0] == pytest.approx(0.2) and s["t_end"] == pytest.approx(0.2)
    assert not any(c.reusable for c in comps.values())  # left alone: never called again


def test_recording_picks_the_named_outputs_only(tmp_path):
    comps = instantiated(counter(), follower())
    s, header, data = execute(comps, LINK, tmp_path, 0.3, 0.1, output_interval=0.1, record=["sink.z"])
    assert header == ["time", "sink.z"] and data.shape == (4, 2) and s["rows"] == 4


@pytest.mark.parametrize(("step", "system_interval", "interval"), [
    (0.1, None, 0.1),  # a coarse step: a row every step
    (0.001, None, 0.01),  # 10 ms
    (0.003, None, 0.012),  # 10 ms is no whole number of 3 ms steps: the next whole number, 4 steps
    (0.001, 0.05, 0.05),  # the system's own
])
def test_the_default_output_interval_is_the_systems_else_10_ms_or_the_step(tmp_path, step, system_interval,
                                                                           interval):
    system = System("s", {"src": Component("src", counter().path)}, [], 0.0, 1.2, step, output_interval=system_interval)
    assert grid_of(system, RunOptions()).every * step == pytest.approx(interval)
    s, _, data = execute(instantiated(counter()), [], tmp_path, 1.2, step, system_interval)  # no interval option
    assert s["rows"] == round(1.2 / interval) + 1 and data[1, 0] == pytest.approx(interval)


def test_the_system_s_output_interval_travels_in_its_ssp(tmp_path, c_fmus):
    from cosim import read_ssp, write_ssp

    system = System("s", {"motor": Component("motor", c_fmus["motor"])}, [], 0.0, 1.0, 0.001, output_interval=0.05)
    back, extracted = read_ssp(write_ssp(system, tmp_path / "s.ssp"))
    shutil.rmtree(extracted)
    assert back.output_interval == 0.05 and back.step == 0.001


def gain(name: str, k: float) -> FakeComponent:
    """``y = k u + w``, a direct feedthrough of both inputs, computed whenever it is read."""
    def outputs(c):
        c.values["y"] = c.values["k"] * c.values["u"] + c.values["w"]

    return FakeComponent(name, [real("u", "input"), real("w", "input"), real("k", "parameter", k),
                                real("y", "output")], feedthrough={"y": ["u", "w"]}, outputs=outputs)


def closed_gains(ka: float, kb: float) -> tuple[dict, list[Connection]]:
    """A counter drives a.w; a.y -> b.u and b.y -> a.u close the loop: a.y = w / (1 - ka kb)."""
    comps = instantiated(counter(), gain("a", ka), gain("b", kb))
    links = [Connection("src", "y", "a", "w"), Connection("a", "y", "b", "u"), Connection("b", "y", "a", "u")]
    return comps, links


@pytest.mark.parametrize(("ka", "kb", "method"), [(0.5, 0.8, "aitken"), (-2.0, 1.5, "aitken"), (-2.0, 1.5, "newton")])
def test_gauss_seidel_solves_an_algebraic_loop_at_every_communication_point(tmp_path, ka, kb, method):
    """A loop gain of 0.4, and one of -3 where the plain fixed point diverges: both to 1e-10."""
    comps, links = closed_gains(ka, kb)
    s, header, data = execute(comps, links, tmp_path, 1.0, 0.1, output_interval=0.1,
                              loops=LoopSettings(method, 1e-12))
    assert s["status"] == "completed", s["message"]
    w, ya, yb = (np.array(column(header, data, n)) for n in ("src.y", "a.y", "b.y"))
    np.testing.assert_allclose(ya, w / (1.0 - ka * kb), rtol=1e-10, atol=1e-12)  # initialisation included
    np.testing.assert_allclose(yb, kb * ya, rtol=1e-10, atol=1e-12)
    loop = s["loops"]["steps"][0]
    assert loop["components"] == ["a", "b"] and loop["solves"] == 10 and loop["largest_residual"] <= 1e-12
    assert loop["torn"] == ["b.y -> a.u"]  # a steps first: the connection back into it is the unknown
    assert loop["method"] == method and 1 <= loop["most_iterations"] <= (2 if method == "newton" else 3)
    assert s["loops"]["initialisation"][0]["residual"] <= 1e-12


def test_jacobi_runs_a_loop_with_its_one_step_delay(tmp_path):
    comps, links = closed_gains(0.5, 0.8)
    s, header, data = execute(comps, links, tmp_path, 0.5, 0.1, output_interval=0.1, algorithm="jacobi")
    assert s["status"] == "completed" and s["loops"]["steps"] == []  # solved at initialisation only
    ya, yb = column(header, data, "a.y"), column(header, data, "b.y")
    # the outputs read after a step follow the inputs taken at its start: each side sees the other's last
    for k in range(1, len(ya)):
        assert ya[k] == pytest.approx(0.5 * yb[k - 1] + (k - 1)) and yb[k] == pytest.approx(0.8 * ya[k - 1])


def test_a_loop_that_does_not_converge_ends_the_run_as_failed_naming_it(tmp_path):
    comps, links = closed_gains(0.999, 0.999)  # at t = 0 the counter is 0, and so is the loop: solved at once
    s, _, data = execute(comps, links, tmp_path, 1.0, 0.1, output_interval=0.1,
                         loops=LoopSettings(tolerance=1e-14, iterations=1))
    assert s["status"] == "failed" and s["failed_component"] == "a" and s["t_end"] == 0.0  # the step did not end
    assert s["message"].startswith("algebraic loop a.u -> a.y -> b.u -> b.y -> a.u: not solved at t = 0.1 s: "
                                   "residual ")
    assert s["message"].endswith("after 1 iterations (aitken, tolerance 1e-14)")
    assert data[-1, 0] == 0.0


def test_under_step_control_a_discarded_step_is_rolled_back_and_tried_shorter(tmp_path):
    """An FMU that cannot complete steps longer than 20 ms: each is discarded, rolled back and halved."""
    comps = oscillator()
    position = comps["p"]._equations

    def short_only(c, t, h):
        if h > 0.02 + 1e-12:
            raise FmiError("p", "fakeDoStep", 2, t, f"a step of {h:g} s is too long")
        position(c, t, h)

    comps["p"]._equations = short_only
    s, header, data = execute(comps, SPRING, tmp_path, 1.0, 0.1, output_interval=0.5, tolerance=1e-3,
                              min_step=0.001, max_step=0.1)
    control = s["step_control"]
    assert s["status"] == "completed" and control["steps_discarded"] >= 1
    assert control["largest_step"] <= 0.02 + 1e-12
    assert max(h for _, h in comps["p"].steps()) > 0.02  # longer steps were tried, and refused
    x = column(header, data, "p.x")
    assert abs(x[-1] - math.cos(1.0)) < 0.05


def test_a_discard_at_the_smallest_step_stays_an_error(tmp_path):
    comps = oscillator()

    def never(c, t, h):
        raise FmiError("p", "fakeDoStep", 2, t, "cannot step at all")

    comps["p"]._equations = never
    s, _, _ = execute(comps, SPRING, tmp_path, 1.0, 0.1, output_interval=0.5, tolerance=1e-3, min_step=0.001)
    assert s["status"] == "discarded"
    assert s["message"] == "p: fakeDoStep returned discard at t = 0 s: cannot step at all"


def test_an_array_whose_structural_parameter_has_no_value_is_noted_and_refused_where_it_is_named(tmp_path):
    from types import SimpleNamespace

    sized = Var("ys", "output", "Float64", None, dimensions=[SimpleNamespace(start=None, valueReference=7)])
    comp = FakeComponent("c", [real("y", "output"), sized])
    system = System("s", {"c": Component("c", comp.path)}, [], 0.0, 1.0, 0.1)
    notes = [str(p) for p in check_system(system, {"c": comp.md}) if p.level == "note"]
    assert notes == ["note: c.ys: not recorded: it is an FMI 3.0 array whose dimensions ((value reference 7)) are "
                     "set by a structural parameter without a usable value"]
    comps = instantiated(comp)
    wiring = Wiring.of(system, {"c": comp.md})
    assert Plan(system, comps, None, wiring.scales).recorded_columns == ["c.y"]  # left out by default
    with pytest.raises(SystemCheckError, match=r"c\.ys: cannot record: ys is an FMI 3\.0 array whose dimensions"):
        Plan(system, comps, ["c.ys"], wiring.scales)


def test_a_run_that_would_never_end_is_refused_before_it_starts(tmp_path):
    from cosim.errors import OptionsError

    comps = instantiated(counter(), follower())
    with pytest.raises(OptionsError) as refused:  # 7e13 steps: centuries at the paper's loop's pace
        execute(comps, LINK, tmp_path, 70.0, 1e-12)
    text = str(refused.value)
    assert "is 7e+13 steps, over the limit of 1e+09" in text and "years" in text and "--max-steps" in text
    assert not (tmp_path / "results.csv").exists()
    with pytest.raises(OptionsError, match=r"at a step of 1e-09 s is at most 1e\+09 steps"):  # at the least step
        execute(comps, LINK, tmp_path, 1.0, 0.1, tolerance=1e-6, min_step=1e-9, max_step=0.1, max_steps=1e6)
    s, _, _ = execute(comps, LINK, tmp_path, 1.0, 0.1, max_steps=10)  # a limit raised or lowered applies as given
    assert s["status"] == "completed"
    with pytest.raises(OptionsError, match="max_steps 0 is invalid"):
        RunOptions(max_steps=0).check()


def test_fmi_statuses_have_names_and_an_error_no_call_returned_says_so():
    from cosim.errors import FMI_STATUS, FmiStatus, status_label

    assert [s.label for s in FmiStatus] == list(FMI_STATUS) == ["ok", "warning", "discard", "error", "fatal",
                                                                 "pending"]
    assert status_label(FmiStatus.DISCARD) == "discard" and status_label(7) == "illegal status 7"
    refused = FmiError.refused("plant", "fmi2SetReal", 0.5, "omega1 holds 1 value, 3 given")
    assert str(refused) == "plant: fmi2SetReal not called at t = 0.5 s: omega1 holds 1 value, 3 given"
    assert refused.status == "error" and refused.outcome == Outcome("error", str(refused), "plant")
    returned = FmiError("plant", "fmi2DoStep", FmiStatus.DISCARD, 0.5, "non-finite")
    assert str(returned) == "plant: fmi2DoStep returned discard at t = 0.5 s: non-finite"
    assert returned.outcome.status == "discarded"
