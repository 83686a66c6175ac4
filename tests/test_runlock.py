"""Run locks: one holder at a time, host, pid and start time named in the file; a dead process's lock on
this host is broken, and one whose pid another process has now, and one naming no holder once it is old;
another host's never; racing breakers of one stale lock let exactly one through."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest

from dustcampaign.store.runlock import HOST, STALE_UNREADABLE_SECONDS, Holder, RunLock, holder, process_start


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_one_holder_at_a_time(tmp_path):
    first, second = RunLock(tmp_path / ".lock-r"), RunLock(tmp_path / ".lock-r")
    assert first.acquire()
    assert holder(tmp_path / ".lock-r") == Holder(HOST, os.getpid(), process_start(os.getpid()))
    assert not second.acquire()  # held by a live process (this one)
    second.release()  # not its lock: nothing happens
    assert (tmp_path / ".lock-r").exists()
    first.release()
    assert not (tmp_path / ".lock-r").exists()
    assert second.acquire()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".lock-r"]  # no offer file left behind


def test_a_dead_process_of_this_host_loses_its_lock(tmp_path):
    (tmp_path / ".lock-r").write_text(f"{HOST} {dead_pid()}\n")
    assert RunLock(tmp_path / ".lock-r").acquire()


def test_another_hosts_lock_is_never_broken(tmp_path):
    (tmp_path / ".lock-r").write_text(f"{HOST}x {dead_pid()}\n")
    assert not RunLock(tmp_path / ".lock-r").acquire()
    assert holder(tmp_path / ".lock-r").host == f"{HOST}x"


def test_a_lock_whose_pid_another_process_has_now_is_broken(tmp_path):
    """The pid of a process of this host that started at another time than the holder did (pid reuse)."""
    live = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE)
    try:
        (tmp_path / ".lock-r").write_text(f"{HOST} {live.pid} {process_start(live.pid) - 1}\n")
        assert not Holder(HOST, live.pid, process_start(live.pid) - 1).alive
        assert RunLock(tmp_path / ".lock-r").acquire()
        (tmp_path / ".lock-s").write_text(f"{HOST} {live.pid} {process_start(live.pid)}\n")
        assert not RunLock(tmp_path / ".lock-s").acquire()  # its own holder, alive
    finally:
        live.communicate(b"")


@pytest.mark.parametrize("text", ["", "garbage!!\n", f"{HOST}\n", f"{HOST} 12 x\n", "\xff\xfe"])
def test_a_lock_naming_no_holder_is_broken_once_it_is_old(tmp_path, text):
    path = tmp_path / ".lock-r"
    path.write_text(text, errors="surrogateescape")
    assert holder(path) is None
    assert not RunLock(path).acquire()  # it may be new: give it the grace period
    old = time.time() - STALE_UNREADABLE_SECONDS - 1
    os.utime(path, (old, old))
    assert RunLock(path).acquire()


RACER = """
import sys, time
from dustcampaign.store.runlock import RunLock
lock = RunLock(sys.argv[1])
time.sleep(max(0.0, float(sys.argv[2]) - time.time()))
print(int(lock.acquire()), flush=True)
sys.stdin.read()  # hold it (alive) until every racer has tried: a winner that died would leave a stale lock
"""


def test_racing_breakers_of_one_stale_lock_let_exactly_one_through(tmp_path):
    path = tmp_path / ".lock-r"
    for _ in range(3):
        path.write_text(f"{HOST} {dead_pid()}\n")
        start = time.time() + 1.5
        procs = [subprocess.Popen([sys.executable, "-c", RACER, str(path), str(start)], stdin=subprocess.PIPE,
                                  stdout=subprocess.PIPE, text=True) for _ in range(6)]
        won = [int(p.stdout.readline()) for p in procs]
        for p in procs:
            p.communicate(timeout=60)
        assert sum(won) == 1, won
        path.unlink()


def test_an_older_lock_whose_pid_started_after_it_is_broken(tmp_path):
    """A lock without a start time (an older dustcampaign's), written before its pid's process started."""
    live = subprocess.Popen([sys.executable, "-c", "import sys; sys.stdin.read()"], stdin=subprocess.PIPE)
    try:
        path = tmp_path / ".lock-r"
        path.write_text(f"{HOST} {live.pid}\n")
        assert not RunLock(path).acquire()  # written after the process started: it may be its holder
        before = time.time() - 3600
        os.utime(path, (before, before))
        assert RunLock(path).acquire()
    finally:
        live.communicate(b"")
