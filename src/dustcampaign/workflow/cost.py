"""What a sweep's runs will cost, from the runs this store, the run records and this machine have measured.

A run costs (N_t + N_p) (T_sim / dt) particle-steps (2N for equal sizes) at the engine's throughput, in particle-steps per
core-second. Both are learned from finished runs: the store's (their timing.json) and those of run
records (RECORDS/<campaign>/runs/, whose `timing` is that file; `recorded_runs`), each kept with where
it came from, so that the estimate can say which runs it rests on.

- T_sim is the full duration without early stop. With it, the mean simulated time of the finished runs
  with the same stop settings of the run's own set (N, phi, v, A, b, material), else of the nearest set
  (in log N, log v and A; one of another material, filling factor or impact parameter only where there
  is none of the run's own), else the full duration.
- The throughput of a size is that of the finished runs of that size and speed settings (speed_key) made
  by the engine built here, else by another engine (the estimate names it: a newer engine may be
  faster), else of a probe: the run's own deck on its relaxed aggregate for about PROBE_SECONDS, kept per
  engine, host and setting in the user's cache (PROBE_FILE; never in the store or the checkout), else of
  the finished runs of the nearest size (in log of the scene's grains), else DEFAULT_THROUGHPUT, assumed.
  A size of two aggregates (target and projectile) is never probed: its throughput per particle-step is
  that of the nearest size measured, unless runs of that very pair have finished.

Nothing here runs a campaign; `campaign run --dry-run` prints the estimate.
"""

from __future__ import annotations

import gzip
import json
import math
import os
import tempfile
import time
import zlib
from collections import Counter, defaultdict
from collections.abc import Callable, Iterable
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

PROBE_FILE = "throughput_probes.json"  # the probes' measurements, in the user's cache (and in old stores)
PROBE_SECONDS = 10.0  # engine time a probe aims at
# Particle-steps per core-second assumed only where nothing can be measured (the engine is not built,
# or the probe was declined): the dust model on two 1250-grain aggregates, benchmarks/engine_throughput.py.
DEFAULT_THROUGHPUT = 8.0e6
FROM_STORE = "the store"

Progress = Callable[[str], None]


def _quiet(_: str) -> None:
    pass


@dataclass(frozen=True)
class Throughput:
    particle_steps_per_s: float
    source: str  # how it was found, for the user: "measured from 12 finished runs of N = 1250 ..."


@dataclass(frozen=True)
class SizeCost:
    """The runs of one size still to do, and what they are expected to cost."""

    n_grains: int  # the target's
    runs: int
    throughput: Throughput
    simulated_time_s: float  # mean over these runs
    simulated_time_source: str
    core_seconds: float  # all of these runs
    projectile_grains: int | None = None  # two sizes: the projectile's

    @property
    def label(self) -> str:
        """"2500" for equal sizes, "2500+300" (target + projectile) for two."""
        return f"{self.n_grains}" if self.projectile_grains is None else f"{self.n_grains}+{self.projectile_grains}"

    def to_dict(self) -> dict:
        return {"runs": self.runs, "throughput_particle_steps_per_s": self.throughput.particle_steps_per_s,
                "throughput_source": self.throughput.source, "simulated_time_s": self.simulated_time_s,
                "simulated_time_source": self.simulated_time_source,
                "core_seconds_per_run": self.core_seconds / self.runs}


def full_particle_steps(spec: RunSpec) -> float:
    """Particle-steps of a run that lasts its whole duration."""
    return spec.total_grains * spec.numerics.duration / spec.numerics.timestep


def size_words(spec: dict) -> str:
    """"N = 1250" for equal sizes, "N = 2500+300" (target + projectile) for two, of a spec as JSON."""
    n_p = spec.get("projectile_grains")
    return f"N = {spec['n_grains']}" + ("" if n_p is None else f"+{n_p}")


