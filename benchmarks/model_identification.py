"""Which reading of the paper's contact model is the paper's? Every reading scored against every
quantitative statement of the paper at once, in one table.

    nice python benchmarks/model_identification.py [--candidates default,kinetic,...] [--only table1,beta,...]
        [--dry-run [--probe]] [--store DIR] [--workers N] [--tiny]

The readings (identification_plan): today's default, kinetic, reading 1 (cdt torques) with the static and
with the kinetic sliding law, static sliding with kinetic torques, reading 2 (spring_reset history),
reading 3 (the critical stiffnesses), and reading 4: the stiffness factors identified on Table 1, Fig. 9
and Fig. 10 by a grid (identification_stiffness), alone, with the history reset, and (its sliding factor)
with cdt torques. Each runs at its own timestep (identification_plan.candidate_timestep), printed with it.

The statements, their cells and bounds, and which identify and which only validate:
identification_statements. The ranking rule (identification_score, fixed before any run):
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from identification_plan import (  # noqa: E402
    ALL_CANDIDATES,
    ASSUMED_BEST,
    GRID_ORIENTATIONS,
    IDENTIFIED_CANDIDATES,
    STATEMENTS,
    TABLE1_ORIENTATIONS,
    RunSet,
    candidate_numerics,
    candidate_timestep,
    coarse_grid,
    grid_name,
    refined_grid,
    run_sets,
    stiffness_keys,
    table1_set,
)
from identification_score import RANKING_RULE, rank, reading_score  # noqa: E402
from identification_statements import (  # noqa: E402
    beta_cells,
    fig6_cells,
    fig9_cells,
    fig10_cells,
    section31_cells,
    table1_cells,
    timestep_cells,
)
from identification_stiffness import identify  # noqa: E402
from identification_table import dry_run_text, markdown  # noqa: E402

from dustcampaign.errors import DustError  # noqa: E402
from dustcampaign.model.materials import resolve_material  # noqa: E402
from dustcampaign.store.records import campaign_records, export_campaign  # noqa: E402
from dustcampaign.store.store import Store  # noqa: E402
from dustcampaign.store.summaries import run_summary  # noqa: E402
from dustcampaign.workflow.campaign import run_program_sweep, versions  # noqa: E402
from dustcampaign.workflow.sweep import RunSpec, expand  # noqa: E402

__doc__ += "\n" + RANKING_RULE + "\n"
RESULTS = Path(__file__).resolve().parent / "results"
STATEMENT_ORDER = ("table1", "timestep", "beta", "fig6", "section31")  # cheap first; fig9, fig10: table1's runs


class Runs:
    """The store, and the runs of a run set as the identification reads them: run when asked, else only
    what is done already (a killed identification resumes: done runs are never run again).

    With a records folder (`records_dir`), every identification campaign's done runs are written there as
    run records once it has run, and a planned run the store does not hold counts as done when the folder
    has a record of the same spec (RunSpec.identity: the same collision, whatever code or engine made it;
    a record names its engine). So runs committed as records in one sitting are not run again in the next,
    after the code's changes have given every run a new id: committed records stay valid as the record of
    the engine they name."""

    def __init__(self, store_dir: Path, run: bool, workers: int | None, need_engine: bool = True,
                 records_dir: Path | None = None):
        self.store_dir, self.run, self.workers, self.records_dir = store_dir, run, workers, records_dir
        self.store = Store(store_dir)
        self._recorded: dict[str, dict] | None = None
        self.engines: set[str] = set()  # the engines that made the runs read so far
        try:
            self.versions = versions()
        except DustError:
            if need_engine:
                raise
            from dustcampaign.engine.code_digest import run_code_digest

            self.versions = {"code": run_code_digest(), "engine": None}

    def planned(self, run_set: RunSet, candidate: str) -> list[tuple]:
        """(spec, run id) of every run of the set, in the campaign's order."""
        sweep = run_set.sweep(candidate)
        specs = expand(sweep, resolve_material(sweep.material))
        return [(spec, spec.run_id(self.versions)) for spec in specs]

    def done(self, run_set: RunSet, candidate: str, execute: bool = True) -> list[dict]:
        """The set's done runs: {"run_id", "spec", "summary" (with its series), "engine"}, from the store, else
        from a record of the same spec."""
        name = run_set.sweep_name(candidate)
        planned = self.planned(run_set, candidate)
        # a set whose every run the store or the records hold is not run again (the sweep runs as a whole)
        if self.run and execute and not all(self.is_done(spec, run_id) for spec, run_id in planned):
            _, status = run_program_sweep(self.store_dir, name, run_set.sweep_text(candidate), self.workers)
            if status.get("first_failure"):  # scored without it; `campaign run --retry-failed` of the sweep retries
                print(f"  {name}: a run failed: {status['first_failure']}", flush=True)
            self.export(name)
        recorded = self.recorded()
        out = []
        for spec, run_id in planned:
            if self.versions["engine"] is not None and self.store.state(run_id) == "done":
                committed = json.loads((self.store.run_dir(run_id) / "spec.json").read_text())
                out.append({"run_id": run_id, "spec": committed["spec"], "summary": run_summary(self.store, run_id),
                            "engine": committed["versions"]["engine"]})
            elif (record := recorded.get(identity_key(spec))) is not None:
                out.append({"run_id": record["run_id"], "spec": record["spec"],
                            "summary": {**record["summary"], "series": record["series"]},
                            "engine": record["versions"]["engine"]})
        self.engines.update(r["engine"] for r in out)
        return out

    def export(self, name: str) -> None:
        """The records of campaign `name`'s done runs into the records folder (none without one)."""
        if self.records_dir is None:
            return
        try:
            out = export_campaign(self.store, name, self.records_dir, frames=False)
        except DustError as exc:  # the campaign did not get as far as the store (its runs are scored without it)
            print(f"  {name}: no records written: {exc}", flush=True)
            return
        for run_id, why in out["skipped"]:
            print(f"  {name}: no record of {run_id}: {why}", flush=True)
        if self._recorded is not None:
            self._add_records(name)

    def recorded(self) -> dict[str, dict]:
        """Spec identity -> a valid record of it, from every campaign in the records folder (a run set's sweep
        name changes with its protocol's text; the specs of its runs need not)."""
        if self._recorded is None:
            self._recorded = {}
            if self.records_dir is not None and Path(self.records_dir).is_dir():
                for folder in sorted(Path(self.records_dir).iterdir()):
                    if folder.is_dir():
                        self._add_records(folder.name)
        return self._recorded

    def _add_records(self, name: str) -> None:
        for record in campaign_records(Path(self.records_dir), name)[0]:
            self._recorded.setdefault(identity_key(RunSpec.model_validate(record["spec"])), record)

    def is_done(self, spec: RunSpec, run_id: str) -> bool:
        return ((self.versions["engine"] is not None and self.store.state(run_id) == "done")
                or identity_key(spec) in self.recorded())

    def run_ids(self, run_sets: list[RunSet], candidate: str) -> list[str]:
        return [run_id for s in run_sets for _, run_id in self.planned(s, candidate)]


