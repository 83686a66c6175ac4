"""Executors: run independent tasks on a local process pool, a Dask cluster, or Slurm jobs.

They only schedule: a task is a picklable function and argument, and its result comes back
as it finishes. Nothing here knows about runs, stores or the engine.

A worker may have a deadline (a Slurm job's walltime less a margin) in $DUSTCAMPAIGN_DEADLINE, as
Unix time: the task itself must stop by then (`time_left`), and a Dask worker past it takes no task.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from ..errors import DustError
from . import poolworker
from .deadline import time_left

if TYPE_CHECKING:
    from .sweep import Cluster

@dataclass(frozen=True)
class TaskLost:
    """The result of a task the cluster could not carry out: its workers died, or it raised."""

    message: str


def default_workers() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def run_local(
    func: Callable[[Any], Any],
    tasks: Iterable[Any],
    workers: int,
    on_start: Callable[[Any], None] | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Yield (task, result) as tasks finish, each in a worker process of its own, `workers` at a time.

    `on_start` is called when a task really starts. A task whose worker dies before it reports (killed,
    out of memory, a crash in a library) or that raises yields (task, TaskLost) and the other tasks go
    on; a fresh process per task leaves nothing a task did to a library's state (HDF5's after a full
    disk, say) to the next one.
    """
    context = multiprocessing.get_context()
    pending = list(tasks)
    pending.reverse()
    running: dict = {}  # the pipe a worker reports on -> (its process, its task)
    try:
        while pending or running:
            while pending and len(running) < workers:
                task = pending.pop()
                if on_start:
                    on_start(task)
                receiver, sender = context.Pipe(duplex=False)
                process = context.Process(target=poolworker.serve, args=(sender, os.getpid(), func, task))
                process.start()
                sender.close()
                running[receiver] = (process, task)
            for receiver in multiprocessing.connection.wait(list(running)):
                process, task = running.pop(receiver)
                try:
                    report = receiver.recv()
                except EOFError:  # it died before it reported
                    report = None
                receiver.close()
                process.join()
                yield task, _local_result(report, process.exitcode)
    finally:  # the caller stopped early: the tasks under way still finish, as a pool's would
        for process, _ in running.values():
            process.join()


def _local_result(report: tuple[str, Any] | None, exit_code: int | None) -> Any:
    """What a local worker's report (poolworker.serve) or its death gives the caller."""
    if report is None:
        from ..engine.launch import describe_exit

        cause = " (the kernel's out-of-memory killer sends SIGKILL)" if exit_code == -9 else ""
        return TaskLost(f"its worker process {describe_exit(exit_code or 0)} before it finished{cause}")
    kind, value = report
    return value if kind == "result" else TaskLost(f"its worker raised {value}")


def _before_deadline(func: Callable[[Any], Any], task: Any) -> Any:
    """`func(task)` on a Dask worker; past the worker's deadline, hand the task back and leave the cluster."""
    left = time_left()
    if left is not None and left <= 0:
        from distributed import Reschedule, get_worker

        worker = get_worker()
        worker.loop.add_callback(worker.close_gracefully, reason="its job's deadline has passed")
        raise Reschedule()
    return func(task)


def run_dask(
    func: Callable[[Any], Any],
    tasks: Iterable[Any],
    scheduler: Any,
    on_wait: Callable[[], None] | None = None,
    poll_seconds: float = 1.0,
) -> Iterator[tuple[Any, Any]]:
    """Yield (task, result) as tasks finish on the Dask cluster at `scheduler` (tcp://HOST:PORT, or a
    cluster object); a task the cluster gives up on (its workers died too often, or it raised) yields
    (task, TaskLost). A worker lost mid-task is Dask's to handle: it runs the task again elsewhere.

    Dask does not tell the client when a task starts, so `on_wait` is called every `poll_seconds`
    while nothing has finished, for the caller to look at the work some other way.
    """
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise DustError("the dask executor needs `distributed`: pip install 'dustcampaign[dask]'") from None
    try:
        client = Client(scheduler, timeout="20s")
    except OSError as exc:
        raise DustError(f"cannot reach the Dask scheduler at {scheduler} ({exc})") from None
    try:
        futures = {}
        for task in tasks:
            # pure=False: a retried run must run again, not be served from Dask's cache
            futures[client.submit(_before_deadline, func, task, pure=False)] = task
        finished = as_completed(futures)
        while not finished.is_empty():
            if not finished.has_ready():
                if on_wait:
                    on_wait()
                time.sleep(poll_seconds)
                continue
            future = next(finished)
            task = futures.pop(future)
            if future.status == "finished":
                yield task, future.result()
            elif future.status == "error":
                exc = future.exception()
                yield task, TaskLost(f"the Dask cluster gave up on it: {type(exc).__name__}: {exc}")
            else:
                yield task, TaskLost(f"the Dask cluster dropped it ({future.status})")
            future.release()
    finally:
        client.close()


