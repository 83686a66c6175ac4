"""Carry out one collision run: scene, data file, deck, engine, run.h5, in a scratch directory.

The scratch directory becomes STORE/runs/<run-id>/ by one rename when the run has finished or
failed; this module never decides which runs to do (that is `campaign.py`).
"""

from __future__ import annotations

import json
import shutil
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import h5py

from ..analysis.settle import tolerance_grains
from ..assembly.aggregate import load_aggregate
from ..assembly.datafile import write_data_file
from ..assembly.scene import collision_setup
from ..engine.contact_graph import DEFAULT_TOL
from ..engine.decks import render_deck
from ..engine.launch import EngineTimeout, describe_exit, first_error, last_line, run_deck
from ..errors import DustError
from ..io.atomic import write_json_atomic
from ..io.runfile import write_run
from ..model.contact_model import contact_params
from ..store.runlock import HOST, STALE_UNREADABLE_SECONDS
from ..store.store import DECK_FILE, FAILURE_FILE, LOG_FILE, RUN_FILE, SPEC_FILE, Store
from .deadline import time_left
from .sweep import RunSpec

DATA_FILE = "scene.data"
DUMP_FILE = "frames.bin"
LOG_TAIL_LINES = 30
TIMING_FILE = "timing.json"
# Neighbour bins cost memory and time per rebuild in proportion to their number, however few grains
# a far-flung fragment leaves in them; past this count the collision deck makes the bins larger.
MAX_NEIGHBOR_BINS = 4_000_000


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs to carry out one run (picklable)."""

    spec_json: str
    run_id: str
    store_root: str
    aggregate_path: str
    mpi_ranks: int
    versions: dict
    expected_state: str = "pending"  # the run's state when it was planned; it is skipped if that changed
    projectile_path: str | None = None  # the projectile's aggregate; None: a rotated copy of the target


@dataclass(frozen=True)
class RunResult:
    run_id: str
    state: str  # "done", "failed" or "skipped" (another process runs it, or has finished it meanwhile)
    simulated_time: float  # [s]
    wall_time: float  # [s] the whole run, engine included
    engine_time: float  # [s] the engine alone
    message: str = ""


def deck_parameters(spec: RunSpec, n_atoms: int) -> dict:
    """The numbers a collision deck needs, derived from the spec (typed; nothing from the user verbatim)."""
    material = spec.material_obj()
    num = spec.numerics
    dt = num.timestep
    steps = max(1, round(num.duration / dt))
    thermo_every = max(1, round(num.thermo_interval / dt))
    dump_every = max(1, round(num.dump_interval / dt))
    check_every = max(1, round(num.early_stop.check_interval / dt))
    n_chunks, final_runs = run_plan(steps, check_every, dump_every)
    r = material.grain_radius
    skin = num.neighbor_skin * r
    contact = contact_params(material, spec.damping_a, num.friction, sliding=num.channels.sliding,
                             rolling=num.channels.rolling, twisting=num.channels.twisting,
                             spring_damping=num.spring_damping_ratio * spec.damping_a,
                             spring_reset=num.spring_reset, kinetic_reg=num.kinetic_reg,
                             tangential_youngs_factor=num.tangential_youngs_factor,
                             rolling_twisting_friction=num.rolling_twisting_friction,
                             sliding_stiffness=num.sliding_stiffness,
                             sliding_stiffness_factor=num.sliding_stiffness_factor,
                             twisting_stiffness=num.twisting_stiffness,
                             twisting_stiffness_factor=num.twisting_stiffness_factor)
    return {
        "contact": contact,
        "timestep": dt,
        "n_steps": steps,
        "thermo_every": thermo_every,
        "dump_every": dump_every,
        "neighbor_skin": skin,
        "min_bin_size": (2.0 * r + skin) / 2.0,
        "max_bins": MAX_NEIGHBOR_BINS,
        "data_file": Path(DATA_FILE),
        "dump_file": Path(DUMP_FILE),
        "n_atoms": n_atoms,
        "early_stop": num.early_stop.enabled,
        "remove_departed": num.remove_departed,
        "check_every": check_every,
        "n_chunks": n_chunks,
        "final_runs": final_runs,
        "settle_steps": check_every * max(1, round(num.early_stop.settle_time / (check_every * dt))),
        "min_steps": round(num.early_stop.min_time / dt),
        "tolerance_grains": tolerance_grains(num.early_stop.outcome_tolerance, n_atoms),
        # per grain [J]; the simulated material's E_break: the energy that breaks one contact in this run
        "energy_limit": num.early_stop.internal_energy_limit * material.e_break,
        # the most internal energy a fragment may take out of the integration: one contact's E_break, so that
        # it cannot break up (analysis.departure)
        "departure_energy": material.e_break,
        "fragment_cutoff": 2.0 * r * (1.0 + DEFAULT_TOL),  # the analysis' contact criterion (fragments.py)
    }


def run_plan(n_steps: int, chunk: int, dump_every: int) -> tuple[int, list[tuple[int, int]]]:
    """How the deck runs `n_steps` exactly: the number of whole chunks of `chunk` steps (each followed by
    its checks), then the runs that finish the duration, as (steps, dump period). A dump period of 0
    keeps `dump_every`; otherwise that run dumps at its end only (its period is the step it ends at),
    so that the final state is a frame even when `dump_every` does not divide `n_steps`."""
    n_chunks = n_steps // chunk
    if n_steps % dump_every and n_chunks * chunk == n_steps:
        n_chunks -= 1  # the last chunk must dump its last step: it finishes the duration instead
    start = n_chunks * chunk
    if start == n_steps:
        return n_chunks, []
    if n_steps % dump_every == 0:
        return n_chunks, [(n_steps - start, 0)]
    last_dump = n_steps // dump_every * dump_every
    runs = [(last_dump - start, 0)] if last_dump > start else []
    return n_chunks, runs + [(n_steps - max(last_dump, start), n_steps)]


def prepare_run(spec: RunSpec, aggregate_path: Path, workdir: Path, projectile_path: Path | None = None):
    """Write the scene's data file and the deck into `workdir`; return each grain's home aggregate. The
    projectile is the aggregate at `projectile_path` (a run of two sizes), else a rotated copy of the target."""
    target = load_aggregate(aggregate_path)
    projectile = None if projectile_path is None else load_aggregate(projectile_path)
    if (projectile_path is None) != (spec.projectile_grains is None):
        raise DustError(f"run {spec.label()}: a projectile aggregate is given exactly when the projectile's size "
                        "differs from the target's")
    material = spec.material_obj()
    radius = material.aggregate_radius(spec.n_grains, spec.filling_factor)
    # b / (R_t + R_p) of the sweep; R_t + R_p = 2R for equal sizes
    radii = 2.0 * radius if projectile is None else radius + material.aggregate_radius(spec.projectile_n,
                                                                                        spec.filling_factor)
    scene = collision_setup(
        target,
        velocity=spec.velocity,
        seed=spec.orientation_seed,
        projectile=projectile,
        gap=spec.numerics.gap * material.grain_radius,
        impact_parameter=spec.impact_parameter * radii,
    )
    write_data_file(workdir / DATA_FILE, scene.positions, material.grain_radius, material.density,
                    velocities=scene.velocities)
    deck = render_deck("collision.lmp.j2", deck_parameters(spec, scene.n_grains))
    (workdir / DECK_FILE).write_text(deck)
    return scene.home


def last_frame_summary(run_h5: Path) -> tuple[int, float]:
    """(atoms accounted for, time [s]) of the last frame in run.h5: those present, and those the deck
    removed before it as having left for good (thermo n_left, see collision.lmp.j2)."""
    with h5py.File(run_h5, "r") as h5:
        ids = h5["frames/ids"][-1]
        removed = h5["thermo/n_left"][-1] if "thermo/n_left" in h5 else 0
        return int((ids >= 0).sum() + removed), float(h5["frames/time"][-1])


def log_tail(log_path: Path, n: int = LOG_TAIL_LINES) -> list[str]:
    if not log_path.is_file():
        return []
    return log_path.read_text(errors="replace").splitlines()[-n:]


def execute_run(task: RunTask) -> RunResult:
    """Run one collision under its lock; record it as done or failed in the store. Never raises for
    a run's failure; a run some other process holds, or has finished since it was planned, is skipped."""
    store = Store(task.store_root)
    lock = store.lock(task.run_id)
    try:
        if not lock.acquire():
            owner = lock.holder()
            held = (f"running in process {owner}" if owner else
                    f"its lock names no holder (stale once {STALE_UNREADABLE_SECONDS:.0f} s old)")
            return RunResult(task.run_id, "skipped", 0.0, 0.0, 0.0, f"{held} (lock {lock.path})")
    except OSError as exc:
        return RunResult(task.run_id, "failed", 0.0, 0.0, 0.0, f"cannot take the lock {lock.path} ({exc.strerror})")
    try:
        state = store.state(task.run_id)
        if state != task.expected_state:
            return RunResult(task.run_id, "skipped", 0.0, 0.0, 0.0, f"{state} meanwhile (another campaign ran it)")
        return _attempt(task, store)
    finally:
        lock.release()


