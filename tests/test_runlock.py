"""Run locks: one holder at a time, host and pid named in the file; a dead process's lock on this
host is broken, another host's never; racing breakers of one stale lock let exactly one through."""

from __future__ import annotations

import os
import subprocess
import sys
import time

from dustcampaign.store.runlock import HOST, Holder, RunLock, holder


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_one_holder_at_a_time(tmp_path):
    first, second = RunLock(tmp_path / ".lock-r"), RunLock(tmp_path / ".lock-r")
    assert first.acquire()
    assert holder(tmp_path / ".lock-r") == Holder(HOST, os.getpid())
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


def test_a_lock_naming_no_holder_is_not_broken(tmp_path):
    (tmp_path / ".lock-r").write_text("")
    assert not RunLock(tmp_path / ".lock-r").acquire()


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
