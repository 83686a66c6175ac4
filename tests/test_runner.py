"""One run's failure paths without the engine: a full disk while recording a failure, a run another
process holds or has finished, and an engine killed by a signal. None of them may raise."""

from __future__ import annotations

import errno
import os

import pytest

from dustcampaign.errors import DustError
from dustcampaign.store.store import FAILURE_FILE, Store
from dustcampaign.testing import VERSIONS, committed_run, run_spec
from dustcampaign.workflow import runner
from dustcampaign.workflow.executors import run_tasks
from dustcampaign.workflow.runner import RunTask, execute_run


def task_for(store: Store, seed: int = 0, expected_state: str = "pending") -> RunTask:
    spec = run_spec(seed=seed)
    return RunTask(spec.model_dump_json(), spec.run_id(VERSIONS), str(store.root), "unused.h5", 1, VERSIONS,
                   expected_state)


@pytest.fixture
def store(tmp_path):
    store = Store(tmp_path / "store")
    store.create()
    return store


@pytest.fixture
def full_disk_for_failures(monkeypatch):
    """Every run fails before the engine, and recording its failure meets a full disk."""
    write_json_atomic = runner.write_json_atomic

    def no_space(path, data):
        if path.name == FAILURE_FILE:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        write_json_atomic(path, data)

    def prepare_fails(spec, aggregate_path, workdir, projectile_path=None):
        raise DustError("the aggregate is gone")

    monkeypatch.setattr(runner, "write_json_atomic", no_space)
    monkeypatch.setattr(runner, "prepare_run", prepare_fails)


def test_a_full_disk_while_recording_a_failure_leaves_the_run_pending(store, full_disk_for_failures):
    task = task_for(store)
    result = execute_run(task)
    assert result.state == "failed"
    assert "the aggregate is gone" in result.message
    assert "No space left on device" in result.message and "stays pending" in result.message
    assert store.state(task.run_id) == "pending"
    assert not list(store.runs_dir.iterdir()), "no scratch directory or lock left behind"


def test_a_full_disk_does_not_stop_the_other_runs(store, full_disk_for_failures):
    tasks = [task_for(store, seed) for seed in range(3)]
    results = [result for _, result in run_tasks(execute_run, tasks, "local", workers=1)]
    assert [r.state for r in results] == ["failed"] * 3


def test_a_run_another_process_holds_is_skipped(store):
    task = task_for(store)
    lock = store.lock(task.run_id)
    assert lock.acquire()
    result = execute_run(task)
    assert result.state == "skipped"
    assert f"running in process {lock.holder()}" in result.message
    assert store.state(task.run_id) == "pending"
    assert lock.holder() is not None  # still the other holder's


def test_a_run_finished_meanwhile_is_skipped(store):
    run_id = committed_run(store)
    task = task_for(store)
    assert task.run_id == run_id
    result = execute_run(task)
    assert (result.state, result.message) == ("skipped", "done meanwhile (another campaign ran it)")


def engine_script(tmp_path, monkeypatch, script: str) -> None:
    """The engine is the shell `script`, and a run's preparation writes nothing."""
    engine = tmp_path / "liggghts-dust"
    engine.write_text(f"#!/bin/sh\n{script}\n")
    engine.chmod(0o755)
    monkeypatch.setenv("DUSTCAMPAIGN_ENGINE", str(tmp_path))
    monkeypatch.setattr(runner, "prepare_run", lambda spec, aggregate_path, workdir, projectile_path=None: None)


def test_an_engine_killed_by_a_signal_is_named(store, tmp_path, monkeypatch):
    engine_script(tmp_path, monkeypatch, "echo 'Setting up run ...' > log.liggghts\nkill -KILL $$")
    task = task_for(store)
    result = execute_run(task)
    assert result.state == "failed"
    assert result.message == ("engine was killed by signal SIGKILL (9): no ERROR line in the log (its last line: "
                              "Setting up run ...)")
    assert store.failure(task.run_id)["exit_code"] == -9