def _attempt(task: RunTask, store: Store) -> RunResult:
    spec = RunSpec.model_validate_json(task.spec_json)
    start = time.monotonic()
    engine_time = 0.0
    simulated = 0.0
    scratch = None
    try:
        scratch = store.scratch_dir(task.run_id)
        write_spec(scratch, task)
        home = prepare_run(spec, Path(task.aggregate_path), scratch,
                           None if task.projectile_path is None else Path(task.projectile_path))
        t0 = time.monotonic()
        try:
            result = run_deck(scratch / DECK_FILE, scratch, ranks=task.mpi_ranks, log_name=LOG_FILE,
                              timeout=time_left())
        except EngineTimeout:
            raise EngineFailure(f"walltime: the engine was stopped at its Slurm job's deadline after "
                                f"{time.monotonic() - t0:.0f} s; rerun with --retry-failed and a longer "
                                "--walltime", None) from None
        engine_time = time.monotonic() - t0
        if result.returncode != 0:
            detail = (first_error(result.log_path) or first_error(result.screen_path)
                      or f"no ERROR line in the log (its last line: {last_line(result.log_path) or 'none'})")
            raise EngineFailure(f"engine {describe_exit(result.returncode)}: {detail}", result.returncode)
        write_run(scratch / RUN_FILE, scratch / DUMP_FILE, scratch / LOG_FILE, spec=json.loads(task.spec_json),
                  versions=task.versions, home=home)
        n_atoms, simulated = last_frame_summary(scratch / RUN_FILE)
        if n_atoms != spec.total_grains:
            raise EngineFailure(f"atoms lost: {n_atoms} of {spec.total_grains} accounted for in the last frame "
                                "(present, or removed as having left for good)", None)
        (scratch / DUMP_FILE).unlink(missing_ok=True)  # its content is in run.h5
        write_json_atomic(scratch / TIMING_FILE, {
            "engine_time": engine_time, "wall_time": time.monotonic() - start, "mpi_ranks": task.mpi_ranks,
            # CPU seconds of the engine, all its ranks: its core-seconds even on oversubscribed cores
            "engine_cpu_time": result.cpu_time,
            "host": HOST, "simulated_time": simulated,
            "particle_steps": spec.total_grains * simulated / spec.numerics.timestep,
        })
        store.commit(scratch, task.run_id)
        return RunResult(task.run_id, "done", simulated, time.monotonic() - start, engine_time)
    except Exception as exc:  # a failed run is data, not a crash of the campaign
        code = exc.exit_code if isinstance(exc, EngineFailure) else None
        if isinstance(exc, (DustError, EngineFailure)):
            message = str(exc)
        elif isinstance(exc, OSError):
            message = os_error(exc, store.run_dir(task.run_id))
        else:  # a fault of the code or of a library (h5py's RuntimeError on a full disk)
            message = unexpected_error(exc)
        message += _record_failure(store, task, scratch, code, message)
        return RunResult(task.run_id, "failed", simulated, time.monotonic() - start, engine_time, message)


