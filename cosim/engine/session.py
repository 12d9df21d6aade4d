"""The co-simulation master: load a system's FMUs once, run it once or many times.

:func:`simulate` runs a system once. :class:`Session` loads a system (each FMU extracted and its
binary loaded, the checks run) and then runs it as often as asked, each run with its own
parameter values, output folder and options: a sweep's worker runs hundreds of parameter sets in
one session. How one run steps, ends and reports is :mod:`cosim.engine.run`.

Between two runs a session brings every instance back to its state just after instantiation,
by the FMU's reset (policy ``"reset"``, the default) or by freeing it and instantiating it again
from the same extracted folder and loaded binary (``"instantiate"``); an FMU that refuses the
reset is instantiated again. A session is :attr:`Session.usable` for another run only when every
instance of the last run can still be called: none returned a fatal status (after which FMI
allows no call at all) and none hung past the step timeout.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import FmiError, OptionsError, SessionError, SystemCheckError
from ..fmi import FmuComponent, LogRouter, open_fmu
from ..fmi.structural import resolve, structural_values
from ..system.checks import parameter_problems, structure_problems
from ..system.model import System
from .grid import grid_of
from .options import RunOptions
from .result import Run
from .run import Execution
from .schemes import scheme_of
from .stepping import refusals
from .wiring import Wiring

__all__ = ["POLICIES", "Session", "simulate"]

POLICIES = ("reset", "instantiate")


class Session:
    """A system with its FMUs loaded, ready to run many times.

    Parameters
    ----------
    system : System
        The components, their FMU files and parameters, and the connections.
    policy : str
        How instances are renewed between runs: ``"reset"`` or ``"instantiate"``.

    Raises
    ------
    FmuLoadError
        An FMU file that cannot be used.
    OptionsError
        An unknown policy.
    """

    def __init__(self, system: System, policy: str = "reset") -> None:
        if policy not in POLICIES:
            raise OptionsError(f"policy {policy!r} is unknown; use {' or '.join(POLICIES)}")
        self.system, self.policy = system, policy
        self.comps: dict[str, FmuComponent] = {}
        try:
            for name, comp in system.components.items():
                self.comps[name] = open_fmu(name, comp.source)
        except BaseException:
            self.close()
            raise
        self._raw = {name: c.md for name, c in self.comps.items()}  # as read: arrays may be sized by parameters
        self._sized: dict[str, Any] | None = None  # the structural values the components' dimensions follow
        self._sizing_problems: list = []
        self._size(system)
        self.runs = 0
        self._live = False  # the instances of the last run are still there, to be reset
        self._usable = True

    @property
    def usable(self) -> bool:
        """Whether another run may follow (see the module docstring)."""
        return self._usable

    def _size(self, system: System) -> None:
        """Fix the dimensions of the arrays that structural parameters size from ``system``'s values
        (:func:`~cosim.fmi.structural.resolve`); the checks and the wiring follow them. Nothing changes
        when the values are those of the last call."""
        sized = {name: structural_values(self.comps[name].variables, system.components[name].parameters)
                 for name in self._raw}
        if sized == self._sized:
            return
        self._sized, self._sizing_problems = sized, []
        for name, comp in self.comps.items():
            md, problems = resolve(self._raw[name], system.components[name].parameters, name)
            comp.adopt(md)
            self._sizing_problems += problems
        self.mds = {name: c.md for name, c in self.comps.items()}
        self._structure = structure_problems(system, self.mds)  # the same for every run of these dimensions
        self._wiring: Wiring | None = None

    def with_parameters(self, settings: Mapping[str, Any]) -> System:
        """The session's system with ``{"comp.param": value}`` set on top of its own parameters.

        Raises
        ------
        SystemCheckError
            A name without a dot or with an unknown component.
        """
        return self.system.with_parameters(settings)

    def run(self, out_dir: Path, options: RunOptions | None = None, settings: Mapping[str, Any] | None = None) -> Run:
        """One run, with ``settings`` (``{"comp.param": value}``) over the system's parameters.

        Writes ``results.csv`` and ``summary.json`` into ``out_dir`` and returns the summary.

        Raises
        ------
        SystemCheckError
            Problems found by the checks (nothing has run); warnings are returned in the summary.
        OptionsError
            Bad options (nothing has run).
        SessionError
            The session is not usable any more.
        """
        if not self._usable:
            raise SessionError(f"session of {self.system.name}: an instance of the last run cannot be called "
                               "again (a fatal status or a hung step); load the system again")
        options = options or RunOptions()
        system = self.with_parameters(settings or {})
        self._size(system)
        grid = grid_of(system, options.check())
        problems = self._sizing_problems + self._structure + parameter_problems(system, self.mds)
        for check in options.checks:  # a model's own rules, e.g. its parameter classes' bounds
            problems += check(system, self.mds)
        errors = [p for p in problems if p.level == "error"]
        if errors:  # before the wiring, which takes every connection's ends to exist
            raise SystemCheckError(errors)
        if self._wiring is None:
            self._wiring = Wiring.of(self.system, self.mds)
        self._wiring.check_rates(grid.rates)
        refused = refusals(scheme_of(options.algorithm), grid, self.comps)  # what the algorithm needs of the FMUs
        if refused:
            raise OptionsError("; ".join(refused))
        warnings = [str(p) for p in problems if p.level == "warning"]
        notes = [str(p) for p in problems if p.level == "note"]
        if options.report is not None:
            for line in warnings + notes:
                options.report(line)
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        started = time.perf_counter()
        router = LogRouter()
        try:
            self._renew(router)
            run = Execution(system, self.comps, options, out_dir, grid, self._wiring)
            summary = run.execute()
            self.runs += 1
            self._usable = not run.abandoned and all(c.reusable for c in self.comps.values())
            if not self._usable or self.policy == "instantiate":
                for c in self.comps.values():
                    c.free()
                self._live = False
        finally:
            router.release()
        summary.warnings, summary.notes = warnings, notes
        summary.wall_time_s = time.perf_counter() - started
        summary.write(out_dir / "summary.json")
        return Run(summary.as_dict(), out_dir, options.observers)

    def _renew(self, router: LogRouter) -> None:
        """Every instance as just instantiated: reset the last run's, or instantiate."""
        for c in self.comps.values():
            if self._live:
                try:
                    c.reset(router)
                    continue
                except FmiError:
                    if not c.reusable:
                        raise
                    c.free()
            c.instantiate(router)
        self._live = True

    def close(self) -> None:
        """Free every instance, unload every binary, remove every extraction folder."""
        for c in self.comps.values():
            c.close()
        self._live = False

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def simulate(system: System, out_dir: Path, options: RunOptions | None = None) -> Run:
    """Run ``system`` once and write ``results.csv`` and ``summary.json`` into ``out_dir``; the run's
    :class:`~cosim.engine.result.Run`: its summary (``run["status"]``), its folder, its columns and plots.

    The run always returns its summary: with ``step_timeout`` set, the steps run in a thread of
    their own, and a step that overruns ends the run with status ``timeout`` while the caller gets
    the summary back (the hung FMU's instance is left as it is: its call cannot be interrupted).

    Raises
    ------
    FmuLoadError
        An FMU file that cannot be used (before anything runs).
    SystemCheckError
        Problems found by the checks (before anything runs); warnings are returned in the summary.
    OptionsError
        A step or stop time that does not fit.
    """
    options = options or RunOptions()
    # the FMU files are read (an FMU that cannot be used is refused before a word on the options), then bad
    # options are refused before any binary is loaded
    with Session(system, policy="instantiate") as session:
        grid_of(system, options.check())
        return session.run(out_dir, options)

