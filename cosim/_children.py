"""A child process that keeps one end of a pipe and stops with everything it started, on POSIX and on Windows.

What the sweep's workers need of the system, in one place:

* **the pipe**: a duplex :func:`multiprocessing.Pipe`, whose child end the child inherits (``pass_fds`` on
  POSIX; on Windows the named pipe's handle made inheritable and listed in the start-up information's
  ``handle_list``, so that no other handle of the parent leaks into it), and reopens with :func:`reopen`;
* **its own group**: on POSIX a session of its own, so that a Ctrl-C at the terminal reaches the parent
  only; on Windows no console (``CREATE_NO_WINDOW``) and a process group of its own, so that neither
  Ctrl-C nor Ctrl-Break reaches it;
* **stopping it with what it started**: on POSIX ``killpg`` of its session; on Windows the job object the
  child is assigned to, terminated whole, and closed with the parent (``KILL_ON_JOB_CLOSE``), so that no
  child outlives a parent that died.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from multiprocessing import Pipe
from multiprocessing.connection import Connection
from typing import IO, Any

__all__ = ["Child", "reopen", "stop_signals"]

WINDOWS = sys.platform == "win32"


class Child:
    """A running child, started by :meth:`start`, with the parent's end of its pipe in :attr:`connection`."""

    def __init__(self, proc: subprocess.Popen, connection: Connection, job: Any = None) -> None:
        self.proc = proc
        self.connection = connection
        self._job = job

    @classmethod
    def start(cls, args: list[str], log: IO[bytes], env: dict[str, str]) -> Child:
        """Run ``args`` followed by the child end's number, with standard output and error into ``log``."""
        parent, child = Pipe(duplex=True)
        end = child.fileno()
        try:
            if WINDOWS:
                os.set_handle_inheritable(end, True)
                info = subprocess.STARTUPINFO(lpAttributeList={"handle_list": [end]})
                flags = subprocess.CREATE_NO_WINDOW | subprocess.CREATE_NEW_PROCESS_GROUP
                proc = subprocess.Popen([*args, str(end)], stdin=subprocess.DEVNULL, stdout=log, stderr=log, env=env,
                                        startupinfo=info, creationflags=flags)
                job = _job_of(proc)
            else:
                proc = subprocess.Popen([*args, str(end)], pass_fds=(end,), stdin=subprocess.DEVNULL, stdout=log,
                                        stderr=log, start_new_session=True, env=env)
                job = None
        finally:
            child.close()
        return cls(proc, parent, job)

    def kill(self) -> None:
        """Stop the child at once, and anything it started."""
        with contextlib.suppress(OSError):
            if WINDOWS:
                if self._job is not None:
                    _kernel32().TerminateJobObject(self._job, 1)
                self.proc.kill()
            else:
                os.killpg(self.proc.pid, signal.SIGKILL)

    def close(self) -> None:
        """Free what the parent holds of the child (its job object); the process must have ended."""
        if self._job is not None:
            _kernel32().CloseHandle(self._job)
            self._job = None


def reopen(number: str) -> Connection:
    """The child's end of the pipe, from the number :meth:`Child.start` gave it."""
    if WINDOWS:
        from multiprocessing.connection import PipeConnection

        return PipeConnection(int(number))
    return Connection(int(number))


def stop_signals() -> tuple[signal.Signals, ...]:
    """The signals that stop a run or a sweep from outside: SIGINT and SIGTERM, and on Windows Ctrl-Break's
    SIGBREAK."""
    return tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGBREAK") if hasattr(signal, name))


# ------------------------------------------------------------------------------------------ Windows' job objects
_JOB_OBJECT_EXTENDED_LIMIT_INFORMATION = 9
_JOB_OBJECT_LIMIT_KILL_ON_JOB_CLOSE = 0x2000
_PROCESS_ALL_ACCESS = 0x1F0FFF


def _kernel32() -> Any:
    import ctypes

    return ctypes.WinDLL("kernel32", use_last_error=True)


def _job_of(proc: subprocess.Popen) -> Any:
    """A job object holding ``proc`` that ends with its last handle, or ``None`` where the system refuses one (a
    process already in a job that forbids nesting, before Windows 8): then only the child itself is stopped."""
    import ctypes
    from ctypes import wintypes

    class _Basic(ctypes.Structure):
        _fields_ = [("PerProcessUserTimeLimit", ctypes.c_int64), ("PerJobUserTimeLimit", ctypes.c_int64),
                    ("LimitFlags", wintypes.DWORD), ("MinimumWorkingSetSize", ctypes.c_size_t),
                    ("MaximumWorkingSetSize", ctypes.c_size_t), ("ActiveProcessLimit", wintypes.DWORD),
                    ("Affinity", ctypes.c_size_t), ("PriorityClass", wintypes.DWORD),
                    ("SchedulingClass", wintypes.DWORD)]

    class _Extended(ctypes.Structure):
        _fields_ = [("BasicLimitInformation", _Basic), ("IoInfo", ctypes.c_uint64 * 6),
                    ("ProcessMemoryLimit", ctypes.c_size_t), ("JobMemoryLimit", ctypes.c_size_t),
                    ("PeakProcessMemoryUsed", ctypes.c_size_t), ("PeakJobMemoryUsed", ctypes.c_size_t)]

    k32 = _kernel32()
    k32.CreateJobObjectW.restype = wintypes.HANDLE
    k32.OpenProcess.restype = wintypes.HANDLE
    job = k32.CreateJobObjectW(None, None)
    if not job:
        return None
    limits = _Extended()
    limits.BasicLimitInformation.LimitFlags = _JOB_OBJECT_LIMIT_KILL_ON_JOB_CLOSE
    k32.SetInformationJobObject(wintypes.HANDLE(job), _JOB_OBJECT_EXTENDED_LIMIT_INFORMATION, ctypes.byref(limits),
                                ctypes.sizeof(limits))
    process = k32.OpenProcess(_PROCESS_ALL_ACCESS, False, proc.pid)
    assigned = bool(process) and k32.AssignProcessToJobObject(wintypes.HANDLE(job), wintypes.HANDLE(process))
    if process:
        k32.CloseHandle(wintypes.HANDLE(process))
    if not assigned:
        k32.CloseHandle(wintypes.HANDLE(job))
        return None
    return wintypes.HANDLE(job)
