"""What the paper study can still gain from stopping earlier and integrating fewer grains, from run records.

    python benchmarks/cost_bounds.py [--records results/paper] [--full-runs benchmarks/results/reference_runs]
                                     [--output benchmarks/results/cost_bounds.json]

The default protocol (campaigns/paper.yaml) already stops once N_s and X have settled and the two largest
fragments are cold, and takes fragments that have left for good out of the integration. This script asks,
of the runs it has finished (`--records`, run records of the paper campaign), how much cheaper the study
could get by those two levers at all, at today's engine speed per grain:

- `measured`: the engine core-seconds of the records, extrapolated to the 450 runs (the mean of each
  (N, v, A) set times 10 orientations).
- `oracle_stop`: every run stopped at the first check after which its N_s and X stay within 0.01 of their
  final values until its end (plus one check): no stop rule that reads the run as it goes can do better
  without changing an outcome by more than 0.01.
- `oracle_stop_n1_n2`: that, and from the start only the grains of the two largest fragments integrated
  (the least any removal of grains must keep: N_s and X are N1 and N2).
- `dense_phase`: the first 10 us of every run as run today (all grains present until they leave).

A run's cost over part of its time is its measured core-seconds times the share of its particle-time
(grains integrated x time, from the thermo's count of grains that have left) in that part: the cost
per grain-step of a run taken as constant over the run.

It then replays stop rules on the same records (`analysis.settle.stop_index`, the deck's rule) with
other internal-energy limits and settle times, giving each rule's cost against the protocol's and the
change it makes to N_s and X at its stop against the record's end; and replays outcome-only rules (no
energy condition) on the runs of the paper's full 60 us (`--full-runs`), where the end is the paper's.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from dustcampaign.analysis.settle import stop_index
from dustcampaign.model.materials import SILICA
from dustcampaign.store.records import read_record
from dustcampaign.workflow.cost import core_seconds_of
from dustcampaign.workflow.sweep import EarlyStop

ROOT = Path(__file__).resolve().parent.parent
RUNS_PER_SET = 10
DENSE_PHASE = 10e-6  # [s]
STOP = EarlyStop()  # the early stop's defaults: its outcome tolerance (of N_s and X) and its min_time
OUTCOME_TOLERANCE = STOP.outcome_tolerance


def outcome(record: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(check times [s], N1, N2, N_s, X) of a record's series; N_s, X as Eqs. 17 and 16."""
    series = record["series"]
    n_total = 2 * record["spec"]["n_grains"]
    n1, n2 = np.asarray(series["N1"], dtype=float), np.asarray(series["N2"], dtype=float)
    return np.asarray(series["time"]), n1, n2, 1.0 - (n1 + n2) / n_total, (n1 - n2) / n_total


def integrated_grains(record: dict, times: np.ndarray) -> np.ndarray:
    """Grains in the integration at `times`: all 2N less those that have left (thermo n_left)."""
    thermo = record["thermo"]
    left = np.interp(times, thermo["Time"], thermo["n_left"]) if "n_left" in thermo else np.zeros_like(times)
    return 2 * record["spec"]["n_grains"] - left


def settled_index(ns: np.ndarray, x: np.ndarray) -> int:
    """First check from which N_s and X stay within the tolerance of their final values."""
    off = np.nonzero((np.abs(ns - ns[-1]) > OUTCOME_TOLERANCE) | (np.abs(x - x[-1]) > OUTCOME_TOLERANCE))[0]
    return int(off[-1]) + 1 if off.size else 0


def share(times: np.ndarray, grains: np.ndarray, until: float) -> float:
    """Share of a run's particle-time spent before `until`."""
    keep = times <= until * (1.0 + 1e-12)
    return float(np.trapezoid(grains[keep], times[keep]) / np.trapezoid(grains, times))