def identity_key(spec: RunSpec) -> str:
    """What makes two runs the same collision, as text (RunSpec.identity)."""
    return json.dumps(spec.identity(), sort_keys=True)


# ---------------------------------------------------------------------------
# reading 4's grid
# ---------------------------------------------------------------------------
def grid_sets(points, orientations, scale: str) -> dict[tuple[float, float], tuple[str, RunSet, float]]:
    out = {}
    for s, t in points:
        keys = stiffness_keys(s, t)
        dt = candidate_timestep(keys)
        out[(s, t)] = (grid_name(s, t), table1_set(keys, dt, orientations, scale), dt)
    return out


def stiffness_stage(runs: Runs, scale: str, execute: bool) -> dict:
    def runs_of(points, orientations):  # a point counts once all its runs are done
        out = {}
        for point, (name, run_set, _) in grid_sets(points, orientations, scale).items():
            done = runs.done(run_set, name, execute)
            out[point] = done if len(done) == len(runs.planned(run_set, name)) else []
        return out
    result = identify(runs_of(coarse_grid(), GRID_ORIENTATIONS), lambda pts: runs_of(pts, TABLE1_ORIENTATIONS))
    timesteps = {f"{s:g}/{t:g}": dt for (s, t), (_, _, dt) in grid_sets(
        coarse_grid() + (refined_grid(result["coarse_best"]) if result.get("coarse_best") else []),
        GRID_ORIENTATIONS, scale).items()}
    return {**result, "timesteps": timesteps}


# ---------------------------------------------------------------------------
# one reading's cells
# ---------------------------------------------------------------------------
def beta_table(runs: Runs, run_set: RunSet, candidate: str):
    """The campaign table of the set's done runs (the store's and the records'), for the exponent fits."""
    from dustcampaign.report.results import records_table

    done = runs.done(run_set, candidate, execute=False)
    return records_table(done) if done else None


