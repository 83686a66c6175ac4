"""What a sweep's runs will cost, from what this store and this machine have measured.

A run costs 2N (T_sim / dt) particle-steps at the engine's throughput, in particle-steps per
core-second. The throughput of a size is measured, not assumed: from the finished runs in the store
of the same size, engine and force settings (their timing.json), or else from a short probe run of
the engine on a collision of that size, kept in the store (PROBE_FILE) so that it runs once per
engine, host and setting. The simulated time T_sim is the full duration without early stop; with
it, the mean simulated time of finished runs with the same stop settings (of the same (N, v, A) set
where there are any, else of the same size, else of any size), or the full duration when none has
finished. Nothing here runs a campaign; `campaign run --dry-run` prints the estimate.
"""

from __future__ import annotations

import json
import math
import tempfile
import time
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from statistics import fmean

from ..assembly.aggregate import build_aggregate, save_aggregate
from ..engine.launch import EngineTimeout, first_error, run_deck
from ..errors import DustError
from ..io.atomic import write_json_atomic
from ..store.runlock import HOST
from ..store.store import DECK_FILE, SPEC_FILE, Store
from .runner import TIMING_FILE, prepare_run
from .sweep import EarlyStop, RunSpec

PROBE_FILE = "throughput_probes.json"  # in the store: the probes' measurements
PROBE_SECONDS = 10.0  # engine time a probe aims at
# Particle-steps per core-second assumed only where nothing can be measured (the engine is not built,
# or the probe was declined): the dust model on two 1250-grain aggregates, benchmarks/engine_throughput.py.
DEFAULT_THROUGHPUT = 8.0e6


@dataclass(frozen=True)
class Throughput:
    particle_steps_per_s: float
    source: str  # how it was found, for the user: "measured from 12 finished runs of N = 1250 ..."


@dataclass(frozen=True)
class SizeCost:
    """The runs of one size still to do, and what they are expected to cost."""

    n_grains: int
    runs: int
    throughput: Throughput
    simulated_time_s: float  # mean over these runs
    simulated_time_source: str
    core_seconds: float  # all of these runs

    def to_dict(self) -> dict:
        return {"runs": self.runs, "throughput_particle_steps_per_s": self.throughput.particle_steps_per_s,
                "throughput_source": self.throughput.source, "simulated_time_s": self.simulated_time_s,
                "simulated_time_source": self.simulated_time_source,
                "core_seconds_per_run": self.core_seconds / self.runs}


def full_particle_steps(spec: RunSpec) -> float:
    """Particle-steps of a run that lasts its whole duration."""
    return 2 * spec.n_grains * spec.numerics.duration / spec.numerics.timestep


# ---------------------------------------------------------------------------
# what decides a run's speed and its length
# ---------------------------------------------------------------------------
def speed_key(spec: dict) -> str:
    """The settings of a run (a spec as JSON) that change the engine's particle-steps per second (removing the
    fragments that left makes later steps cheaper: a run's particle-steps count all 2N grains throughout)."""
    num = spec["numerics"]
    return json.dumps({"n_grains": spec["n_grains"], "friction_mode": num["friction_mode"],
                       "channels": num["channels"], "neighbor_skin": num["neighbor_skin"],
                       "remove_departed": bool(num.get("remove_departed", False))}, sort_keys=True)


def stop_key(spec: dict) -> str:
    """The settings of a run (a spec as JSON) that decide when it ends."""
    num = spec["numerics"]
    return json.dumps({"duration": num["duration"], "early_stop": num["early_stop"]}, sort_keys=True)


def set_key(spec: dict) -> tuple:
    return (spec["n_grains"], spec["filling_factor"], spec["velocity"], spec["damping_ratio"],
            spec["impact_parameter"])


def as_json(spec: RunSpec) -> dict:
    return spec.model_dump(mode="json")


@dataclass(frozen=True)
class FinishedRun:
    spec: dict  # as in its spec.json
    engine: str | None
    timing: dict  # its timing.json


def core_seconds_of(timing: dict) -> float:
    """The engine's core-seconds of one run: its CPU time where timing.json has it (runs since it is
    recorded), else its wall time times its ranks."""
    if timing.get("engine_cpu_time", 0.0) > 0.0:
        return timing["engine_cpu_time"]
    return timing["engine_time"] * timing.get("mpi_ranks", 1)