def bounds(records: list[dict]) -> dict:
    per_set: dict[tuple, list[dict]] = defaultdict(list)
    for record in records:
        spec = record["spec"]
        times, n1, n2, ns, x = outcome(record)
        grains = integrated_grains(record, times)
        cpu = core_seconds_of(record["timing"])
        k = min(settled_index(ns, x) + 1, len(times) - 1)
        full = np.trapezoid(grains, times)
        per_set[(spec["n_grains"], spec["velocity"], spec["damping_ratio"])].append({
            "measured": cpu,
            "oracle_stop": cpu * share(times, grains, times[k]),
            "oracle_stop_n1_n2": cpu * float(np.trapezoid((n1 + n2)[: k + 1], times[: k + 1]) / full),
            "dense_phase": cpu * share(times, grains, DENSE_PHASE),
            "settled_at": float(times[k]), "stopped_at": float(times[-1]),
        })
    keys = ("measured", "oracle_stop", "oracle_stop_n1_n2", "dense_phase")
    core_hours = {key: RUNS_PER_SET * sum(np.mean([run[key] for run in runs]) for runs in per_set.values()) / 3600
                  for key in keys}
    runs = [run for runs in per_set.values() for run in runs]
    return {"sets": len(per_set), "runs": len(runs), "core_hours_450": core_hours,
            "mean_settled_at_us": 1e6 * float(np.mean([r["settled_at"] for r in runs])),
            "mean_stopped_at_us": 1e6 * float(np.mean([r["stopped_at"] for r in runs]))}


def replay(record: dict, **rule) -> int:
    """Check index at which a stop rule would have ended the record's run (its last check if never)."""
    times, n1, n2, _, _ = outcome(record)
    energy = {}
    if rule.get("internal_energy_limit") is not None:
        thermo = record["thermo"]
        energy = {f"e_int{k}": np.interp(times, thermo["Time"], thermo[f"e_int{k}"]) for k in (1, 2)}
        energy["e_break"] = SILICA.with_factor(record["spec"]["numerics"]["youngs_modulus_factor"]).e_break
    k = stop_index(times, n1, n2, 2 * record["spec"]["n_grains"], outcome_tolerance=OUTCOME_TOLERANCE,
                   min_time=STOP.min_time, **rule, **energy)
    return len(times) - 1 if k is None else k


def rule_table(records: list[dict], rules: list[dict]) -> list[dict]:
    """Each rule's cost (share of the records' core-seconds) and |dN_s|, |dX| at its stop against the end."""
    rows = []
    total = sum(core_seconds_of(r["timing"]) for r in records)
    for rule in rules:
        cost, d_ns, d_x = 0.0, [], []
        for record in records:
            times, _, _, ns, x = outcome(record)
            k = replay(record, **rule)
            cost += core_seconds_of(record["timing"]) * share(times, integrated_grains(record, times), times[k])
            d_ns.append(abs(ns[k] - ns[-1]))
            d_x.append(abs(x[k] - x[-1]))
        rows.append({**rule, "cost_share": cost / total, "mean_abs_dNs": float(np.mean(d_ns)),
                     "max_abs_dNs": float(np.max(d_ns)), "mean_abs_dX": float(np.mean(d_x)),
                     "max_abs_dX": float(np.max(d_x)),
                     "runs_off_by_more_than_0.02": int(np.sum((np.array(d_ns) > 0.02) | (np.array(d_x) > 0.02)))})
    return rows


def load(folder: Path, *, full_duration: bool = False) -> list[dict]:
    records = [read_record(path) for path in sorted(folder.glob("**/runs/*.json.gz"))]
    if full_duration:  # runs of the paper's protocol: no early stop, the whole 60 us
        records = [r for r in records if not r["spec"]["numerics"]["early_stop"]["enabled"]
                   and r["timing"]["simulated_time"] >= r["spec"]["numerics"]["duration"] * (1 - 1e-9)]
    return records


BOUND_NAMES = {
    "measured": "as run (measured)",
    "oracle_stop": "perfect stop: at the first check after which N_s and X stay within 0.01 of their final values",
    "oracle_stop_n1_n2": "perfect stop, and only N1 + N2 integrated from the start",
    "dense_phase": "the first 10 us as run today",
}


def rule_rows(rows: list[dict], keys: tuple[str, ...]) -> list[str]:
    lines = []
    for row in rows:
        rule = [f"{row['internal_energy_limit']:g}" if k == "internal_energy_limit" else f"{row[k] * 1e6:g}" for k in keys]
        lines.append("| " + " | ".join(rule) + f" | {row['cost_share']:.2f} | {row['mean_abs_dNs']:.3f} | "
                     f"{row['max_abs_dNs']:.3f} | {row['mean_abs_dX']:.3f} | {row['max_abs_dX']:.3f} | "
                     f"{row['runs_off_by_more_than_0.02']} |")
    return lines


