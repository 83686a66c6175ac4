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
    sys.unraisablehook = _one_line
    try:
        report = ("result", call(func, task))
    except Exception as exc:
        report = ("raised", f"{type(exc).__name__}: {exc}")
    sender.send(report)
    sender.close()


def _one_line(unraisable) -> None:
    """An exception Python can only ignore (h5py closing a file on a full disk) as one line on stderr, not
    a traceback amid the campaign's progress."""
    print(f"warning: {unraisable.exc_type.__name__} ignored ({' '.join(str(unraisable.exc_value).split())})",
          file=sys.stderr)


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
