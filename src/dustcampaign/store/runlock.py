"""One process at a time per run: a lock file that names the host and pid holding it.

The lock appears by a hard link of a file already holding "<host> <pid>" (atomic, and safe on NFS),
so it is never seen empty. A lock whose holder is a dead process on this host is stale and is
broken by the next process that wants it; a lock of another host is never broken here (that host
may be running the run; only it can tell). Breakers on one host are serialised by flock on the
stale file, and each checks that the file it judged is still the one at the path before removing it.
"""

from __future__ import annotations

import fcntl
import os
import socket
from dataclasses import dataclass
from pathlib import Path

HOST = socket.gethostname()


@dataclass(frozen=True)
class Holder:
    host: str
    pid: int

    def __str__(self) -> str:
        return f"{self.host}:{self.pid}"

    @property
    def here(self) -> bool:
        return self.host == HOST

    @property
    def alive(self) -> bool:
        """False only when known dead: a process of this host that no longer runs."""
        return not self.here or pid_alive(self.pid)


def holder(path: Path) -> Holder | None:
    """Who holds the lock at `path` (None: no lock, or one that names no holder)."""
    try:
        return _parse(Path(path).read_text())
    except (OSError, UnicodeDecodeError):
        return None


class RunLock:
    """The lock at `path`; `acquire()` says whether this process now holds it."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.held = False

    def acquire(self) -> bool:
        me = f"{HOST} {os.getpid()}\n"
        offer = self.path.with_name(f"{self.path.name}.{HOST}.{os.getpid()}")
        offer.write_text(me)
        try:
            for _ in range(3):
                try:
                    os.link(offer, self.path)
                except FileExistsError:
                    if not _break_if_stale(self.path):
                        return False
                    continue
                self.held = True
                return True
            return False
        finally:
            offer.unlink(missing_ok=True)

    def holder(self) -> Holder | None:
        return holder(self.path)

    def release(self) -> None:
        if self.held and holder(self.path) == Holder(HOST, os.getpid()):
            self.path.unlink(missing_ok=True)
        self.held = False


def _parse(text: str) -> Holder | None:
    host, _, pid = text.strip().rpartition(" ")
    return Holder(host, int(pid)) if host and pid.isdigit() else None


def _break_if_stale(path: Path) -> bool:
    """Remove the lock at `path` if a dead process of this host holds it; True if it is gone now."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        judged = os.fstat(fd)
        try:
            now = os.stat(path)
        except FileNotFoundError:
            return True
        if (now.st_dev, now.st_ino) != (judged.st_dev, judged.st_ino):
            return True  # another breaker replaced it meanwhile: try to take it again
        owner = _parse(os.read(fd, 4096).decode(errors="replace"))
        if owner is None or not owner.here or owner.alive:
            return False
        os.unlink(path)
        return True
    finally:
        os.close(fd)


def pid_alive(pid: int) -> bool:
    """True while process `pid` of this host runs (a zombie, killed but not yet reaped, counts as dead)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return True
    return stat.rpartition(")")[2].split()[0] != "Z"
