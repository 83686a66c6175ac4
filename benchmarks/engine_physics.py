"""Benchmark: an engine change leaves the physics where the committed paper records have it.

    python benchmarks/engine_physics.py STORE [--records results/paper] [--output benchmarks/results/engine_physics.md]

STORE holds runs of the new engine under the paper campaign's protocol (campaigns/paper.yaml numerics): Table 1's
set (N = 1250, 20 m/s, both dampings, ten orientations) and the nine stratified sets of benchmarks/paper_cost.py
(orientations 0-2). Sweeps for them: `python benchmarks/engine_physics.py --write-sweeps DIR`, then
`campaign run DIR/<each>.yaml --store STORE`. Against the records of the same collisions (same N, v, A and
orientation) made with the earlier engine, it checks:

- Table 1 at 2 us: each cell (the channels' work, E_kin, E_rot, E_pot, E_diss, E_fin), mean over the
  orientations, within 0.5 % of the records' mean (the collisions are deterministic up to 2 us, so the pair
  differences are tiny), and every new run's energy closure within 1e-3;
- the outcomes, paired by orientation: the mean over pairs of the final N_s and X differences within 0.02 and
  within two standard errors of that mean (single runs are chaotic after the collision: the paired spread is
  the floor a change of rounding alone gives);
- what a run costs: the engine's CPU time per simulated microsecond of each pair, new over the records' (per
  size; the runs stop at their own times, so the time per microsecond, not per run, is compared; the records'
  CPU times were taken on cores shared with other work, as these are).

Prints the tables and writes them as markdown (--output) and JSON beside it.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from dustcampaign.report.results import TABLE1_COLUMNS, campaign_table, records_table
from dustcampaign.store.records import read_record
from dustcampaign.store.store import Store
from dustcampaign.workflow.cost import core_seconds_of
from dustcampaign.workflow.runner import TIMING_FILE

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).resolve().parent / "results"
TABLE1_SETS = [(1250, 20.0, 0.5), (1250, 20.0, 1.0)]
TABLE1_ORIENTATIONS = 10
STRATIFIED = [  # benchmarks/paper_cost.py
    (1250, 10.0, 1.0), (2500, 15.0, 0.75), (3750, 20.0, 1.0),
    (1250, 20.0, 0.5), (2500, 25.0, 1.0), (3750, 30.0, 0.5),
    (1250, 30.0, 0.75), (2500, 10.0, 0.5), (3750, 15.0, 0.75),
]
PAIRED_ORIENTATIONS = 3
CELL_TOLERANCE = 0.005  # relative, per Table 1 cell
CLOSURE_TOLERANCE = 1e-3
OUTCOME_TOLERANCE = 0.02  # mean paired difference of N_s and X
KEY = ["n_grains", "velocity", "damping_ratio", "orientation_seed"]


def write_sweeps(folder: Path) -> list[Path]:
    """One sweep per set, under the paper campaign's material and numerics."""
    paper = yaml.safe_load((ROOT / "campaigns" / "paper.yaml").read_text())
    folder.mkdir(parents=True, exist_ok=True)
    sets = [("table1", [1250], [20.0], [0.5, 1.0], TABLE1_ORIENTATIONS)]
    sets += [(f"paired{k}", [n], [v], [a], PAIRED_ORIENTATIONS) for k, (n, v, a) in enumerate(STRATIFIED)]
    paths = []
    for name, n, v, a, repeats in sets:
        sweep = {"name": name, "description": "engine check against results/paper", "material": paper["material"],
                 "axes": {"n_grains": n, "filling_factor": paper["axes"]["filling_factor"], "velocity": v,
                          "damping_ratio": a, "repeats": repeats},
                 "numerics": paper["numerics"]}
        path = folder / f"{name}.yaml"
        path.write_text(yaml.safe_dump(sweep, sort_keys=False))
        paths.append(path)
    return paths


def records_frame(records_dir: Path) -> pd.DataFrame:
    records = [read_record(p) for p in sorted(records_dir.glob("runs/*.json.gz"))]
    table = records_table(records)
    table["core_seconds"] = [core_seconds_of(r["timing"]) for r in records]
    return table


def store_frame(store: Store) -> pd.DataFrame:
    table = campaign_table(store)
    table["core_seconds"] = [core_seconds_of(json.loads((store.run_dir(r) / TIMING_FILE).read_text()))
                             for r in table.run_id]
    return table


def select(table: pd.DataFrame, sets: list[tuple], orientations: int) -> pd.DataFrame:
    keep = np.zeros(len(table), dtype=bool)
    for n, v, a in sets:
        keep |= ((table.n_grains == n) & np.isclose(table.velocity, v) & np.isclose(table.damping_ratio, a)
                 & (table.orientation_seed < orientations)).to_numpy()
    return table[keep]


def table1_rows(new: pd.DataFrame, old: pd.DataFrame) -> list[dict]:
    rows = []
    for n, v, a in TABLE1_SETS:
        ours, theirs = select(new, [(n, v, a)], TABLE1_ORIENTATIONS), select(old, [(n, v, a)], TABLE1_ORIENTATIONS)
        both = set(ours.orientation_seed) & set(theirs.orientation_seed)
        ours, theirs = ours[ours.orientation_seed.isin(both)], theirs[theirs.orientation_seed.isin(both)]
        for column in TABLE1_COLUMNS:
            new_mean, old_mean = ours[column].mean(), theirs[column].mean()
            rel = (new_mean - old_mean) / abs(old_mean) if old_mean else math.nan
            rows.append({"damping_ratio": a, "quantity": column.replace("_J", ""), "runs": len(both),
                         "new_pJ": new_mean * 1e12, "old_pJ": old_mean * 1e12, "relative": rel,
                         "within": bool(abs(rel) <= CELL_TOLERANCE)})
    return rows


