"""The local pool: when the process that runs it is killed, its workers do not stay behind waiting on
a pipe (nor keep their engines running); a worker that dies or raises loses its own task only, and a
worker killed outright leaves no engine running."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dustcampaign.store.runlock import pid_alive
from dustcampaign.workflow.executors import TaskLost, run_local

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


def die_or_answer(task: str) -> str:
    """A task for a worker: "kill" kills its worker outright, "raise" raises, anything else is answered."""
    if task == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    if task == "raise":
        raise RuntimeError("Can't write data\n(errno = 28)")
    return f"{task} done in {os.getpid()}"


def test_a_worker_that_dies_or_raises_loses_only_its_task():
    results = dict(run_local(die_or_answer, ["a", "kill", "b", "raise", "c", "kill", "d"], 2))
    assert results.keys() == {"a", "kill", "b", "raise", "c", "d"}
    assert results["kill"] == TaskLost("its worker process was killed by signal SIGKILL (9) before it finished "
                                       "(the kernel's out-of-memory killer sends SIGKILL)")
    assert results["raise"] == TaskLost("its worker raised RuntimeError: Can't write data\n(errno = 28)")
    answers = [results[task] for task in "abcd"]
    assert all(answer.startswith(f"{task} done in") for task, answer in zip("abcd", answers, strict=True))
    assert len({answer.split()[-1] for answer in answers}) == 4, "each task in a fresh process"


ENGINE_OF_A_WORKER = """
import sys
from dustcampaign.engine.launch import run_deck
print("started", flush=True)
run_deck("sleep", sys.argv[1])
"""


def test_a_worker_killed_outright_leaves_no_engine_running(tmp_path, monkeypatch):
    engine = tmp_path / "liggghts-dust"
    engine.write_text("#!/bin/sh\nexec sleep 120\n")
    engine.chmod(0o755)
    monkeypatch.setenv("DUSTCAMPAIGN_ENGINE", str(tmp_path))
    worker = subprocess.Popen([sys.executable, "-c", ENGINE_OF_A_WORKER, str(tmp_path / "work")],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert worker.stdout.readline() == "started\n"
        engines = wait_for(lambda: children(worker.pid), 30)
        assert engines, "the engine did not start"
        worker.kill()
        worker.wait()
        assert wait_for(lambda: not any(pid_alive(p) for p in engines), 10), "the engine outlived its worker"
    finally:
        if worker.poll() is None:
            worker.kill()