def scene_grains(spec: dict) -> int:
    """N_t + N_p of a spec as JSON (2N for equal sizes, whose specs have no projectile_grains)."""
    return spec["n_grains"] + (spec.get("projectile_grains") or spec["n_grains"])


# ---------------------------------------------------------------------------
# what decides a run's speed and its length
# ---------------------------------------------------------------------------
def speed_settings(spec: dict) -> dict:
    """The settings of a run (a spec as JSON) but its size that change the engine's particle-steps per
    second (removing the fragments that left makes later steps cheaper: a run's particle-steps count all
    2N grains throughout)."""
    num = spec["numerics"]
    return {"friction_mode": num["friction_mode"], "channels": num["channels"], "neighbor_skin": num["neighbor_skin"],
            "remove_departed": bool(num.get("remove_departed", False))}


def speed_key(spec: dict) -> str:
    """speed_settings and the size, as one string."""
    sizes = {"n_grains": spec["n_grains"]}
    if spec.get("projectile_grains") is not None:
        sizes["projectile_grains"] = spec["projectile_grains"]
    return json.dumps({**sizes, **speed_settings(spec)}, sort_keys=True)


def stop_key(spec: dict) -> str:
    """The settings of a run (a spec as JSON) that decide when it ends."""
    num = spec["numerics"]
    return json.dumps({"duration": num["duration"], "early_stop": num["early_stop"]}, sort_keys=True)


def set_key(spec: dict) -> tuple:
    return (spec["n_grains"], spec["filling_factor"], spec["velocity"], spec["damping_ratio"],
            spec["impact_parameter"], spec["material"]["name"], spec.get("projectile_grains") or spec["n_grains"])


def set_label(key: tuple) -> str:
    n, phi, v, damping, b, material, n_p = key
    sizes = f"{n}" if n_p == n else f"{n}+{n_p}"
    return (f"N = {sizes}, v = {v:g} m/s, A = {damping:g}" + (f", b = {b:g}" if b else "")
            + f" ({material}, phi = {phi:g})")


def as_json(spec: RunSpec) -> dict:
    return spec.model_dump(mode="json")


@dataclass(frozen=True)
class FinishedRun:
    spec: dict  # as in its spec.json
    engine: str | None
    timing: dict  # its timing.json
    source: str = FROM_STORE  # where it was found: FROM_STORE, or "the records in RECORDS/<campaign>"


def core_seconds_of(timing: dict) -> float:
    """The engine's core-seconds of one run: its CPU time where timing.json has it (runs since it is
    recorded), else its wall time times its ranks."""
    if timing.get("engine_cpu_time", 0.0) > 0.0:
        return timing["engine_cpu_time"]
    return timing["engine_time"] * timing.get("mpi_ranks", 1)


def _finished(spec: object, engine: object, timing: object, source: str) -> FinishedRun | None:
    """The FinishedRun of a spec and timing as JSON, or None if they are of an older format or measured nothing."""
    try:
        speed_key(spec), stop_key(spec), set_key(spec)  # KeyError for a spec of an older format
        if timing["engine_time"] > 0 and timing["particle_steps"] > 0 and timing["simulated_time"] > 0:
            return FinishedRun(spec, engine if isinstance(engine, str) else None, timing, source)
    except (KeyError, TypeError):
        pass
    return None


def finished_runs(store: Store) -> list[FinishedRun]:
    """The done runs of the store that recorded their timing (runs of older formats are left out)."""
    runs = []
    for run_id in store.done_runs():
        run_dir = store.run_dir(run_id)
        try:
            record = json.loads((run_dir / SPEC_FILE).read_text())
            timing = json.loads((run_dir / TIMING_FILE).read_text())
            run = _finished(record["spec"], record.get("versions", {}).get("engine"), timing, FROM_STORE)
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            continue
        if run is not None:
            runs.append(run)
    return runs


# ---------------------------------------------------------------------------
# the runs of run records
# ---------------------------------------------------------------------------
_RECORD_PARTS = ("spec", "timing", "versions")