def paired_rows(new: pd.DataFrame, old: pd.DataFrame) -> tuple[list[dict], dict]:
    pairs = select(new, STRATIFIED, PAIRED_ORIENTATIONS).merge(
        select(old, STRATIFIED, PAIRED_ORIENTATIONS), on=KEY, suffixes=("_new", "_old"))
    rows = [{**{k: r[k] for k in KEY}, "dNs": r.final_Ns_new - r.final_Ns_old, "dX": r.final_X_new - r.final_X_old,
             "new_core_s_per_us": r.core_seconds_new / (r.final_time_s_new * 1e6),
             "old_core_s_per_us": r.core_seconds_old / (r.final_time_s_old * 1e6)}
            for _, r in pairs.iterrows()]
    summary = {"pairs": len(rows), "speedup_per_size": {
        int(n): sum(r["old_core_s_per_us"] for r in rows if r["n_grains"] == n)
        / sum(r["new_core_s_per_us"] for r in rows if r["n_grains"] == n)
        for n in sorted({r["n_grains"] for r in rows})}}
    for quantity in ("dNs", "dX"):
        values = np.array([r[quantity] for r in rows])
        mean = float(values.mean()) if len(values) else math.nan
        se = float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan
        summary[quantity] = {"mean": mean, "se": se, "mean_abs": float(np.abs(values).mean()) if len(values) else math.nan,
                             "within": bool(abs(mean) <= OUTCOME_TOLERANCE and abs(mean) <= 2 * se)}
    return rows, summary


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path, nargs="?")
    parser.add_argument("--records", type=Path, default=ROOT / "results" / "paper")
    parser.add_argument("--write-sweeps", type=Path, metavar="DIR", help="write the sweeps of the check and stop")
    parser.add_argument("--output", type=Path, default=RESULTS / "engine_physics.md")
    args = parser.parse_args()
    if args.write_sweeps:
        for path in write_sweeps(args.write_sweeps):
            print(path)
        return
    if args.store is None:
        parser.error("STORE is required (or --write-sweeps DIR)")

    new, old = store_frame(Store(args.store)), records_frame(args.records)
    engines = sorted({json.loads((Store(args.store).run_dir(r) / "spec.json").read_text())["versions"]["engine"]
                      for r in new.run_id}) if "run_id" in new else []
    table1 = table1_rows(new, old)
    closure = float(np.nanmax(np.abs(select(new, TABLE1_SETS + STRATIFIED, TABLE1_ORIENTATIONS).closure_error)))
    pairs, summary = paired_rows(new, old)
    result = {"new_engines": engines, "records": str(args.records), "table1": table1,
              "max_abs_closure_error": closure, "closure_within": closure <= CLOSURE_TOLERANCE,
              "pairs": pairs, "paired": summary}

    lines = ["# The new engine against the committed paper records (`python benchmarks/engine_physics.py STORE`)", "",
             f"New runs' engine: {', '.join(engines) or '?'}; records: `{args.records.relative_to(ROOT) if args.records.is_relative_to(ROOT) else args.records}`.", "",
             f"## Table 1 at 2 us (N = 1250, 20 m/s), mean over the orientations both have; tolerance {CELL_TOLERANCE:.1%}", "",
             "| A/A_orig | quantity | runs | new [pJ] | records [pJ] | relative | within |", "|---|---|---|---|---|---|---|"]
    for r in table1:
        lines.append(f"| {r['damping_ratio']:g} | {r['quantity']} | {r['runs']} | {r['new_pJ']:.4f} | {r['old_pJ']:.4f} "
                     f"| {r['relative']:+.2e} | {'yes' if r['within'] else '**no**'} |")
    lines += ["", f"Largest |energy closure error| of the new runs: {closure:.2e} (tolerance {CLOSURE_TOLERANCE:g}).", "",
              f"## Outcomes paired by orientation (the nine stratified sets, orientations 0-{PAIRED_ORIENTATIONS - 1})", "",
              f"{summary['pairs']} pairs; new minus records:", "",
              "| quantity | mean | standard error | mean abs | within 0.02 and 2 se |", "|---|---|---|---|---|"]
    for quantity in ("dNs", "dX"):
        s = summary[quantity]
        lines.append(f"| {quantity} | {s['mean']:+.4f} | {s['se']:.4f} | {s['mean_abs']:.4f} | "
                     f"{'yes' if s['within'] else '**no**'} |")
    lines += ["", "Engine CPU time per simulated microsecond, records over new (the speed-up on real runs): " + ", ".join(
        f"N = {n}: {x:.2f}" for n, x in summary["speedup_per_size"].items()) + ".", "",
        "| N | v [m/s] | A/A_orig | orientation | dN_s | dX | core-s per us, new | records |", "|---|---|---|---|---|---|---|---|"]
    for r in pairs:
        lines.append(f"| {r['n_grains']} | {r['velocity']:g} | {r['damping_ratio']:g} | {r['orientation_seed']} "
                     f"| {r['dNs']:+.4f} | {r['dX']:+.4f} | {r['new_core_s_per_us']:.2f} | {r['old_core_s_per_us']:.2f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    args.output.with_suffix(".json").write_text(json.dumps(result, indent=1, default=float) + "\n")


if __name__ == "__main__":
    main()
