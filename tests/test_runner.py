"""One run's paths that end without the engine: a run another process holds, or has finished since
it was planned, is skipped. None of them may raise."""

from __future__ import annotations

import pytest

from _synthetic import VERSIONS, committed_run, run_spec
from dustcampaign.runner import RunTask, execute_run
from dustcampaign.store import Store


def task_for(store: Store, seed: int = 0, expected_state: str = "pending") -> RunTask:
    spec = run_spec(seed=seed)
    return RunTask(spec.model_dump_json(), spec.run_id(VERSIONS), str(store.root), "unused.h5", 1, VERSIONS,
                   expected_state)


@pytest.fixture
def store(tmp_path):
    store = Store(tmp_path / "store")
    store.create()
    return store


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