def record_parts(text: str) -> dict:
    """The `spec`, `timing` and `versions` of a run record's JSON text (as records.py writes it: compact,
    keys sorted, so that these are the last members of `record` but for `summary`, `thermo` and
    `thermo_stride` between spec and timing), decoded alone: the rest (the series, 99 % of the text) is
    not parsed. ValueError if one is missing."""
    decoder = json.JSONDecoder()
    parts = {}
    for name in _RECORD_PARTS:
        key = f'"{name}":'
        # the last member of that name: a nested one of the same name could only come before it
        at = text.rfind(key) if name != "spec" else text.find(key, text.find('"record":{'))
        if at < 0:
            raise ValueError(f"no {name}")
        parts[name], _ = decoder.raw_decode(text, at + len(key))
    return parts


def recorded_runs(records_dir: str | Path, progress: Progress = _quiet) -> list[FinishedRun]:
    """The runs of the records in `records_dir` (every campaign's folder; a run several campaigns share
    once) that recorded their timing. Their digests are not checked (a cost estimate is not a result:
    a record altered since its export can only move the estimate); a record that cannot be read or
    holds no timing is left out."""
    from ..store.records import Records

    records = Records(records_dir)
    runs, seen = [], set()
    for name in records.campaign_names():
        paths = {run_id: path for run_id, path in records.paths(name).items() if run_id not in seen}
        if not paths:
            continue
        progress(f"  reading {len(paths)} run records in {records.root / name} ...")
        source = f"the records in {records.root / name}"
        for run_id, path in paths.items():
            try:
                parts = record_parts(gzip.decompress(path.read_bytes()).decode())
                run = _finished(parts["spec"], parts["versions"].get("engine"), parts["timing"], source)
            except (OSError, EOFError, zlib.error, ValueError, UnicodeDecodeError, AttributeError):
                continue
            if run is not None:
                seen.add(run_id)
                runs.append(run)
    return runs


# ---------------------------------------------------------------------------
# throughput
# ---------------------------------------------------------------------------
def _rate(runs: list[FinishedRun]) -> float:
    return sum(run.timing["particle_steps"] for run in runs) / sum(core_seconds_of(run.timing) for run in runs)


def _where(runs: list[FinishedRun]) -> str:
    sources = Counter(run.source for run in runs)
    hosts = sorted({run.timing["host"] for run in runs if "host" in run.timing})
    return ("; ".join(f"{count} in {source}" for source, count in sources.items())
            + (f", on {', '.join(hosts)}" if hosts else ""))


def measured_throughput(runs: Iterable[FinishedRun], spec: RunSpec, engine: str | None,
                        other_engines: bool = False) -> Throughput | None:
    """Total particle-steps over total core-seconds of the finished runs made by this engine (with
    `other_engines`: by any other, when this one made none) with the speed settings of `spec`, or None."""
    key_spec = as_json(spec)
    key = speed_key(key_spec)
    same = [run for run in runs if speed_key(run.spec) == key]
    mine = [run for run in same if run.engine == engine and engine is not None]
    if mine:
        return Throughput(_rate(mine), f"measured from {len(mine)} finished runs of {size_words(key_spec)} "
                                       f"({_where(mine)})")
    if not other_engines or not same:
        return None
    engines = ", ".join(sorted({run.engine or "unknown" for run in same}))
    now = f"the one built here is {engine}" if engine else "none is built here"
    return Throughput(_rate(same), f"measured from {len(same)} finished runs of {size_words(key_spec)} "
                                   f"({_where(same)}) by the engine {engines}, not this one ({now}; "
                                   "a newer engine may be faster: --probe measures it)")


