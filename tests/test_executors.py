"""The local pool: when the process that runs it is killed, its workers do not stay behind waiting on
a pipe (nor keep their engines running)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dustcampaign.store.runlock import pid_alive

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")

MAIN = """
import subprocess
from dustcampaign.workflow.executors import run_local
for _ in run_local(subprocess.run, [["sleep", "120"], ["sleep", "120"], ["sleep", "120"]], 2):
    pass
"""


def children(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def wait_for(condition, seconds: float):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.05)
    return condition()


def test_workers_and_their_children_end_with_the_killed_main_process():
    main = subprocess.Popen([sys.executable, "-c", MAIN])
    try:
        def busy_workers():  # the pool's workers that have started their sleep; both, or nothing yet
            busy = [w for w in children(main.pid) if children(w)]
            return busy if len(busy) == 2 else []

        workers = wait_for(busy_workers, 30)
        assert len(workers) == 2, children(main.pid)
        sleeps = [c for w in workers for c in children(w)]
        os.kill(main.pid, signal.SIGKILL)
        main.wait()
        assert wait_for(lambda: not any(pid_alive(p) for p in workers + sleeps), 10), "workers left behind"
    finally:
        if main.poll() is None:
            main.kill()
