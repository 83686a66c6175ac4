"""A local worker: one task in a process of its own, which ends when the process that started it dies.

Without this, killing `campaign run` (SIGKILL, or a node's OOM killer) left its pool workers
waiting on a pipe that no one would write to again, and their engines running. On Linux the
worker asks the kernel for SIGUSR1 when its parent dies (prctl PR_SET_PDEATHSIG; a signal of its
own, as the kernel may send it before the worker is reparented, so getppid cannot tell). An idle
worker then exits at once; a busy one unwinds its task first (subprocess.run kills the engine, the
run's lock is released) and exits after it. Elsewhere nothing changes.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

_PR_SET_PDEATHSIG = 1
_DEATH_SIGNAL = signal.SIGUSR1
_busy = False
_parent_gone = False


def die_with_parent(parent_pid: int) -> None:
    """Pool initializer: _DEATH_SIGNAL when the process `parent_pid` dies, handled as described above."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, _DEATH_SIGNAL, 0, 0, 0) != 0:
            return
    except (OSError, AttributeError):  # not Linux
        return
    signal.signal(_DEATH_SIGNAL, _on_parent_death)
    if os.getppid() != parent_pid:  # it died before we asked
        os._exit(1)


def serve(sender: Connection, parent_pid: int, func: Callable[[Any], Any], task: Any) -> None:
    """A worker process's life: `func(task)`, its result sent back as ("result", value), or what it
    raised as ("raised", "Type: message"); nothing is sent if the process dies first."""
    die_with_parent(parent_pid)
    ignored_exceptions_as_one_line()
    try:
        report = ("result", call(func, task))
    except Exception as exc:
        report = ("raised", f"{type(exc).__name__}: {exc}")
    sender.send(report)
    sender.close()


_last_ignored: str | None = None


def ignored_exceptions_as_one_line() -> None:
    """In this process, an exception that can only be ignored or printed is one line on stderr."""
    sys.unraisablehook = _one_line
    sys.excepthook = _one_line_printed


def _one_line(unraisable) -> None:
    """An exception Python can only ignore (h5py closing a file on a full disk) as one line on stderr, not
    a traceback amid the campaign's progress."""
    _say_ignored(unraisable.exc_type, unraisable.exc_value)


def _one_line_printed(exc_type, exc_value, traceback) -> None:
    """The same for an exception printed rather than raised: a Cython __dealloc__ (h5py's ObjectID) prints
    its full traceback through sys.excepthook and then hands the same exception to sys.unraisablehook, so
    the two say it once between them."""
    _say_ignored(exc_type, exc_value)


def _say_ignored(exc_type, exc_value) -> None:
    global _last_ignored
    line = f"warning: {exc_type.__name__} ignored ({' '.join(str(exc_value).split())})"
    if line != _last_ignored:
        print(line, file=sys.stderr)
    _last_ignored = line


def call(func: Callable[[Any], Any], task: Any) -> Any:
    """func(task) in a worker; the worker exits after it if its parent died meanwhile."""
    global _busy
    _busy = True
    try:
        return func(task)
    finally:
        _busy = False
        if _parent_gone:
            os._exit(1)


def _on_parent_death(signum, frame) -> None:
    global _parent_gone
    _parent_gone = True
    if not _busy:
        os._exit(1)
    raise SystemExit(1)