def nearest_size_throughput(runs: Iterable[FinishedRun], spec: RunSpec, engine: str | None) -> Throughput | None:
    """The throughput of the finished runs of the size nearest to that of `spec` (in log N) with its other
    speed settings, of this engine where it made some; None if there are none."""
    settings = speed_settings(as_json(spec))
    same = [run for run in runs if speed_settings(run.spec) == settings]
    if not same:
        return None
    mine = [run for run in same if run.engine == engine and engine is not None] or same
    grains = spec.total_grains
    n = min({scene_grains(run.spec) for run in mine}, key=lambda m: (abs(math.log(m / grains)), m))
    at_n = [run for run in mine if scene_grains(run.spec) == n]
    engines = ", ".join(sorted({run.engine or "unknown" for run in at_n}))
    return Throughput(_rate(at_n), f"measured from {len(at_n)} finished runs of {size_words(at_n[0].spec)}, the "
                                   f"nearest size measured, not {size_words(as_json(spec))} ({_where(at_n)}; "
                                   f"engine {engines})")


def probe_file() -> Path:
    """The probes kept for this user: $XDG_CACHE_HOME/dustcampaign/PROBE_FILE (~/.cache by default)."""
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dustcampaign" / PROBE_FILE


def cached_probe(store: Store, spec: RunSpec, engine: str) -> Throughput | None:
    """The newest probe of this engine, host and speed settings kept in the user's cache (or, from older
    versions, in the store)."""
    key = speed_key(as_json(spec))
    found = [(p, where) for where in (probe_file(), store.root / PROBE_FILE) for p in _probes(where)
             if p.get("engine") == engine and p.get("host") == HOST
             and json.dumps(p.get("settings"), sort_keys=True) == key]
    if not found:
        return None
    probe, where = max(found, key=lambda item: item[0]["measured_at"])
    return Throughput(probe["particle_steps_per_s"], _probe_source(spec, probe, f"kept in {where}"))


def probe_aggregate(store: Store, spec: RunSpec, workdir: Path, progress: Progress = _quiet) -> Path:
    """The relaxed aggregate of `spec`'s size as a file: the store's, where it has relaxed it already, else
    built and relaxed in `workdir` (nothing is written into the store)."""
    from ..assembly.aggregate import aggregate_cache_path, build_spec
    from ..assembly.relax import relax_aggregate, relax_spec

    material = spec.material_obj()
    full_spec = {**build_spec(spec.n_grains, spec.filling_factor, spec.aggregate_seed, material),
                 "relax": relax_spec()}
    cached = aggregate_cache_path(store.aggregates_dir, full_spec, relaxed=True)
    if cached.is_file():
        return cached
    progress(f"    building and relaxing an aggregate of {spec.n_grains} grains ...")
    start = time.monotonic()
    built = build_aggregate(spec.n_grains, spec.filling_factor, spec.aggregate_seed, material)
    relaxed = relax_aggregate(built, niceness=10)
    progress(f"    relaxed in {time.monotonic() - start:.0f} s")
    return save_aggregate(relaxed, workdir / "aggregate.h5")


def probe_throughput(store: Store, spec: RunSpec, engine: str, seconds: float = PROBE_SECONDS,
                     progress: Progress = _quiet, expected: float = DEFAULT_THROUGHPUT) -> Throughput:
    """Run the engine for about `seconds` (at `expected` particle-steps per s; at most a whole run) on a
    collision of the size of `spec`: its relaxed aggregate, the run's own deck without early stop, one
    rank. The throughput (the run's first microseconds, where its contacts are) is kept in the user's
    cache (probe_file), or not kept if that cannot be written."""
    num = spec.numerics
    full_steps = max(1, round(num.duration / num.timestep))
    steps = min(full_steps, math.ceil(seconds * expected / spec.total_grains))  # never beyond a run
    probe = spec.model_copy(update={"numerics": num.model_copy(update={
        "duration": steps * num.timestep, "early_stop": EarlyStop(enabled=False)})})
    progress(f"  probing the engine at N = {spec.n_grains} (about {seconds:.0f} s of engine time; --no-probe "
             "assumes a throughput instead):")
    with tempfile.TemporaryDirectory(prefix="dust-probe-") as tmp:
        workdir = Path(tmp)
        prepare_run(probe, probe_aggregate(store, spec, workdir, progress), workdir)
        progress(f"    running {steps} steps of {spec.total_grains} grains ...")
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
              "steps": steps, "engine_seconds": elapsed, "particle_steps_per_s": spec.total_grains * steps / elapsed,
              "measured_at": time.strftime("%Y-%m-%dT%H:%M:%S")}
    progress(f"    {elapsed:.1f} s: {record['particle_steps_per_s']:.3g} particle-steps/s")
    path = probe_file()
    try:
        write_json_atomic(path, _probes(path) + [record])
        kept = f"now kept in {path}"
    except OSError as exc:
        kept = f"not kept: {exc}"
    return Throughput(record["particle_steps_per_s"], _probe_source(spec, record, kept))