def reading_cells(runs: Runs, name: str, numerics: dict, dt: float, only: set[str], scale: str) -> list:
    """Every statement's cells of one reading; the statements in `only` are run first if asked to."""
    sets = run_sets(numerics, dt, scale)
    for statement in STATEMENT_ORDER:
        if statement in only or (statement == "table1" and only & {"fig9", "fig10"}):
            for run_set in sets[statement]:
                runs.done(run_set, name)
    def complete(run_sets_of: list[RunSet]) -> list[dict]:
        """The done runs of a statement's run sets, or none while any is missing: a statement is scored on
        all its runs or not at all (Fig. 6 from the Table 1 runs alone would be one set per damping)."""
        done = [r for s in run_sets_of for r in runs.done(s, name, execute=False)]
        return done if len(done) == sum(len(runs.planned(s, name)) for s in run_sets_of) else []

    table1 = complete(sets["table1"])
    coarse, fine = complete(sets["timestep"][:1]), complete(sets["timestep"][1:])
    beta = beta_table(runs, sets["beta"][0], name) if complete(sets["beta"]) else None
    return (table1_cells(table1) + fig9_cells(table1) + fig10_cells(table1)
            + section31_cells(complete(sets["section31"]))
            + fig6_cells(complete(sets["fig6"])) + beta_cells(beta) + timestep_cells(coarse, fine, dt))


def resolve_candidates(names: list[str], stage: dict) -> dict[str, dict]:
    """name -> {"numerics", "timestep", "note"}; reading 4's candidates take the identified factors, or
    (before the grid has run) the coarse best or ASSUMED_BEST, said in the note."""
    identified, note = stage.get("identified"), ""
    if identified is None:
        identified = stage.get("coarse_best") or ASSUMED_BEST
        note = (f"factors {identified[0]:g} / {identified[1]:g} assumed until the grid has run "
                f"({'coarse best' if stage.get('coarse_best') else 'the quick scan of issue 25'})")
    out = {}
    for name in names:
        numerics = candidate_numerics(name, tuple(identified))
        out[name] = {"numerics": numerics, "timestep": candidate_timestep(numerics),
                     "note": note if name in IDENTIFIED_CANDIDATES else ""}
    return out


# ---------------------------------------------------------------------------
# the dry run
# ---------------------------------------------------------------------------
def dry_run(runs: Runs, names: list[str], only: set[str], scale: str, probe: bool) -> dict:
    """Per candidate and statement: runs, those already in the store, those to run that no row above
    counts already (shared runs are counted once), and their core-hours (workflow.cost)."""
    from dustcampaign.workflow.cost import estimate_cost, finished_runs, learning_dirs, recorded_runs

    learned = finished_runs(runs.store)
    for folder in learning_dirs(None):
        learned.extend(recorded_runs(folder))
    counted: set[str] = set()
    rows, sources = [], {}

    def row(candidate: str, statement: str, dt: float, planned: list[tuple]) -> None:
        unique = dict((run_id, spec) for spec, run_id in planned)
        in_store = {r for r, spec in unique.items() if runs.is_done(spec, r)}
        new = {r: s for r, s in unique.items() if r not in in_store and r not in counted}
        counted.update(unique)
        sizes = estimate_cost(list(new.values()), runs.store, runs.versions["engine"], None if probe else False,
                              runs=learned) if new else []
        for size in sizes:
            sources.setdefault(f"N = {size.n_grains}", set()).add(
                f"{size.throughput.particle_steps_per_s:.3g} particle-steps/s, {size.throughput.source}")
        rows.append({"candidate": candidate, "statement": statement, "timestep_ps": dt * 1e12, "runs": len(unique),
                     "in_store": len(in_store), "to_run": len(new),
                     "core_hours": sum(size.core_seconds for size in sizes) / 3600.0})

    stage = stiffness_stage(runs, scale, execute=False)
    if set(names) & set(IDENTIFIED_CANDIDATES) and only & {"table1", "fig9", "fig10"}:
        centre = stage.get("coarse_best") or ASSUMED_BEST
        for label, points, orientations in (("grid, coarse", coarse_grid(), GRID_ORIENTATIONS),
                                            ("grid, refined", refined_grid(centre), TABLE1_ORIENTATIONS)):
            for (s, t), (name, rs, dt) in grid_sets(points, orientations, scale).items():
                row("reading 4 grid", f"{label} {s:g}/{t:g}", dt, runs.planned(rs, name))
    candidates = resolve_candidates(names, stage)
    for name, cand in candidates.items():
        sets = run_sets(cand["numerics"], cand["timestep"], scale)
        for statement in STATEMENTS:
            if statement in only:
                row(name, statement, cand["timestep"], [p for s in sets[statement] for p in runs.planned(s, name)])
    return {"rows": rows, "candidates": candidates, "learned_from": len(learned), "engine": runs.versions["engine"],
            "throughputs": {size: sorted(found) for size, found in sorted(sources.items())}}


