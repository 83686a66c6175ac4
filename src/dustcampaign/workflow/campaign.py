"""Turn a sweep into runs in the store: plan (expand, skip what is done), prepare (record the campaign, build
aggregates, make the tasks and the executor), execute, conclude (the counts, what failed).

It decides which runs to do and shows progress; the physics of a run lives in `runner.py` and the
scheduling in `executors.py`. The sweep file is read once, by the plan. The campaign's state is always
read back from its run source: the store, or the store seen through a records folder (store/source.py).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from ..engine.code_digest import run_code_digest
from ..errors import DustError
from ..io.atomic import write_text_atomic
from ..io.yamlfile import read_text
from ..model.scene_limits import check_scene
from ..model.timestep_limits import check_spring_timestep, check_timestep
from ..store.source import RunSource, counting_source
from ..store.store import Store
from .cost import PROBE_SECONDS, estimate_cost, full_particle_steps
from .executors import Executor, TaskLost, make_executor
from .runner import RunResult, RunTask, deck_parameters, execute_run, record_lost_run
from .sweep import RunSpec, Sweep, cluster_options, expand, parse_sweep, sweep_material

SLURM_LOG_DIR = "slurm"  # in the store: the Slurm worker job's script and each job's output


@dataclass
class Plan:
    """A sweep expanded into runs, with each run's state when it was planned."""

    sweep_path: Path
    name: str
    store: Store
    specs: list[RunSpec]
    run_ids: list[str]
    versions: dict
    states: dict[str, str] = field(default_factory=dict)
    sweep: Sweep | None = None  # as parsed from sweep_text
    sweep_text: str = ""  # the file's text as read, once: what the campaign's manifest records
    source: RunSource | None = None  # where its runs' state is read: the store (the default), or records over it

    def __post_init__(self) -> None:
        if self.source is None:
            self.source = self.store

    def todo(self, retry_failed: bool) -> list[tuple[RunSpec, str]]:
        wanted = {"pending", "damaged", "failed"} if retry_failed else {"pending", "damaged"}
        seen: set[str] = set()
        out = []
        for spec, run_id in zip(self.specs, self.run_ids, strict=True):
            if self.states[run_id] in wanted and run_id not in seen:
                seen.add(run_id)
                out.append((spec, run_id))
        return out


def versions() -> dict:
    """What a run's id covers besides its spec: the digest of the code that shapes it, and the engine."""
    from ..engine.launch import engine_version

    return {"code": run_code_digest(), "engine": engine_version()}


def store_for(sweep_path: Path, store_option: str | None, sweep_store: str | None) -> Store:
    if store_option:
        return Store(Path(store_option))
    if sweep_store:
        p = Path(sweep_store)
        return Store(p if p.is_absolute() else sweep_path.parent / p)
    return Store(sweep_path.parent / "store")


def plan_campaign(sweep_path: str | Path, store_option: str | None = None, need_engine: bool = True,
                  records_dir: str | Path | None = None) -> Plan:
    """Expand the sweep and read each run's state from the store; with `records_dir`, a run with a
    valid record there (records.py) is done whatever the store says.

    Run ids include the code digest and the engine version; with `need_engine=False` (a dry run on a
    machine without the built engine) every run counts as pending and `versions["engine"]` says why.
    """
    sweep_path = Path(sweep_path)
    # the file read once: what is planned is what the manifest records, whatever the file says later (as
    # Path.read_text gives it, with universal newlines)
    text = read_text(sweep_path, "sweep").replace("\r\n", "\n").replace("\r", "\n")
    sweep = parse_sweep(text, sweep_path)
    material = sweep_material(sweep, sweep_path)
    check_timestep(material, sweep.numerics.timestep, sweep.axes.velocity, sweep.numerics.neighbor_skin, sweep_path)
    num = sweep.numerics
    check_scene(material, sweep.axes.n_grains + (sweep.axes.projectile_grains or []), sweep.axes.filling_factor,
                sweep.axes.velocity, num.neighbor_skin, num.gap, num.duration, sweep_path)
    specs = expand(sweep, material)
    # the static springs at the sweep's strongest damping (the shortest relaxation time of their dashpots)
    stiffest = max(specs, key=lambda spec: spec.damping_ratio)
    check_spring_timestep(stiffest.material_obj(), num.timestep, deck_parameters(stiffest, 2)["contact"], sweep_path)
    try:
        vers = versions()
    except DustError:
        if need_engine:
            raise
        vers = {"code": run_code_digest(), "engine": None}
    store = store_for(sweep_path, store_option, sweep.store)
    source = counting_source(store, records_dir if vers["engine"] else None)
    run_ids = [spec.run_id(vers) for spec in specs]
    plan = Plan(sweep_path, sweep.name, store, specs, run_ids, vers, sweep=sweep, sweep_text=text, source=source)
    plan.states = {run_id: source.state(run_id) if vers["engine"] else "pending" for run_id in run_ids}
    return plan