def finished_runs(store: Store) -> list[FinishedRun]:
    """The done runs of the store that recorded their timing (runs of older formats are left out)."""
    runs = []
    for run_id in store.done_runs():
        run_dir = store.run_dir(run_id)
        try:
            record = json.loads((run_dir / SPEC_FILE).read_text())
            timing = json.loads((run_dir / TIMING_FILE).read_text())
            spec = record["spec"]
            speed_key(spec), stop_key(spec), set_key(spec)  # KeyError for a spec of an older format
            if timing["engine_time"] > 0 and timing["particle_steps"] > 0:
                runs.append(FinishedRun(spec, record.get("versions", {}).get("engine"), timing))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    return runs


# ---------------------------------------------------------------------------
# throughput
# ---------------------------------------------------------------------------
def measured_throughput(runs: Iterable[FinishedRun], spec: RunSpec, engine: str | None) -> Throughput | None:
    """Total particle-steps over total core-seconds of the finished runs made by this engine with the
    speed settings of `spec`, or None if there are none."""
    key = speed_key(as_json(spec))
    same = [run for run in runs if run.engine == engine and speed_key(run.spec) == key]
    if not same:
        return None
    work = sum(run.timing["particle_steps"] for run in same)
    core_seconds = sum(core_seconds_of(run.timing) for run in same)
    hosts = sorted({run.timing["host"] for run in same if "host" in run.timing})
    where = f" on {', '.join(hosts)}" if hosts else ""
    return Throughput(work / core_seconds, f"measured from {len(same)} finished runs of N = {spec.n_grains} "
                                           f"in the store{where}")


def cached_probe(store: Store, spec: RunSpec, engine: str) -> Throughput | None:
    """The newest probe of this engine, host and speed settings kept in the store."""
    key = speed_key(as_json(spec))
    found = [p for p in _probes(store) if p.get("engine") == engine and p.get("host") == HOST
             and json.dumps(p.get("settings"), sort_keys=True) == key]
    if not found:
        return None
    probe = max(found, key=lambda p: p["measured_at"])
    return Throughput(probe["particle_steps_per_s"], _probe_source(spec, probe, "kept in the store"))


def probe_throughput(store: Store, spec: RunSpec, engine: str, seconds: float = PROBE_SECONDS) -> Throughput:
    """Run the engine for about `seconds` (at most a whole run) on a collision of the size of `spec`:
    its unrelaxed aggregate, the run's own deck without early stop, one rank. The throughput (the
    run's first microseconds, where its contacts are) is kept in the store."""
    num = spec.numerics
    full_steps = max(1, round(num.duration / num.timestep))
    steps = min(full_steps, math.ceil(seconds * DEFAULT_THROUGHPUT / (2 * spec.n_grains)))  # never beyond a run
    probe = spec.model_copy(update={"numerics": num.model_copy(update={
        "duration": steps * num.timestep, "early_stop": EarlyStop(enabled=False)})})
    with tempfile.TemporaryDirectory(prefix="dust-probe-") as tmp:
        workdir = Path(tmp)
        aggregate = build_aggregate(spec.n_grains, spec.filling_factor, spec.aggregate_seed, spec.material_obj())
        prepare_run(probe, save_aggregate(aggregate, workdir / "aggregate.h5"), workdir)
        start = time.monotonic()
        try:
            run = run_deck(workdir / DECK_FILE, workdir, timeout=30 * seconds + 60)
        except EngineTimeout:
            raise DustError(f"throughput probe of N = {spec.n_grains}: the engine did not finish {steps} steps in "
                            f"{30 * seconds + 60:.0f} s; rerun the dry run with --no-probe") from None
        elapsed = time.monotonic() - start
        if not run.ok:
            raise DustError(f"throughput probe of N = {spec.n_grains}: the engine failed "
                            f"({first_error(run.log_path) or f'exit code {run.returncode}'})")
    record = {"engine": engine, "host": HOST, "settings": json.loads(speed_key(as_json(spec))),
              "steps": steps, "engine_seconds": elapsed, "particle_steps_per_s": 2 * spec.n_grains * steps / elapsed,
              "measured_at": time.strftime("%Y-%m-%dT%H:%M:%S")}
    store.root.mkdir(parents=True, exist_ok=True)
    write_json_atomic(store.root / PROBE_FILE, _probes(store) + [record])
    return Throughput(record["particle_steps_per_s"], _probe_source(spec, record, "now kept in the store"))


def _probes(store: Store) -> list[dict]:
    try:
        probes = json.loads((store.root / PROBE_FILE).read_text())
    except (OSError, ValueError):
        return []
    return [p for p in probes if isinstance(p, dict)] if isinstance(probes, list) else []


