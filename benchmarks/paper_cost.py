"""The cost of the paper's whole study (450 runs) on this machine, and the accuracy the default protocol pays for it.

    nice python benchmarks/paper_cost.py [--sets all|3..9] [--orientations 1] [--scale 1] [--workers W]
                                         [--paper-timestep 50e-12] [--store DIR] [--paper-store DIR]
                                         [--paper-records DIR] [--output PATH]

Runs one orientation (seed 0) of each of the 45 (N, v, A) sets of campaigns/paper.yaml under the default
protocol (DEFAULT_PROTOCOL: the campaigns' numerics, with early stop), and the stratified subset
STRATIFIED (9 sets: every size with every damping once, every velocity at least once) also under the
paper's protocol (60 us of --paper-timestep steps, no early stop), with orientations 0 .. --orientations - 1
under both. Writes benchmarks/results/paper_cost.json:

- core_hours_450: the measured core-hours of the default protocol's runs, per size the mean of its runs
  times the study's 150 runs of that size (5 velocities x 3 dampings x 10 orientations);
- paper_protocol_core_hours_450: the same for the paper protocol's runs; speedup: their ratio;
- sets: per stratified set n_grains, velocity, damping_ratio, dNs and dX (default minus paper protocol,
  final N_s and X, mean over its orientations), core_seconds and paper_core_seconds (mean per run);
- mean and max of |dNs| and |dX| over the sets, the largest |energy closure error| of all runs.

`--paper-store DIR` takes the paper protocol's runs from another store where they are finished (matched by
N, v, A, orientation and numerics, whatever code version ran them; the JSON names their engine versions), so
that a change of code that leaves the physics alone (tests/test_force_regression.py) does not cost their hours
again; `--paper-records DIR` takes them from run records the same way (benchmarks/results/reference_runs
holds the nine compared sets' seed 0 under the paper protocol). The early stop only ends a run's loop, so a default run is the paper run up to its stop: `replay_exact`
says per set whether the default run's N1, N2 at its stop equal the paper run's at the same step.

A run's core-seconds are its engine's CPU time, all ranks (timing.json's engine_cpu_time; runs from before it
was recorded: wall time times ranks), which cores shared with other work do not inflate; writing run.h5 and
the aggregates, built once per size, are not counted. `--sets K` runs only the first K stratified sets
(under both protocols) and `--scale F` multiplies N (at least 12 grains) and every protocol time by F:
`--sets 3 --scale 0.01` is a smoke test of seconds. The full benchmark takes hours: pass --store to
keep its runs, and a rerun carries on where it stopped.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import tempfile
from pathlib import Path
from statistics import fmean

import numpy as np
import yaml

from dustcampaign.engine.launch import engine_version
from dustcampaign.report.results import campaign_table
from dustcampaign.store.store import Store
from dustcampaign.workflow.campaign import run_program_sweep
from dustcampaign.workflow.cost import core_seconds_of
from dustcampaign.workflow.runner import TIMING_FILE
from dustcampaign.workflow.sweep import Numerics, numerics_of_stored

RESULTS = Path(__file__).resolve().parent / "results"
SIZES = (1250, 2500, 3750)
VELOCITIES = (10.0, 15.0, 20.0, 25.0, 30.0)
DAMPINGS = (0.5, 0.75, 1.0)
ORIENTATIONS_450 = 10  # the study's orientations per set
# (N, v, A/A_orig): each size with each damping once, each velocity at least once (10 m/s with A_orig,
# where re-assembly decides N_s, among them); ordered so that the first three cover the three sizes
STRATIFIED = [
    (1250, 10.0, 1.0), (2500, 15.0, 0.75), (3750, 20.0, 1.0),
    (1250, 20.0, 0.5), (2500, 25.0, 1.0), (3750, 30.0, 0.5),
    (1250, 30.0, 0.75), (2500, 10.0, 0.5), (3750, 15.0, 0.75),
]
# the early stop of the default protocol (dustcampaign.analysis.settle), as chosen in benchmarks/early_stop.py
EARLY_STOP = {"settle_time": 1e-6, "check_interval": 0.25e-6, "outcome_tolerance": 0.01, "min_time": 3e-6,
              "internal_energy_limit": 2.0}
# the protocols as sweep `numerics`; the levers of the study's cost (early stop, grains that leave the
# integration, ...) change DEFAULT_PROTOCOL
DEFAULT_PROTOCOL = {"timestep": 100e-12, "duration": 60e-6, "thermo_interval": 10e-9, "dump_interval": 0.25e-6,
                    "remove_departed": True, "early_stop": {"enabled": True, **EARLY_STOP}}
# frames at the checks' interval, so that benchmarks/early_stop.py can replay any rule on these runs
# and the default's check interval: a run proceeds in chunks of it, and each chunk's start rebuilds the
# neighbour lists, which orders the force sums; with the same chunks a default run is its paper run, bit for bit,
# up to its stop
PAPER_PROTOCOL = {"timestep": 50e-12, "duration": 60e-6, "thermo_interval": 10e-9, "dump_interval": 0.25e-6,
                  "remove_departed": False, "early_stop": {"enabled": False, "check_interval": EARLY_STOP["check_interval"]}}
SCALED_TIMES = ("duration", "dump_interval", "settle_time", "check_interval", "min_time")


def scaled(numerics: dict, factor: float) -> dict:
    """`numerics` with every time of SCALED_TIMES multiplied by `factor` (early stop's included)."""
    out = {key: value * factor if key in SCALED_TIMES else value for key, value in numerics.items()}
    out["early_stop"] = {key: value * factor if key in SCALED_TIMES else value
                         for key, value in numerics["early_stop"].items()}
    return out


def sweeps(prefix: str, sets: list[tuple[int, float, float]], seeds: list[int]) -> list[tuple[str, dict]]:
    """(name, sweep) of the sweeps that run the (N, v, A) `sets` with the orientations `seeds`: one sweep if
    the sets are the whole design (axes may not repeat a value), else one per size with v and A zipped
    (the stratified sets of one size have distinct v and A)."""
    sizes = sorted({n for n, _, _ in sets})
    if len(sets) == len(sizes) * len(VELOCITIES) * len(DAMPINGS):
        return [(prefix, {"axes": {"n_grains": sizes, "velocity": list(VELOCITIES), "damping_ratio": list(DAMPINGS),
                                   "repeats": seeds}})]
    out = []
    for n in sizes:
        pairs = [(v, a) for m, v, a in sets if m == n]
        axes = {"n_grains": [n], "velocity": [v for v, _ in pairs], "damping_ratio": [a for _, a in pairs],
                "repeats": seeds}
        out.append((f"{prefix}_N{n}", {"axes": axes, "zip": [["velocity", "damping_ratio"]]}))
    return out


def run_sweeps(store: Store, prefix: str, sets, seeds, numerics: dict, workers: int | None) -> list[dict]:
    """Run `sets` x `seeds` under `numerics`; one row per run: its set and seed, final N_s and X, energy
    closure error and core-seconds."""
    rows = []
    for name, sweep in sweeps(prefix, sets, seeds):
        text = yaml.safe_dump({"name": name, "material": "silica", **sweep, "numerics": numerics}, sort_keys=False)
        run_ids, status = run_program_sweep(store.root, name, text, workers)
        if status["done"] != status["total"]:
            raise SystemExit(f"{name}: only {status['done']} of {status['total']} runs done; the first failure: "
                             f"{status['first_failure']}")
        rows += table_rows(store, run_ids)
    return rows


def table_rows(store: Store, run_ids: list[str]) -> list[dict]:
    """One row per run: its set and seed, final N_s, X, N1, N2 and time, energy closure error, core-seconds."""
    rows = []
    for row in campaign_table(store, run_ids).itertuples():
        timing = json.loads((store.run_dir(row.run_id) / TIMING_FILE).read_text())
        rows.append({"set": (int(row.n_grains), float(row.velocity), float(row.damping_ratio)),
                     "seed": int(row.orientation_seed), "Ns": float(row.final_Ns), "X": float(row.final_X),
                     "N1": int(row.N1), "N2": int(row.N2), "final_time": float(row.final_time_s),
                     "closure": float(row.closure_error), "core_seconds": core_seconds_of(timing),
                     "run_dir": str(store.run_dir(row.run_id)),
                     "engine": json.loads((store.run_dir(row.run_id) / "spec.json").read_text()).get("versions", {})
                     .get("engine")})
    return rows


def same_numerics(numerics: dict, wanted: dict) -> bool:
    """Whether a run's `numerics` (as its spec holds them: keys added since take their defaults) are `wanted`
    (Numerics.model_dump()), the early stop aside."""
    full = Numerics(**{k: v for k, v in numerics_of_stored(numerics).items() if k != "early_stop"}).model_dump()
    return all(full.get(k) == v for k, v in wanted.items() if k != "early_stop")


def wanted_run(spec: dict, sets, seeds, wanted: dict) -> tuple | None:
    """((N, v, A), seed) of a run's `spec` if it is one of `sets` x `seeds` under the numerics `wanted`
    (Numerics.model_dump()) with the early stop off, whichever code version ran it; else None."""
    key = ((spec["n_grains"], spec["velocity"], spec["damping_ratio"]), spec["orientation_seed"])
    num = spec["numerics"]
    if key[0] in sets and key[1] in seeds and same_numerics(num, wanted) and not num["early_stop"]["enabled"]:
        return key
    return None


def finished_elsewhere(store: Store, sets, seeds, numerics: dict) -> list[dict]:
    """Rows of the finished runs in `store` of `sets` x `seeds` under `numerics` (`wanted_run`); the first match
    of each."""
    wanted = Numerics(**numerics).model_dump()
    found = {}
    for run_id in store.done_runs():
        spec = json.loads((store.run_dir(run_id) / "spec.json").read_text())["spec"]
        key = wanted_run(spec, sets, seeds, wanted)
        if key is not None and key not in found:
            found[key] = run_id
    return table_rows(store, list(found.values()))


def recorded_elsewhere(records_dir: Path, sets, seeds, numerics: dict) -> list[dict]:
    """Rows of the run records (store/records.py) under `records_dir` of `sets` x `seeds` under `numerics`,
    matched as in `finished_elsewhere`; the first match of each. The record's N1(t), N2(t) stand in for the
    run's frames in `replay_exact`."""
    from dustcampaign.store.records import read_record

    wanted = Numerics(**numerics).model_dump()
    found = {}
    for path in sorted(records_dir.glob("**/runs/*.json.gz")):
        record = read_record(path)
        summary = record["summary"]
        key = wanted_run(record["spec"], sets, seeds, wanted)
        if key is not None and key not in found:
            found[key] = {"set": key[0], "seed": key[1], "Ns": float(summary["final_Ns"]),
                          "X": float(summary["final_X"]), "N1": int(summary["N1"]), "N2": int(summary["N2"]),
                          "final_time": float(summary["final_time"]), "closure": float(summary["closure_error"]),
                          "core_seconds": core_seconds_of(record["timing"]), "run_dir": None,
                          "series": {k: record["series"][k] for k in ("time", "N1", "N2")},
                          "engine": record["versions"].get("engine"), "record": str(path)}
    return list(found.values())


def replay_exact(default_row: dict, paper_row: dict) -> bool:
    """Whether the default run's N1, N2 at its stop equal the paper run's at the same time (its frame there,
    or its record's series)."""
    from dustcampaign.analysis.fragments import fragment_labels, fragment_summary
    from dustcampaign.io.runfile import RunFile

    if paper_row.get("series") is not None:
        series = paper_row["series"]
        times = np.asarray(series["time"])
        i = int(np.argmin(np.abs(times - default_row["final_time"])))
        if abs(times[i] - default_row["final_time"]) > 1e-12:
            return False
        return (int(series["N1"][i]), int(series["N2"][i])) == (default_row["N1"], default_row["N2"])
    with RunFile(Path(paper_row["run_dir"]) / "run.h5") as rf:
        times = rf.times
        i = int(np.argmin(np.abs(times - default_row["final_time"])))
        if abs(times[i] - default_row["final_time"]) > 0.5 * rf.dt:
            return False
        frame = rf.frame(i, extra=[])
        radius = json.loads(rf.h5.attrs["spec"])["material"]["grain_radius"]
        got = fragment_summary(fragment_labels(frame.positions[frame.present], radius))
    return (got["N1"], got["N2"]) == (default_row["N1"], default_row["N2"])


def core_hours_450(rows: list[dict], sizes: list[int]) -> float:
    """Per size the mean core-seconds of its runs times the study's runs of that size, in core-hours."""
    runs_per_size = len(VELOCITIES) * len(DAMPINGS) * ORIENTATIONS_450
    return sum(fmean(r["core_seconds"] for r in rows if r["set"][0] == n) * runs_per_size for n in sizes) / 3600.0


def replays(default_numerics: dict, paper_numerics: dict) -> bool:
    """Whether a default run is its paper run up to its stop, bit for bit: the same timestep, nothing removed
    (deleting grains reorders the force sums), the same chunks."""
    return (default_numerics["timestep"] == paper_numerics["timestep"] and not default_numerics.get("remove_departed")
            and default_numerics["early_stop"]["check_interval"] == paper_numerics["early_stop"]["check_interval"])


def compare(default: list[dict], paper: list[dict], sets, exact: bool) -> list[dict]:
    """Per compared set: default minus paper protocol of N_s and X, paired by orientation, and the cost per run;
    `replay_exact` (None unless `exact`, see `replays`)."""
    out = []
    for key in sets:
        paired = {r["seed"]: r for r in paper if r["set"] == key}
        mine = [r for r in default if r["set"] == key and r["seed"] in paired]
        out.append({"n_grains": key[0], "velocity": key[1], "damping_ratio": key[2], "orientations": len(mine),
                    "stop_time": fmean(r["final_time"] for r in mine),
                    "replay_exact": all(replay_exact(r, paired[r["seed"]]) for r in mine) if exact else None,
                    "dNs": fmean(r["Ns"] - paired[r["seed"]]["Ns"] for r in mine),
                    "dX": fmean(r["X"] - paired[r["seed"]]["X"] for r in mine),
                    "core_seconds": fmean(r["core_seconds"] for r in mine),
                    "paper_core_seconds": fmean(r["core_seconds"] for r in paired.values())})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sets", default="all", help="'all' (the 45 sets, 9 compared) or 3..9: only the first K "
                    "stratified sets, under both protocols")
    ap.add_argument("--orientations", type=int, default=1, help="orientations of each compared set")
    ap.add_argument("--scale", type=float, default=1.0, help="factor on N and on every protocol time")
    ap.add_argument("--paper-timestep", type=float, default=PAPER_PROTOCOL["timestep"],
                    help="the paper protocol's (converged) timestep [s]")
    ap.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    ap.add_argument("--store", default=None, help="store directory to keep and reuse (default: temporary)")
    ap.add_argument("--paper-store", default=None, help="a store whose finished paper-protocol runs are used "
                    "instead of running them again")
    ap.add_argument("--paper-records", default=None, help="a folder of run records (RECORDS/<campaign>/runs/, "
                    "e.g. benchmarks/results/reference_runs) whose paper-protocol runs are used instead of running "
                    "them again")
    ap.add_argument("--output", default=str(RESULTS / "paper_cost.json"))
    args = ap.parse_args()
    if args.sets != "all" and not (args.sets.isdigit() and 3 <= int(args.sets) <= len(STRATIFIED)):
        ap.error(f"--sets must be 'all' or a number from 3 to {len(STRATIFIED)}, got {args.sets!r}")
    if not 0 < args.scale <= 1 or args.orientations < 1:
        ap.error("--scale must lie in (0, 1] and --orientations be >= 1")

    def size(n: int) -> int:
        return max(12, round(n * args.scale))

    compared = [(size(n), v, a) for n, v, a in STRATIFIED[:len(STRATIFIED) if args.sets == "all" else int(args.sets)]]
    everything = [(size(n), v, a) for n in SIZES for v in VELOCITIES for a in DAMPINGS]
    default_sets = everything if args.sets == "all" else compared
    seeds = list(range(args.orientations))
    default_numerics = scaled(DEFAULT_PROTOCOL, args.scale)
    paper_numerics = scaled({**PAPER_PROTOCOL, "timestep": args.paper_timestep}, args.scale)

    with tempfile.TemporaryDirectory(prefix="paper-cost-") as tmp:
        root = Path(tmp)
        store = Store(args.store or root / "store")
        # seed 0 of every set, and the compared sets' further orientations
        default = run_sweeps(store, "paper_cost_default", default_sets, [0], default_numerics, args.workers)
        if len(seeds) > 1:
            default += run_sweeps(store, "paper_cost_default_more", compared, seeds[1:], default_numerics,
                                  args.workers)
        paper = finished_elsewhere(Store(args.paper_store), compared, seeds, paper_numerics) if args.paper_store else []
        if args.paper_records:
            have = {(r["set"], r["seed"]) for r in paper}
            paper += [r for r in recorded_elsewhere(Path(args.paper_records), compared, seeds, paper_numerics)
                      if (r["set"], r["seed"]) not in have]
        missing = [key for key in compared if any((key, seed) not in {(r["set"], r["seed"]) for r in paper}
                                                   for seed in seeds)]
        if missing:
            paper += run_sweeps(store, "paper_cost_paper", missing, seeds, paper_numerics, args.workers)
        # while the runs' files exist (a temporary store's too)
        sets = compare(default, paper, compared, replays(default_numerics, paper_numerics))

    sizes = sorted({n for n, _, _ in default_sets})
    default_hours, paper_hours = core_hours_450(default, sizes), core_hours_450(paper, sizes)
    d_ns = np.abs([s["dNs"] for s in sets])
    d_x = np.abs([s["dX"] for s in sets])
    result = {
        "machine": {"host": socket.gethostname(), "cores": os.cpu_count()},
        "engine": engine_version(),
        "scale": args.scale,
        "protocols": {"default": default_numerics, "paper": paper_numerics},
        "runs": {"default": len(default), "paper": len(paper)},
        "paper_protocol_engines": sorted({str(r["engine"]) for r in paper}),
        "core_hours_450": default_hours,
        "paper_protocol_core_hours_450": paper_hours,
        "speedup": paper_hours / default_hours,
        "mean_abs_dNs": float(d_ns.mean()), "max_abs_dNs": float(d_ns.max()),
        "mean_abs_dX": float(d_x.mean()), "max_abs_dX": float(d_x.max()),
        "max_abs_closure_error": float(max(abs(r["closure"]) for r in default + paper)),
        "sets": sets,
    }
    for row in default + paper:
        row.pop("run_dir", None)
        row.pop("series", None)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=1))
    print(f"{len(default)} runs of the default protocol, {len(paper)} of the paper's, on {result['machine']['host']}")
    print(f"450 runs: {default_hours:.2f} core-hours (default protocol), {paper_hours:.2f} (paper protocol), "
          f"speed-up {result['speedup']:.2f}")
    print(f"|dN_s| mean {result['mean_abs_dNs']:.3f} max {result['max_abs_dNs']:.3f}; |dX| mean "
          f"{result['mean_abs_dX']:.3f} max {result['max_abs_dX']:.3f} over {len(sets)} sets; largest |closure| "
          f"{result['max_abs_closure_error']:.1e}")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