# ---------------------------------------------------------------------------
# cost estimate
# ---------------------------------------------------------------------------
def dry_run_report(plan: Plan, retry_failed: bool, probe: bool = True, probe_seconds: float = PROBE_SECONDS) -> dict:
    """The runs to do and their expected cost (cost.py): per size, the throughput and simulated time
    assumed and where they come from. With `probe`, a size nothing has measured yet is probed."""
    todo = plan.todo(retry_failed)
    sizes = estimate_cost([spec for spec, _ in todo], plan.store, plan.versions["engine"], probe, probe_seconds)
    return {
        "runs": len(set(plan.run_ids)),
        "to_run": len(todo),
        "sizes": {size.label: size.to_dict() for size in sizes},
        "core_seconds_per_run": {size.label: size.core_seconds / size.runs for size in sizes},
        "total_core_hours": sum(size.core_seconds for size in sizes) / 3600.0,
        "engine_built": plan.versions["engine"] is not None,
    }


# ---------------------------------------------------------------------------
# aggregates
# ---------------------------------------------------------------------------
def aggregate_key(spec: RunSpec, n_grains: int | None = None) -> tuple:
    """What determines a run's aggregate of `n_grains` (default: the target's): (N, phi, aggregate seed,
    material as JSON). A projectile of another size is the aggregate of its own N, with the same key."""
    n = spec.n_grains if n_grains is None else n_grains
    return n, spec.filling_factor, spec.aggregate_seed, json.dumps(spec.material, sort_keys=True)


def projectile_key(spec: RunSpec) -> tuple | None:
    """aggregate_key of the run's projectile, or None when it is the target's rotated copy."""
    return None if spec.projectile_grains is None else aggregate_key(spec, spec.projectile_grains)


def aggregate_keys(specs: list[RunSpec]) -> list[tuple]:
    """Every distinct aggregate of the runs, targets and projectiles."""
    return sorted({aggregate_key(s) for s in specs} | ({projectile_key(s) for s in specs} - {None}))


def prepare_aggregates(specs: list[RunSpec], store: Store, console: Console) -> dict[tuple, Path]:
    """Build (and relax) each distinct aggregate once; return the cached file of each key."""
    from ..assembly.cache import get_aggregate
    from ..model.materials import Material

    paths: dict[tuple, Path] = {}
    for key in aggregate_keys(specs):
        n, phi, seed, material_json = key
        material = Material(**json.loads(material_json))
        with console.status(f"aggregate N={n} phi={phi:g} seed={seed}: building / relaxing"):
            paths[key] = get_aggregate(n, phi, seed, material, cache_dir=store.aggregates_dir, relax=True).path
    return paths


# ---------------------------------------------------------------------------
# running
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Settings:
    """How `campaign run` carries out a sweep, beyond what the sweep says: its command line's options."""

    store: str | None = None  # the store (default: the sweep's `store:`, else store/ beside the sweep file)
    records: str | Path | None = None  # a records folder: a run with a valid record there is done (export_records)
    executor: str = "local"  # where the runs run: local, dask or slurm (executors.make_executor)
    workers: int | None = None  # local processes (default: one a core)
    scheduler: str | None = None  # the Dask scheduler, tcp://HOST:PORT
    cluster: dict[str, Any] = field(default_factory=dict)  # over the sweep's `cluster:` block: mpi_ranks, jobs, ...
    retry_failed: bool = False  # run the failed runs again
    verbose: bool = False  # a line per finished run, even on a terminal


@dataclass
class Prepared:
    """A campaign ready to execute: its tasks (the runs to do, in order), their labels, and the executor."""

    plan: Plan
    tasks: list[RunTask]
    labels: dict[str, str]
    executor: Executor


