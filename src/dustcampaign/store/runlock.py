"""One process at a time per run: a lock file that names the host, pid and start time of its holder.

The lock appears by a hard link of a file already holding "<host> <pid> <start>" (atomic, and safe on
NFS), so it is never seen empty. A lock whose holder is a dead process on this host is stale and is
broken by the next process that wants it; so is one whose pid now belongs to another process (its
start time, from /proc/<pid>/stat, differs: the pid was reused, after a reboot say; a lock of an older
dustcampaign names no start time, and its pid is another's if that started after the lock), and one that names
no holder at all (empty or garbled, by a crash of the file system) once it is older than
STALE_UNREADABLE_SECONDS. A lock of another host is never broken here (that host may be running the
run; only it can tell). Breakers on one host are serialised by flock on the stale file, and each checks
that the file it judged is still the one at the path before removing it.
"""

from __future__ import annotations

import fcntl
import os
import socket
import time
from dataclasses import dataclass
from pathlib import Path

HOST = socket.gethostname()
# a lock file that names no holder is never one being written (see above); past this age it is stale
STALE_UNREADABLE_SECONDS = 30.0


@dataclass(frozen=True)
class Holder:
    host: str
    pid: int
    started: int | None = None  # the process's start time, clock ticks after boot (None: an older lock)

    def __str__(self) -> str:
        return f"{self.host}:{self.pid}"

    @property
    def here(self) -> bool:
        return self.host == HOST

    @property
    def alive(self) -> bool:
        """False only when known dead: a process of this host that no longer runs, or whose pid now
        belongs to a process started at another time."""
        if not self.here:
            return True
        if not pid_alive(self.pid):
            return False
        now = process_start(self.pid)
        return self.started is None or now is None or now == self.started


def me() -> Holder:
    """This process as a lock's holder."""
    return Holder(HOST, os.getpid(), process_start(os.getpid()))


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
        offer = self.path.with_name(f"{self.path.name}.{HOST}.{os.getpid()}")
        offer.write_text(_format(me()))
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
        if self.held and holder(self.path) == me():
            self.path.unlink(missing_ok=True)
        self.held = False


def _format(owner: Holder) -> str:
    return f"{owner.host} {owner.pid}" + ("" if owner.started is None else f" {owner.started}") + "\n"


def _parse(text: str) -> Holder | None:
    """The holder a lock file names: "<host> <pid> <start>", or "<host> <pid>" of an older lock."""
    words = text.split()
    if len(words) not in (2, 3) or not all(word.isdigit() for word in words[1:]):
        return None
    return Holder(words[0], int(words[1]), int(words[2]) if len(words) == 3 else None)


def _break_if_stale(path: Path) -> bool:
    """Remove the lock at `path` if it is stale (module docstring); True if it is gone now."""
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
        if owner is None:
            if time.time() - judged.st_mtime < STALE_UNREADABLE_SECONDS:
                return False
        elif not owner.here or (owner.alive and not _started_after(owner, judged.st_mtime)):
            return False
        os.unlink(path)
        return True
    finally:
        os.close(fd)


def process_start(pid: int) -> int | None:
    """When process `pid` of this host started, in clock ticks after boot (/proc/<pid>/stat field 22);
    None where that cannot be read."""
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[19])
    except (OSError, ValueError, IndexError):
        return None


def _started_after(owner: Holder, written: float) -> bool:
    """Whether the process with the pid of a lock that names no start time (an older one) started after
    the lock was written [Unix time], so cannot be its holder (a second's slack for the clock's ticks)."""
    if owner.started is not None:
        return False
    ticks = process_start(owner.pid)
    try:
        boot = next(int(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                    if line.startswith("btime "))
    except (OSError, StopIteration, ValueError, IndexError):
        return False
    return ticks is not None and boot + ticks / os.sysconf("SC_CLK_TCK") > written + 1.0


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