def _probes(path: Path) -> list[dict]:
    try:
        probes = json.loads(path.read_text())
    except (OSError, ValueError):
        return []
    return [p for p in probes if isinstance(p, dict)] if isinstance(probes, list) else []


def _probe_source(spec: RunSpec, probe: dict, kept: str) -> str:
    return (f"measured by a {probe['engine_seconds']:.2g} s probe of N = {spec.n_grains} on {probe['host']} at "
            f"{probe['measured_at']} ({kept})")


def throughput_for(store: Store, runs: list[FinishedRun], spec: RunSpec, engine: str | None,
                   probe: bool | None, probe_seconds: float = PROBE_SECONDS,
                   progress: Progress = _quiet) -> Throughput:
    """Finished runs of this size and engine, else a kept probe of this engine, else finished runs of
    this size by another engine (with `probe` True: not before a new probe), else a new probe (unless
    `probe` is False, or the engine is not built), else finished runs of the nearest size, else the
    assumed DEFAULT_THROUGHPUT."""
    found = measured_throughput(runs, spec, engine)
    if found is None and engine is not None:
        found = cached_probe(store, spec, engine)
    if found is None and probe is not True:
        found = measured_throughput(runs, spec, engine, other_engines=True)
    if found is None and engine is not None and probe is not False and spec.projectile_grains is None:
        near = nearest_size_throughput(runs, spec, engine)
        found = probe_throughput(store, spec, engine, probe_seconds, progress,
                                 near.particle_steps_per_s if near else DEFAULT_THROUGHPUT)
    found = found or measured_throughput(runs, spec, engine, other_engines=True) or \
        nearest_size_throughput(runs, spec, engine)
    if found is None:
        why = "the engine is not built, so nothing" if engine is None else "no finished run or probe of this size"
        found = Throughput(DEFAULT_THROUGHPUT, f"assumed ({why} measured it)")
    return found


# ---------------------------------------------------------------------------
# simulated time
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class TimeOrigin:
    kind: str  # "no early stop", "none finished", "own set" or "nearest set"
    set_key: tuple | None = None  # the set the time is the mean of
    runs: int = 0  # how many runs of it
    sources: tuple[str, ...] = ()  # where they are
    differs: tuple[str, ...] = ()  # what of material, filling factor and impact parameter is not the run's


def _distance(a: tuple, b: tuple) -> float:
    """How far set b is from set a: in log N, log v and A, and beyond any of those where their material,
    filling factor or impact parameter differ."""
    n, phi, v, damping, offset, material, n_p = a
    n2, phi2, v2, damping2, offset2, material2, n_p2 = b
    apart = (phi != phi2) + (offset != offset2) + (material != material2)
    return (1e3 * apart + math.log(n2 / n) ** 2 + math.log(n_p2 / n_p) ** 2 + math.log(v2 / v) ** 2
            + (damping2 - damping) ** 2)