def run_program_sweep(store_dir: str | Path, name: str, text: str, workers: int | None = None) -> tuple[list[str], dict]:
    """Run, quietly, a sweep that a program wrote (`text`, YAML, named `name`) into the store at `store_dir`;
    return its run ids and conclude's counts. The file is kept beside the store (STORE/sweeps/NAME.yaml),
    so that running it again finds the campaign recorded from the same file (the store refuses a second
    file of a recorded name)."""
    path = write_text_atomic(Path(store_dir) / "sweeps" / f"{name}.yaml", text)
    console = Console(quiet=True)
    plan, results = run_campaign(path, Settings(store=str(store_dir), workers=workers), console)
    return Store(store_dir).manifest(name)["run_ids"], conclude(plan, results, console)


def run_campaign(sweep_path: str | Path, settings: Settings = Settings(),
                 console: Console | None = None) -> tuple[Plan, dict[str, RunResult]]:
    """Carry out the sweep's runs not yet done (plan, prepare, execute); return the plan and each run's result.

    What comes after is the caller's: export_records (with `settings.records`), then conclude (the counts).
    """
    console = console or Console(stderr=True)
    plan = plan_campaign(sweep_path, settings.store, records_dir=settings.records)
    prepared = prepare(plan, settings, console)
    return plan, execute(prepared, settings.verbose, console)


def prepare(plan: Plan, settings: Settings, console: Console) -> Prepared:
    """Record the campaign in the store, say what is to run, build the aggregates of the runs to do, and
    make their tasks and the executor (`settings`: its resources override the sweep's `cluster:` block)."""
    options = cluster_options(plan.sweep, **settings.cluster)
    store = plan.store
    store.create()
    store.clean_stale_scratch()
    store.record_campaign(plan.name, plan.run_ids, plan.sweep_text, plan.sweep_path)
    todo = plan.todo(settings.retry_failed)
    n_total = len(set(plan.run_ids))
    damaged = store.damaged(run_id for _, run_id in todo)
    say(console, f"campaign {plan.sweep_path.name}: {n_total} runs, {n_total - len(todo)} already in "
                 f"{' or '.join(plan.source.places())}, {len(todo)} to run"
                 + (f" ({len(damaged)} of them damaged)" if damaged else ""))
    for run_id, reason in damaged.items():
        say(console, f"  damaged {run_id}: {reason}; running it again")
    # orientation by orientation (a campaign stopped part-way is a balanced design: sweep.expand), and
    # within one the longest runs first: the last run to start is then a short one, so workers finish together
    todo.sort(key=lambda item: (item[0].orientation_seed, -full_particle_steps(item[0])))
    agg_paths = prepare_aggregates([s for s, _ in todo], store, console)
    tasks = []
    for spec, run_id in todo:  # absolute paths: workers may start in any directory
        projectile = projectile_key(spec)
        tasks.append(RunTask(spec.model_dump_json(), run_id, str(store.root.absolute()),
                             str(agg_paths[aggregate_key(spec)].absolute()), options.mpi_ranks, plan.versions,
                             plan.states[run_id], None if projectile is None else str(agg_paths[projectile].absolute())))
    executor = make_executor(settings.executor, settings.workers, settings.scheduler, options,
                             store.root.absolute() / SLURM_LOG_DIR)
    return Prepared(plan, tasks, {run_id: spec.label() for spec, run_id in todo}, executor)


def execute(prepared: Prepared, verbose: bool, console: Console) -> dict[str, RunResult]:
    """Carry out the prepared tasks on their executor, showing progress; return each run's result."""
    if not prepared.tasks:
        return {}
    return _execute(prepared.tasks, prepared.labels, prepared.plan.store, prepared.executor, verbose, console)


def export_records(plan: Plan, console: Console | None = None) -> None:
    """Write the record of every done run of the campaign without one to the records folder of its run
    source (records.export_campaign), saying how many; a store alone keeps its runs where they ran."""
    console = console or Console(stderr=True)
    exported = plan.source.export(plan.name)
    if exported is None:
        return
    say(console, f"records: {len(exported['written'])} written to {exported['to']}, {len(exported['kept'])} kept")
    for run_id, reason in exported["skipped"]:
        say(console, f"  no record of {run_id}: {reason}")