def _probe_source(spec: RunSpec, probe: dict, kept: str) -> str:
    return (f"measured by a {probe['engine_seconds']:.2g} s probe of N = {spec.n_grains} on {probe['host']} at "
            f"{probe['measured_at']} ({kept}, {PROBE_FILE})")


def throughput_for(store: Store, runs: list[FinishedRun], spec: RunSpec, engine: str | None,
                   probe: bool, probe_seconds: float = PROBE_SECONDS) -> Throughput:
    """Finished runs, else a kept probe, else a new probe (when `probe` and the engine is built), else
    the assumed DEFAULT_THROUGHPUT."""
    found = measured_throughput(runs, spec, engine)
    if found is None and engine is not None:
        found = cached_probe(store, spec, engine)
        if found is None and probe:
            found = probe_throughput(store, spec, engine, probe_seconds)
    if found is None:
        why = "the engine is not built, so nothing" if engine is None else "no finished run or probe of this size"
        found = Throughput(DEFAULT_THROUGHPUT, f"assumed ({why} measured it)")
    return found


# ---------------------------------------------------------------------------
# simulated time
# ---------------------------------------------------------------------------
class SimulatedTimes:
    """The simulated time of finished runs, grouped by stop settings and then by set, size or neither."""

    LEVELS = (("set", set_key), ("size", lambda spec: spec["n_grains"]), ("any size", lambda spec: None))

    def __init__(self, runs: Iterable[FinishedRun]) -> None:
        self.groups: dict[tuple, list[float]] = defaultdict(list)
        for run in runs:
            for level, key in self.LEVELS:
                self.groups[level, stop_key(run.spec), key(run.spec)].append(run.timing["simulated_time"])

    def expected(self, spec: RunSpec) -> tuple[float, str]:
        """(simulated time [s], which runs it comes from: a LEVELS name, 'no early stop' or 'none finished')."""
        num = spec.numerics
        if not num.early_stop.enabled:
            return num.duration, "no early stop"
        data = as_json(spec)
        for level, key in self.LEVELS:
            times = self.groups.get((level, stop_key(data), key(data)))
            if times:
                return fmean(times), level
        return num.duration, "none finished"


SIMULATED_TIME_SOURCES = {
    "no early stop": "the full duration (no early stop)",
    "none finished": "the full duration (assumed: early stop on, but no finished run with these stop settings)",
    "set": "the mean of finished runs of the same (N, v, A) set and stop settings",
    "size": "the mean of finished runs of the same N and stop settings",
    "any size": "the mean of all finished runs with the same stop settings",
}


def describe_simulated_time(sources: dict[str, int]) -> str:
    """Where the simulated times of a size's runs came from ({source: number of runs}), in words."""
    if len(sources) == 1:
        return SIMULATED_TIME_SOURCES[next(iter(sources))]
    return "; ".join(f"{count} runs at {SIMULATED_TIME_SOURCES[source]}" for source, count in sources.items())


# ---------------------------------------------------------------------------
# the estimate
# ---------------------------------------------------------------------------
def estimate_cost(specs: list[RunSpec], store: Store, engine: str | None, probe: bool = True,
                  probe_seconds: float = PROBE_SECONDS) -> list[SizeCost]:
    """The cost of running `specs`, one SizeCost per size (ascending). `engine` is the engine version
    (None when it is not built: then nothing is measured by a probe)."""
    runs = finished_runs(store)
    times = SimulatedTimes(runs)
    by_size: dict[int, list[RunSpec]] = defaultdict(list)
    for spec in specs:
        by_size[spec.n_grains].append(spec)
    out = []
    for n, group in sorted(by_size.items()):
        throughputs: dict[str, Throughput] = {}  # one per speed setting of this size (usually one)
        work, core_seconds, simulated, sources = 0.0, 0.0, [], defaultdict(int)
        for spec in group:
            key = speed_key(as_json(spec))
            if key not in throughputs:
                throughputs[key] = throughput_for(store, runs, spec, engine, probe, probe_seconds)
            t_sim, source = times.expected(spec)
            simulated.append(t_sim)
            sources[source] += 1
            steps = 2 * n * t_sim / spec.numerics.timestep
            work += steps
            core_seconds += steps / throughputs[key].particle_steps_per_s
        throughput = next(iter(throughputs.values()))
        if len(throughputs) > 1:
            throughput = Throughput(work / core_seconds, "; ".join(t.source for t in throughputs.values()))
        out.append(SizeCost(n, len(group), throughput, fmean(simulated), describe_simulated_time(dict(sources)),
                            core_seconds))
    return out