def os_error(exc: OSError, where: Path) -> str:
    """One line: the file (`where` when the error names none) and what went wrong (h5py's messages span lines)."""
    return f"{exc.filename or where}: {' '.join((exc.strerror or str(exc)).split())}"


def unexpected_error(exc: Exception) -> str:
    """One line: the exception's type and message, and the line of code it came from."""
    where = traceback.extract_tb(exc.__traceback__)[-1]
    return f"{type(exc).__name__}: {' '.join(str(exc).split())} (in {Path(where.filename).name}:{where.lineno})"


def _record_failure(store: Store, task: RunTask, scratch: Path | None, code: int | None, message: str) -> str:
    """Commit the scratch directory as a failed run; '' if that worked, else why the run stays pending
    (a full disk must not end the campaign: the next runs are still tried)."""
    if scratch is None:
        return " (not recorded in the store: it has no scratch directory; the run stays pending)"
    try:
        failure = {"run_id": task.run_id, "exit_code": code, "message": message,
                   "log_tail": log_tail(scratch / LOG_FILE)}
        (scratch / RUN_FILE).unlink(missing_ok=True)
        write_json_atomic(scratch / FAILURE_FILE, failure)
        store.commit(scratch, task.run_id)
        return ""
    except OSError as exc:
        shutil.rmtree(scratch, ignore_errors=True)
        return f" (not recorded in the store: {os_error(exc, store.run_dir(task.run_id))}; the run stays pending)"


def write_spec(scratch: Path, task: RunTask) -> None:
    write_json_atomic(scratch / SPEC_FILE, {"run_id": task.run_id, "spec": json.loads(task.spec_json),
                                            "versions": task.versions})


def record_lost_run(task: RunTask, message: str) -> RunResult:
    """Record as failed, under its lock, a run the cluster gave up on (its workers died, or it raised
    there); one a worker did finish before it was lost stays done."""
    store = Store(task.store_root)
    lock = store.lock(task.run_id)
    if not lock.acquire():  # the lost worker's lock on another host, which only that host may break
        return RunResult(task.run_id, "failed", 0.0, 0.0, 0.0, f"{message} (not recorded in the store: its lock "
                         f"{lock.path} is held by {lock.holder() or '?'}; the run stays pending)")
    try:
        if store.state(task.run_id) == "done":
            return RunResult(task.run_id, "done", 0.0, 0.0, 0.0)
        scratch = store.scratch_dir(task.run_id)
        write_spec(scratch, task)
        message += _record_failure(store, task, scratch, None, message)
        return RunResult(task.run_id, "failed", 0.0, 0.0, 0.0, message)
    finally:
        lock.release()


class EngineFailure(Exception):
    """The engine stopped with an error, or its output shows a broken run."""

    def __init__(self, message: str, exit_code: int | None) -> None:
        super().__init__(message)
        self.exit_code = exit_code