def markdown(result: dict) -> str:
    hours = result["core_hours_450"]
    lines = ["# What stopping earlier and integrating fewer grains can still gain (benchmarks/cost_bounds.py)", "",
             f"From the {result['runs']} runs of {result['sets']} sets in `{result['records']}` (the default protocol: "
             "100 ps steps, early stop, departed fragments removed), extrapolated to the 450 runs of the paper's design "
             "(each set's mean times 10 orientations), at the engine speed per grain-step those runs had (engine CPU "
             "time, two runs at a time on this machine's 2 cores). A run's cost over part of its time is its "
             "core-seconds times the share of its particle-time (grains integrated x time) in that part.", "",
             "| | core-hours for the 450 runs | below measured |", "|---|---|---|"]
    lines += [f"| {BOUND_NAMES[key]} | {value:.2f} | {hours['measured'] / value:.2f}x |" for key, value in hours.items()]
    lines += ["", f"The outcome settles at {result['mean_settled_at_us']:.1f} us on average; the runs stopped at "
              f"{result['mean_stopped_at_us']:.1f} us. A grain-step of N1 or N2 (dense, many contacts) costs at least "
              "a run's average, so the second bound is a lower bound for any stop rule with any removal at today's "
              "cost per grain-step and timestep.", "",
              "Stop rules replayed on the same runs (`analysis.settle.stop_index`, the deck's rule; the first row is the "
              "protocol's), against each run's end. A rule that would stop later than the protocol cannot be replayed "
              "on these runs and shows the protocol's own stop (cost 1, no change).", "",
              "| E_int limit [E_break per grain] | settle time [us] | cost share | mean abs dN_s | max | mean abs dX | "
              "max | runs off > 0.02 |", "|---|---|---|---|---|---|---|---|"]
    lines += rule_rows(result["energy_rules"], ("internal_energy_limit", "settle_time"))
    lines += ["", f"Outcome-only rules (no energy condition) on the {result['full_runs']} runs of the paper's full 60 us "
              "in `benchmarks/results/reference_runs/`, against 60 us (cost share of those runs' particle-time):", "",
              "| settle time [us] | cost share | mean abs dN_s | max | mean abs dX | max | runs off > 0.02 |",
              "|---|---|---|---|---|---|---|"]
    lines += rule_rows(result["outcome_only_rules"], ("settle_time",))
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--records", type=Path, default=ROOT / "results" / "paper")
    parser.add_argument("--full-runs", type=Path, default=ROOT / "benchmarks" / "results" / "reference_runs")
    parser.add_argument("--output", type=Path, default=ROOT / "benchmarks" / "results" / "cost_bounds.json")
    args = parser.parse_args()

    records = load(args.records)
    result = {"records": str(args.records.resolve().relative_to(ROOT)), **bounds(records)}
    hours = result["core_hours_450"]
    print(f"{result['runs']} runs of {result['sets']} sets; core-hours for the 450 runs at today's engine speed:")
    for key, value in hours.items():
        print(f"  {key:18s} {value:6.2f}   ({hours['measured'] / value:4.2f}x below measured)")
    print(f"outcome settled at {result['mean_settled_at_us']:.1f} us on average; runs stopped at "
          f"{result['mean_stopped_at_us']:.1f} us")

    energy_rules = [{"internal_energy_limit": limit, "settle_time": settle}
                    for limit in (2.0, 4.0, 8.0) for settle in (1e-6, 2e-6)]
    result["energy_rules"] = rule_table(records, energy_rules)
    full_runs = load(args.full_runs, full_duration=True)
    result["full_runs"] = len(full_runs)
    result["outcome_only_rules"] = rule_table(full_runs, [{"settle_time": s} for s in (1e-6, 2e-6, 3e-6, 5e-6, 8e-6)])
    for title, rows in (("stop rules on the records (against their end)", result["energy_rules"]),
                        (f"outcome-only rules on {len(full_runs)} runs of the full 60 us (against 60 us)",
                         result["outcome_only_rules"])):
        print(title)
        for row in rows:
            rule = ", ".join(f"{k} {row[k]:g}" for k in ("internal_energy_limit", "settle_time") if k in row)
            print(f"  {rule:45s} cost {row['cost_share']:.2f}  |dNs| mean {row['mean_abs_dNs']:.3f} max "
                  f"{row['max_abs_dNs']:.3f}  |dX| mean {row['mean_abs_dX']:.3f} max {row['max_abs_dX']:.3f}  "
                  f"off > 0.02: {row['runs_off_by_more_than_0.02']}")
    args.output.write_text(json.dumps(result, indent=1) + "\n")
    args.output.with_suffix(".md").write_text(markdown(result))
    print(f"wrote {args.output} and {args.output.with_suffix('.md')}")


if __name__ == "__main__":
    main()