def deck_schedule(deck: str) -> tuple[int, set[int]]:
    """(the step a collision deck ends at, the steps it dumps at) when it runs to its end: its chunk loop
    repeated, each `run N` advancing the step, a frame at every multiple of the dump period in force."""
    lines = [line.split() for line in deck.splitlines() if line.strip() and not line.startswith("#")]
    period = next(int(w[4]) for w in lines if w[:2] == ["dump", "frames"])
    words = [w for w in lines if w[0] in ("run", "dump_modify", "label", "jump", "variable")]
    if ["label", "next_chunk"] in words:
        start, end = words.index(["label", "next_chunk"]), words.index(["jump", "SELF", "next_chunk"])
        loops = next(int(w[3]) for w in words if w[:3] == ["variable", "chunk", "loop"])
        words = words[:start] + words[start + 1:end] * loops + words[end + 1:]
    step, dumps = 0, {0}
    for w in words:
        if w[:3] == ["dump_modify", "frames", "every"]:
            period = int(w[3])
        elif w[0] == "run":
            dumps |= set(range((step // period + 1) * period, step + int(w[1]) + 1, period))
            step += int(w[1])
    return step, dumps


@pytest.mark.parametrize("duration, check, dump, early", [
    (0.3e-6, 0.25e-6, 0.1e-6, False),  # 1.2 chunks
    (0.3e-6, 1.0e-6, 0.1e-6, False),  # less than one chunk
    (0.3e-6, 0.1e-6, 0.5e-6, False),  # the dump interval beyond the duration
    (0.35e-6, 0.05e-6, 0.1e-6, False),  # the duration not a multiple of the dump interval
    (0.35e-6, 0.25e-6, 0.1e-6, False),
    (0.35e-6, 0.1e-6, 0.1e-6, True),  # early stop: the last chunk cut to the duration
    (60e-6, 0.25e-6, 0.25e-6, True),  # the paper's protocol: whole chunks only
])
def test_a_deck_runs_the_duration_and_dumps_its_final_state(duration, check, dump, early):
    from dustcampaign.engine.decks import render_deck
    from dustcampaign.workflow.sweep import Numerics

    numerics = Numerics(timestep=50e-12, duration=duration, dump_interval=dump,
                        early_stop={"enabled": early, "check_interval": check})
    spec = run_spec().model_copy(update={"numerics": numerics})
    deck = render_deck("collision.lmp.j2", runner.deck_parameters(spec, 40))
    n_steps, dump_every = round(duration / 50e-12), round(dump / 50e-12)
    end, dumps = deck_schedule(deck)
    assert end == n_steps
    assert dumps == set(range(0, n_steps + 1, dump_every)) | {n_steps}
    if n_steps % round(check / 50e-12) == 0 and n_steps % dump_every == 0:
        assert "dump_modify" not in deck and deck.count("\nrun ") == 2  # run 0, and the chunk loop's


def test_a_library_error_while_writing_run_h5_is_a_one_line_failure(store, tmp_path, monkeypatch):
    """h5py raises RuntimeError (not OSError) on a full disk, its message over two lines."""
    engine_script(tmp_path, monkeypatch, "exit 0")

    def full_disk(path, *args, **kwargs):
        raise RuntimeError("Can't write data (file write failed: time = Sat Dec 19 19:41:23 2026\n, "
                           "errno = 28, error message = 'No space left on device')")

    monkeypatch.setattr(runner, "write_run", full_disk)
    task = task_for(store)
    result = execute_run(task)
    assert result.state == "failed"
    assert result.message.startswith("RuntimeError: Can't write data (file write failed: time = Sat Dec 19 "
                                     "19:41:23 2026 , errno = 28, error message = 'No space left on device') "
                                     "(in test_runner.py:")
    assert "\n" not in result.message
    assert store.failure(task.run_id)["message"] == result.message