class SimulatedTimes:
    """The simulated time of finished runs, grouped by stop settings and set."""

    def __init__(self, runs: Iterable[FinishedRun]) -> None:
        self.sets: dict[str, dict[tuple, list[FinishedRun]]] = defaultdict(lambda: defaultdict(list))
        for run in runs:
            self.sets[stop_key(run.spec)][set_key(run.spec)].append(run)

    def expected(self, spec: RunSpec) -> tuple[float, TimeOrigin]:
        """(simulated time [s], which runs it is the mean of)."""
        num = spec.numerics
        if not num.early_stop.enabled:
            return num.duration, TimeOrigin("no early stop")
        data = as_json(spec)
        sets = self.sets.get(stop_key(data))
        if not sets:
            return num.duration, TimeOrigin("none finished")
        key = set_key(data)
        nearest = min(sets, key=lambda other: (_distance(key, other), other))
        runs = sets[nearest]
        differs = tuple(name for name, k in (("filling factor", 1), ("impact parameter", 4), ("material", 5))
                        if nearest[k] != key[k])
        origin = TimeOrigin("own set" if nearest == key else "nearest set", nearest, len(runs),
                            tuple(sorted({run.source for run in runs})), differs)
        return fmean(run.timing["simulated_time"] for run in runs), origin


def describe_simulated_time(origins: Iterable[TimeOrigin]) -> str:
    """Where the simulated times of a size's runs came from, in words."""
    counts = Counter(origins)
    if not counts:
        return ""
    parts = []
    fixed = {"no early stop": "the full duration (no early stop)",
             "none finished": "the full duration (assumed: early stop on, but no finished run with these stop settings)"}
    for kind, text in fixed.items():
        n = sum(count for origin, count in counts.items() if origin.kind == kind)
        if n:
            parts.append((n, text))
    own = [(origin, count) for origin, count in counts.items() if origin.kind == "own set"]
    if own:
        sizes = sorted({origin.runs for origin, _ in own})
        per = f"{sizes[0]}" if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}"
        sources = sorted({source for origin, _ in own for source in origin.sources})
        parts.append((sum(count for _, count in own),
                      f"the mean of its own (N, v, A) set's finished runs with these stop settings ({per} runs a "
                      f"set, in {' and '.join(sources)})"))
    near = [(origin, count) for origin, count in counts.items() if origin.kind == "nearest set"]
    if near:
        near.sort(key=lambda item: -item[1])
        shown = "; ".join(f"{set_label(origin.set_key)}: {origin.runs} runs in {' and '.join(origin.sources)}"
                          + (f", of another {' and '.join(origin.differs)}" if origin.differs else "")
                          for origin, _ in near[:3])
        more = f"; and {len(near) - 3} other sets" if len(near) > 3 else ""
        parts.append((sum(count for _, count in near),
                      f"the mean of the nearest set with finished runs of these stop settings, none of its own "
                      f"({shown}{more})"))
    if len(parts) == 1:
        return parts[0][1]
    return "; ".join(f"{n} runs at {text}" for n, text in parts)


# ---------------------------------------------------------------------------
# the estimate
# ---------------------------------------------------------------------------
def estimate_cost(specs: list[RunSpec], store: Store, engine: str | None, probe: bool | None = True,
                  probe_seconds: float = PROBE_SECONDS, runs: list[FinishedRun] | None = None,
                  progress: Progress = _quiet) -> list[SizeCost]:
    """The cost of running `specs`, one SizeCost per size (ascending), learned from `runs` (default: the
    store's finished runs; with recorded_runs, those of records too). `engine` is the engine version
    (None when it is not built: then nothing is measured by a probe); `probe`: throughput_for."""
    runs = finished_runs(store) if runs is None else runs
    times = SimulatedTimes(runs)
    by_size: dict[tuple[int, int | None], list[RunSpec]] = defaultdict(list)
    for spec in specs:
        by_size[spec.n_grains, spec.projectile_grains].append(spec)
    out = []
    for (n, n_p), group in sorted(by_size.items(), key=lambda item: (item[0][0], -(item[0][1] or item[0][0]))):
        throughputs: dict[str, Throughput] = {}  # one per speed setting of this size (usually one)
        work, core_seconds, simulated, origins = 0.0, 0.0, [], []
        for spec in group:
            key = speed_key(as_json(spec))
            if key not in throughputs:
                throughputs[key] = throughput_for(store, runs, spec, engine, probe, probe_seconds, progress)
            t_sim, origin = times.expected(spec)
            simulated.append(t_sim)
            origins.append(origin)
            steps = spec.total_grains * t_sim / spec.numerics.timestep
            work += steps
            core_seconds += steps / throughputs[key].particle_steps_per_s
        throughput = next(iter(throughputs.values()))
        if len(throughputs) > 1:
            throughput = Throughput(work / core_seconds, "; ".join(t.source for t in throughputs.values()))
        out.append(SizeCost(n, len(group), throughput, fmean(simulated), describe_simulated_time(origins),
                            core_seconds, n_p))
    return out