def run_slurm(
    func: Callable[[Any], Any],
    tasks: list[Any],
    slurm: Cluster,
    log_dir: Path,
    on_wait: Callable[[], None] | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Yield (task, result) as tasks finish on Slurm jobs started for them, one worker a job, as many
    jobs as tasks up to `slurm.jobs`; the jobs are cancelled at the end."""
    from .slurm import JobWatch, slurm_cluster

    cluster = slurm_cluster(slurm, log_dir)
    jobs = min(slurm.jobs, len(tasks))
    watch = JobWatch(cluster, log_dir)

    def keep_jobs() -> None:  # a job that ended (its walltime, a lost node) is submitted again
        cluster.scale(jobs=jobs)
        watch.check()
        if on_wait:
            on_wait()

    try:
        cluster.scale(jobs=jobs)
        yield from run_dask(func, tasks, cluster, on_wait=keep_jobs)
    finally:
        cluster.close()


class Executor(Protocol):
    """Where tasks run: `run` yields (task, result) as tasks finish, a task the workers could not carry
    out as (task, TaskLost). Locally `on_start` is called as a task starts; on Dask and Slurm, where
    starts are not reported, `on_wait` is called about once a second instead."""

    def run(self, func: Callable[[Any], Any], tasks: list[Any], on_start: Callable[[Any], None] | None = None,
            on_wait: Callable[[], None] | None = None) -> Iterator[tuple[Any, Any]]: ...


@dataclass(frozen=True)
class LocalExecutor:
    """Processes on this machine, `workers` at a time (default: one a core)."""

    workers: int | None = None

    def run(self, func, tasks, on_start=None, on_wait=None):
        return run_local(func, tasks, self.workers or default_workers(), on_start)


@dataclass(frozen=True)
class DaskExecutor:
    """The Dask cluster at `scheduler` (tcp://HOST:PORT); asked for only when there are tasks."""

    scheduler: str | None = None

    def run(self, func, tasks, on_start=None, on_wait=None):
        if not self.scheduler:
            raise DustError("--executor dask needs --scheduler tcp://HOST:PORT")
        return run_dask(func, tasks, self.scheduler, on_wait=on_wait)


@dataclass(frozen=True)
class SlurmExecutor:
    """Slurm jobs of the resources `slurm`, their job script and output in `log_dir`."""

    slurm: Cluster
    log_dir: Path

    def run(self, func, tasks, on_start=None, on_wait=None):
        return run_slurm(func, tasks, self.slurm, self.log_dir, on_wait=on_wait)


EXECUTORS = ("local", "dask", "slurm")


def make_executor(kind: str = "local", workers: int | None = None, scheduler: str | None = None,
                  slurm: Cluster | None = None, log_dir: Path | None = None) -> Executor:
    """The executor `kind` names: local (`workers`), dask (`scheduler`) or slurm (the jobs' resources
    `slurm` and `log_dir`, for the job script and the jobs' output)."""
    if kind == "local":
        return LocalExecutor(workers)
    if kind == "dask":
        return DaskExecutor(scheduler)
    if kind == "slurm":
        return SlurmExecutor(slurm, log_dir)
    raise DustError(f"unknown executor {kind!r} (choose {', '.join(EXECUTORS[:-1])} or {EXECUTORS[-1]})")


def run_tasks(
    func: Callable[[Any], Any],
    tasks: Iterable[Any],
    executor: str = "local",
    workers: int | None = None,
    scheduler: str | None = None,
    on_start: Callable[[Any], None] | None = None,
    on_wait: Callable[[], None] | None = None,
    slurm: Cluster | None = None,
    log_dir: Path | None = None,
) -> Iterator[tuple[Any, Any]]:
    """Yield (task, result) as tasks finish on the executor `executor` names (make_executor)."""
    tasks = list(tasks)
    if not tasks:
        return iter(())
    return make_executor(executor, workers, scheduler, slurm, log_dir).run(func, tasks, on_start, on_wait)