def conclude(plan: Plan, results: dict[str, RunResult], console: Console | None = None) -> dict:
    """Print the campaign's summary; return its run source's counts of its runs and, as `first_failure`, the
    first failed run's message (None when none failed), and as `not_done` the runs left to another
    process (run id -> why), which are neither done nor failed at the end. Raises a DustError when runs
    the workers finished are not in the store."""
    console = console or Console(stderr=True)
    store = plan.store
    status = plan.source.status(plan.run_ids)
    _print_summary(plan, status, console)
    unrecorded = [(run_id, result.message) for run_id, result in results.items()
                  if result.state != "skipped" and store.state(run_id) == "pending"]
    if unrecorded:
        run_id, message = unrecorded[0]
        raise DustError(f"{len(unrecorded)} of the runs the workers carried out are not recorded in "
                        f"{store.root.absolute()} (the first, {run_id}: {first_line(message) or 'done'}): the "
                        "workers must see the store at this path, on a shared file system with room to write",
                        exit_code=1)
    failed = [run_id for run_id in dict.fromkeys(plan.run_ids) if plan.source.state(run_id) == "failed"]
    # a run another process held: not done by this campaign, and maybe not at all yet
    not_done = {run_id: first_line(result.message) for run_id, result in results.items()
                if result.state == "skipped" and store.state(run_id) not in ("done", "failed")}
    return {**status, "first_failure": first_line(store.failure(failed[0])["message"]) if failed else None,
            "not_done": not_done}


def _execute(tasks: list[RunTask], labels: dict[str, str], store: Store, executor: Executor, verbose: bool,
             console: Console) -> dict[str, RunResult]:
    """Carry out the tasks on `executor`, showing progress; return each run's result."""
    results: dict[str, RunResult] = {}
    counts = {"done": 0, "failed": 0, "skipped": 0, "running": 0}
    columns = [TextColumn("[bold]runs"), BarColumn(), MofNCompleteColumn(),
               TextColumn("done {task.fields[done]} · failed {task.fields[failed]} · running {task.fields[running]}"
                          " · skipped {task.fields[skipped]}", markup=False),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn()]
    with Progress(*columns, console=console, transient=False) as progress:
        bar = progress.add_task("runs", total=len(tasks), **counts)

        def started(task: RunTask) -> None:
            counts["running"] += 1
            progress.update(bar, **counts)

        def look_at_store() -> None:  # Dask: a run is running while its scratch directory exists
            counts["running"] = store.running(unfinished)
            progress.update(bar, **counts)

        unfinished = {task.run_id for task in tasks}
        for task, result in executor.run(execute_run, tasks, on_start=started, on_wait=look_at_store):
            if isinstance(result, TaskLost):
                result = record_lost_run(task, result.message)
            result: RunResult
            unfinished.discard(task.run_id)
            results[task.run_id] = result
            counts["running"] = max(0, counts["running"] - 1)
            counts[result.state] += 1
            progress.update(bar, advance=1, **counts)
            # a line per finished run where no live bar is drawn (output to a file or pipe: a campaign left
            # running under nohup), so that its log shows how far it got
            if verbose or result.state != "done" or not progress.console.is_terminal:
                detail = {"done": f"simulated {result.simulated_time * 1e6:.2f} us in {result.wall_time:.1f} s",
                          "failed": f"FAILED: {first_line(result.message)}",
                          "skipped": f"skipped: {first_line(result.message)}"}[result.state]
                finished = counts["done"] + counts["failed"] + counts["skipped"]
                say(progress.console, f"  ({finished}/{len(tasks)}) {labels[task.run_id]} [{task.run_id}]: {detail}")
    return results


def _print_summary(plan: Plan, status: dict, console: Console) -> None:
    say(console, f"summary: {status_line(status)} (store: {plan.store.root})")
    for run_id in dict.fromkeys(plan.run_ids):
        if plan.source.state(run_id) == "failed":
            failure = plan.store.failure(run_id)
            say(console, f"  failed {run_id}: {first_line(failure['message'])} "
                         f"(exit code {failure.get('exit_code')}; log in {plan.store.run_dir(run_id)})")


def status_line(status: dict) -> str:
    """'3 done, 1 failed, 2 pending (1 running), 0 damaged of 6' from Store.status()."""
    running = f" ({status['running']} running)" if status.get("running") else ""
    return (f"{status['done']} done, {status['failed']} failed, {status['pending']} pending{running}, "
            f"{status['damaged']} damaged of {status['total']}")


def first_line(text: str) -> str:
    return text.splitlines()[0] if text else ""


def say(console: Console, text: str) -> None:
    """Print text as it is: store paths, run ids and engine messages hold brackets and colons that
    rich would otherwise read as markup ('[/data/in.file]') or emoji codes, and a long line stays one."""
    console.print(text, markup=False, emoji=False, highlight=False, soft_wrap=True)

