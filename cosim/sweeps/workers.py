"""Long-lived worker processes: each loads a system's FMUs once and runs many parameter sets.

A :class:`WorkerProcess` is a child Python process (``python -m cosim.sweeps.workers``) driven over
a duplex pipe (:mod:`cosim._children`: the same on POSIX and on Windows). It keeps one
:class:`~cosim.engine.session.Session` per system, keyed by the SSP file's digest, so one worker serves
the runs of several sweeps; between runs the session resets its instances.

Isolation: the child runs the FMUs, the parent only waits for its answer.

* A run that takes longer than its timeout: the child is killed (status ``timeout``).
* A child that dies during a run (a segmentation fault in an FMU, ``os._exit``...): status
  ``crashed``, with the signal or exit code and the last line the child wrote on standard error.
* A run after which an instance cannot be called again (a fatal status, see
  :attr:`cosim.engine.session.Session.usable`): the child answers, then exits.

A run's summary carries ``worker``: the child's process id and whether the run had to load the
system (``loaded_system``), which tells a reused worker from a new one.

In every case the next run starts a new child. Children run in a session (on Windows, a process
group with no console) of their own, so a Ctrl-C or Ctrl-Break at the terminal reaches the parent
only, which then stops them (:meth:`WorkerProcess.close`); a child whose parent is gone sees its
pipe close and exits.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path

from .._children import Child, reopen, stop_signals
from ..engine.schemes import DEFAULT_ALGORITHM

__all__ = ["Job", "WorkerProcess", "close_all", "serve"]


@dataclass(frozen=True)
class Job:
    """One run, as sent to a worker (picklable)."""

    index: int
    ssp: str  # path of the system's .ssp archive where the worker runs
    digest: str  # SHA-256 of that file: the key of the worker's loaded system
    settings: dict[str, str] = field(default_factory=dict)
    stop: float | None = None
    step: float | None = None
    algorithm: str = DEFAULT_ALGORITHM
    keep: str | None = None  # folder for the run's results.csv (every 10 ms) and summary.json; else only metrics
    observers: tuple = ()  # RunOptions.observers of the run (ObserverSpec: picklable)
    checks: tuple = ()  # RunOptions.checks of the run


class WorkerProcess:
    """A child process that runs :class:`Job` after job; started on first use, replaced when it ends.

    Parameters
    ----------
    label : str
        Names the worker in messages.
    """

    def __init__(self, label: str = "worker") -> None:
        self.label = label
        self.started = 0  # children started so far (1 + replacements)
        self._child: Child | None = None
        self._pipe: Connection | None = None  # to the child, while it may be sent a job
        self._dir: Path | None = None

    # ---------------------------------------------------------------------------- the child
    def start(self) -> None:
        """Start the child now (it imports the engine while the parent goes on)."""
        if self._child is not None:
            return
        self._dir = Path(tempfile.mkdtemp(prefix="quadfmu-worker-"))
        # every extraction folder of the child lands here (TMPDIR on POSIX, TMP and TEMP on Windows)
        env = dict(os.environ, TMPDIR=str(self._dir), TMP=str(self._dir), TEMP=str(self._dir))
        with open(self._dir / "stderr.txt", "wb") as log:
            self._child = Child.start([sys.executable, "-m", "cosim.sweeps.workers"], log, env)
        self._pipe = self._child.connection
        self.started += 1

    @property
    def _proc(self) -> subprocess.Popen | None:
        return self._child.proc if self._child is not None else None

    @property
    def pid(self) -> int | None:
        """The running child's process id."""
        return self._proc.pid if self._proc is not None else None

    def run(self, job: Job, timeout: float) -> dict:
        """Run ``job`` in the child within ``timeout`` seconds of wall time; the run's summary.

        A run that could not be completed by the child returns a summary with ``status``
        ``timeout`` or ``crashed`` and a ``message``; the child is then replaced.
        """
        self.start()
        try:
            self._pipe.send(("run", job))
        except OSError:  # the child is gone already (died between two runs)
            return self._died(job)
        if not self._pipe.poll(timeout):
            self._stop(kill=True)
            return {"status": "timeout", "message": f"run exceeded the timeout of {timeout:g} s"}
        try:
            summary, usable = self._pipe.recv()
        except (EOFError, OSError):
            return self._died(job)
        if not usable:
            self._stop(kill=False)
        return summary

    def _died(self, job: Job) -> dict:
        code = self._proc.wait() if self._proc is not None else None
        detail = self._last_words()
        self._stop(kill=True)
        how = _ending(code)
        return {"status": "crashed",
                "message": f"{self.label}: the worker process died during run {job.index} ({how})"
                           + (f": {detail}" if detail else "")}

    def _last_words(self) -> str:
        if self._dir is None:
            return ""
        try:
            lines = (self._dir / "stderr.txt").read_text(encoding="utf-8", errors="replace").splitlines()
        except OSError:
            return ""
        lines = [ln.strip() for ln in lines if ln.strip()]
        return lines[-1][:300] if lines else ""

    def _stop(self, kill: bool) -> None:
        child, self._child = self._child, None
        if self._pipe is not None:
            with contextlib.suppress(OSError):
                self._pipe.close()
        self._pipe = None
        if child is not None:
            if kill:
                child.kill()  # the child and anything it started
            try:
                child.proc.wait(timeout=30.0)
            except subprocess.TimeoutExpired:
                child.proc.kill()
                child.proc.wait()
            child.close()
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    def ask_to_exit(self) -> None:
        """Tell the child to exit when its current job ends, without waiting (:meth:`close` waits); the pipe to
        the child is closed after, so that it is told once."""
        if self._proc is not None and self._pipe is not None:
            with contextlib.suppress(OSError):
                self._pipe.send(("exit", None))
                self._pipe.close()
            self._pipe = None

    def close(self) -> None:
        """Ask the child to exit (it frees its instances), or kill it if it does not within 10 s."""
        self.ask_to_exit()
        if self._proc is not None:
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._proc.wait(timeout=10.0)
        self._stop(kill=self._proc is not None and self._proc.poll() is None)

    def kill(self) -> None:
        """Stop the child at once (an interrupted sweep)."""
        self._stop(kill=True)