# ---------------------------------------------------------------------------
# the command line
# ---------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--candidates", default=",".join(ALL_CANDIDATES), help=f"comma-separated, of {', '.join(ALL_CANDIDATES)}")
    ap.add_argument("--only", default=",".join(STATEMENTS), help=f"statements to run, comma-separated, of {', '.join(STATEMENTS)} "
                    "(fig9 and fig10 are table1's runs; reading 4's grid runs with table1, fig9 or fig10); "
                    "the table shows every statement measured so far")
    ap.add_argument("--dry-run", action="store_true", help="print the runs and core-hours per candidate and statement; run nothing")
    ap.add_argument("--score-only", action="store_true", help="run nothing; score what the store holds")
    ap.add_argument("--probe", action="store_true", help="with --dry-run: measure the engine's speed where nothing has")
    ap.add_argument("--store", default="store", help="the store to run into and reuse (default: store, as make's STORE)")
    ap.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    ap.add_argument("--records", default=str(RESULTS / "identification_records"),
                    help="run records: each campaign's done runs are written there, and a run with a record of its "
                    "spec there counts as done (default: benchmarks/results/identification_records; 'none': no records)")
    ap.add_argument("--tiny", action="store_true", help="every scene at N = 40 and a few us (a check of the scoring, not a result)")
    ap.add_argument("--output", default=None, help="output path without suffix (default: benchmarks/results/"
                    "model_identification, or ..._tiny with --tiny)")
    args = ap.parse_args(argv)
    names = [n for n in args.candidates.split(",") if n]
    only = {s for s in args.only.split(",") if s}
    if unknown := [n for n in names if n not in ALL_CANDIDATES]:
        ap.error(f"unknown candidates {unknown}; known: {list(ALL_CANDIDATES)}")
    if unknown := sorted(only - set(STATEMENTS)):
        ap.error(f"unknown statements {unknown}; known: {list(STATEMENTS)}")
    scale = "tiny" if args.tiny else "paper"
    out = Path(args.output or RESULTS / ("model_identification_tiny" if args.tiny else "model_identification"))

    records_dir = None if args.records == "none" or args.tiny else Path(args.records)
    runs = Runs(Path(args.store), run=not (args.dry_run or args.score_only), workers=args.workers,
                need_engine=not (args.dry_run or args.score_only), records_dir=records_dir)
    if args.dry_run:
        print(dry_run_text(dry_run(runs, names, only, scale, args.probe)))
        return
    wants_grid = (runs.run and bool(set(names) & set(IDENTIFIED_CANDIDATES))
                  and bool(only & {"table1", "fig9", "fig10"}))
    stage = stiffness_stage(runs, scale, execute=wants_grid)
    if wants_grid:
        print(f"  reading 4: coarse best {stage.get('coarse_best')}, identified {stage.get('identified')}", flush=True)
    candidates = resolve_candidates(names, stage)
    results, waiting = {}, []
    for name, cand in candidates.items():
        if name in IDENTIFIED_CANDIDATES and stage.get("identified") is None:
            print(f"  {name}: skipped, the stiffness factors are not identified yet", flush=True)
            waiting.append(name)
            continue
        cells = reading_cells(runs, name, cand["numerics"], cand["timestep"], only, scale)
        results[name] = {**cand, "cells": [c.to_dict() for c in cells], "score": reading_score(cells)}
        score = results[name]["score"]
        print(f"  {name} ({cand['timestep'] * 1e12:g} ps): {score['met']}/{score['scored']} cells met, "
              f"rms log ratio {score['rms_log_ratio']:.3f}", flush=True)
        write(out, results, stage, scale, waiting, runs.engines)
    write(out, results, stage, scale, waiting, runs.engines)
    print(out.with_suffix(".md").read_text())


def write(out: Path, results: dict, stage: dict, scale: str, waiting: list[str], engines: set[str]) -> None:
    ranking = rank({name: r["score"] for name, r in results.items()})
    document = {"rule": RANKING_RULE, "scale": scale, "ranking": ranking, "readings": results, "stiffness": stage,
                "not_identified_yet": waiting, "engines": sorted(engines)}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps(finite_or_none(document), indent=1))
    out.with_suffix(".md").write_text(markdown(document))



def finite_or_none(value):
    """`value` with every NaN or infinity (a cell not run, an error of one orientation) as None: strict JSON."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    return value


if __name__ == "__main__":
    main()