def learning_dirs(records_dir: str | Path | None) -> list[Path]:
    """The records folders a dry run learns from: `records_dir` if given, and the default one of `campaign
    report` and `figures` (results/ here), and the results/ of the checkout the package runs from."""
    from ..paths import IN_CHECKOUT, REPO_ROOT

    candidates = [Path(records_dir)] if records_dir is not None else []
    candidates.append(Path("results"))
    if IN_CHECKOUT:
        candidates.append(REPO_ROOT / "results")
    out, seen = [], set()
    for path in candidates:
        resolved = path.resolve()
        if resolved not in seen and path.is_dir():
            seen.add(resolved)
            out.append(path)
    return out


def dry_run(plan, retry_failed: bool, probe: bool | None = None, probe_seconds: float = PROBE_SECONDS,
            records_dir: str | Path | None = None, progress: Progress = _quiet) -> dict:
    """The runs of a campaign's plan (campaign.plan_campaign, without records) to do and their expected
    cost: a run with a valid record in `records_dir` is done; the estimate learns from the store and
    from the records of learning_dirs. `progress` gets a line as each step begins, the first within a
    second or two of the start. Writes nothing but a probe's measurement (probe_throughput)."""
    engine = plan.versions["engine"]
    in_store = sum(1 for run_id in set(plan.run_ids) if plan.states[run_id] == "done")
    recorded: set[str] = set()
    if records_dir is not None and engine:
        from ..store.records import Records

        records = Records(records_dir)
        with_file = {run_id for name in records.campaign_names() for run_id in records.paths(name)}
        candidates = [run_id for run_id in dict.fromkeys(plan.run_ids)
                      if run_id in with_file and plan.states[run_id] != "done"]
        if candidates:
            progress(f"  checking the {len(candidates)} run records of this campaign's runs in {records_dir} ...")
        recorded = {run_id for run_id in candidates if records.is_done(run_id)}
        plan.states.update(dict.fromkeys(recorded, "done"))
    todo = plan.todo(retry_failed)
    runs = finished_runs(plan.store)
    for folder in learning_dirs(records_dir):
        runs.extend(recorded_runs(folder, progress))
    sizes = estimate_cost([spec for spec, _ in todo], plan.store, engine, probe, probe_seconds, runs, progress)
    return {
        "runs": len(set(plan.run_ids)),
        "in_store": in_store,
        "in_records": len(recorded),
        "to_run": len(todo),
        "learned_from": dict(Counter(run.source for run in runs)),
        "sizes": {size.label: size.to_dict() for size in sizes},
        "core_seconds_per_run": {size.label: size.core_seconds / size.runs for size in sizes},
        "total_core_hours": sum(size.core_seconds for size in sizes) / 3600.0,
        "engine_built": engine is not None,
        "engine": engine,
    }


def done_where(report: dict, store, records_dir: str | Path | None = None) -> str:
    """Where dry_run's `report` found the runs done: "N done in STORE", and with `records_dir` (the one
    dry_run was given) ", M with a record in RECORDS (done)"."""
    records = "" if records_dir is None else f", {report['in_records']} with a record in {records_dir} (done)"
    return f"{report['in_store']} done in {store.root}{records}"