def _ending(code: int | None) -> str:
    """How a child ended, from its exit code: a POSIX signal, or a Windows exception status (0xC0000005...)."""
    if code is not None and code < 0:
        with contextlib.suppress(ValueError):
            return f"killed by {signal.Signals(-code).name}"
    if code is not None and code >= 0xC0000000:
        return f"exit code {code:#010X}"
    return f"exit code {code}"


def close_all(procs: list[WorkerProcess]) -> None:
    """Close every worker, the children exiting at once rather than one after the other."""
    for p in procs:
        p.ask_to_exit()
    for p in procs:
        p.close()


# -------------------------------------------------------------------------------- child side
def serve(inbox: Connection, outbox: Connection) -> None:
    """The child's loop: run each job received on ``inbox``, answer ``(summary, usable)`` on ``outbox``."""
    from ..engine.session import Session

    sessions: dict[str, Session] = {}
    scratch = Path(tempfile.mkdtemp(prefix="quadfmu-runs-"))
    try:
        while True:
            try:
                kind, job = inbox.recv()
            except (EOFError, OSError):
                break
            if kind != "run":
                break
            summary, usable = _execute(job, sessions, scratch)
            outbox.send((summary, usable))
            if not usable:
                break
    finally:
        for session in sessions.values():
            session.close()
            if session.system.extracted is not None:
                shutil.rmtree(session.system.extracted, ignore_errors=True)
        shutil.rmtree(scratch, ignore_errors=True)


def _execute(job: Job, sessions: dict, scratch: Path) -> tuple[dict, bool]:
    from ..engine.options import RunOptions
    from ..engine.session import Session
    from ..errors import CosimError, SystemCheckError
    from ..system.ssp import read_ssp

    session = sessions.get(job.digest)
    loaded = session is None
    try:
        if session is None:
            system, extracted = read_ssp(Path(job.ssp))
            system.extracted = extracted
            session = sessions[job.digest] = Session(system)
        stop = job.stop if job.stop is not None else session.system.stop
        options = RunOptions(stop=job.stop, step=job.step, algorithm=job.algorithm, observers=job.observers,
                             checks=job.checks,
                             output_interval=0.01 if job.keep or stop is None else stop)
        summary = session.run(Path(job.keep) if job.keep else scratch, options, job.settings)
    except SystemCheckError as exc:
        return {"status": "refused", "message": "; ".join(str(p) for p in exc.problems)}, True
    except (CosimError, ValueError) as exc:  # a file that cannot be used, options that do not fit
        return {"status": "refused", "message": str(exc)}, True
    except Exception as exc:  # anything else: say it, and let a new process take the next run
        return {"status": "failed", "message": f"{type(exc).__name__}: {exc}"}, False
    summary["worker"] = {"pid": os.getpid(), "loaded_system": loaded}  # not in runs.csv: for sweep.json
    return summary, session.usable


def _main(argv: list[str]) -> int:
    for sig in stop_signals():
        if sig != signal.SIGTERM:
            signal.signal(sig, signal.SIG_IGN)  # the parent decides when the child stops
    pipe = reopen(argv[0])
    import cosim.engine.session  # noqa: F401  (the engine's imports, before the first job)

    serve(pipe, pipe)  # frees every instance and removes the child's files
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)  # nothing is left to finalise: the parent waits for this exit alone


if __name__ == "__main__":
    sys.exit(_main(sys.argv[1:]))
