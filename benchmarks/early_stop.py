"""What the early stop gains and costs, replayed on runs that ran the paper's full protocol (60 us).

    python benchmarks/early_stop.py STORE [STORE ...] [--rules default|grid] [--output PATH]

Every finished run in the STOREs without early stop whose frames are at most `check_interval` apart is
replayed: its N1, N2 at each check (the analysis of its frames, the same contact criterion as the
deck's compute dust/fragments) go through dustcampaign.analysis.settle.stop_index for each rule. A run that
had stopped there would have been identical up to that step (the stop only ends the loop), so the
replay is exact, and paired by orientation by construction. Per rule it prints the stop time, the
fraction of the run's engine time spent before it (from the log's chunk times), and N_s, X at the
stop minus their values at the end of the full run; E_diss(2 us) is unchanged by any rule whose
min_time is >= 2 us. Writes the table to --output as JSON.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from statistics import fmean

import numpy as np

from dustcampaign.analysis.fragments import fragment_labels, fragment_summary
from dustcampaign.analysis.settle import internal_energy, stop_index
from dustcampaign.io.runfile import RunFile
from dustcampaign.model.materials import material_from_dict
from dustcampaign.store.store import Store

# the default protocol's rule (campaigns' numerics, benchmarks/paper_cost.py DEFAULT_PROTOCOL) and variants
DEFAULT_RULE = {"outcome_tolerance": 0.01, "settle_time": 1e-6, "min_time": 3e-6, "internal_energy_limit": 2.0}
GRID = [{"outcome_tolerance": tol, "settle_time": window, "min_time": 3e-6, "internal_energy_limit": limit}
        for limit in (None, 4.0, 2.0, 1.0) for tol in (0.005, 0.01, 0.02) for window in (1e-6, 2e-6, 3e-6)]
CHECK_INTERVAL = 0.25e-6


def outcome_series(run_dir: Path) -> dict:
    """Times, N1, N2 and the internal energies E_int of the two largest fragments of every frame of a run, its
    2N and E_break, and its cumulative engine time per chunk."""
    with RunFile(run_dir / "run.h5") as rf:
        spec = rf.spec
        material = material_from_dict(spec["material"])
        radius = material.grain_radius
        times, n1, n2, e1, e2 = [], [], [], [], []
        for i in range(rf.n_frames):
            frame = rf.frame(i, extra=[])
            ok = frame.present
            labels = fragment_labels(frame.positions[ok], radius)
            summary = fragment_summary(labels)
            energy = internal_energy(labels, frame.positions[ok], frame.velocities[ok], frame.omegas[ok], radius,
                                     material.grain_mass)
            times.append(frame.time)
            n1.append(summary["N1"])
            n2.append(summary["N2"])
            e1.append(energy[0])
            e2.append(energy[1] if len(energy) > 1 else 0.0)
        n_total = int(rf.frame(0, extra=[]).present.sum())
    # chunk k of the deck's loop ends at step (k + 1) x check_every; its "Loop time" is its engine time
    log = (run_dir / "log.liggghts").read_text(errors="replace")
    chunks = [float(x) for x in re.findall(r"^Loop time of (\S+) on", log, flags=re.M)][1:]  # [0] is run 0
    return {"spec": spec, "times": np.array(times), "n1": np.array(n1), "n2": np.array(n2), "e_int1": np.array(e1),
            "e_int2": np.array(e2), "e_break": material.e_break, "n_total": n_total, "chunk_seconds": np.array(chunks)}


def replay(series: dict, rule: dict) -> dict:
    """The rule on one run: stop time, engine-time fraction before it, and the outcome errors."""
    t, n1, n2, total = series["times"], series["n1"], series["n2"], series["n_total"]
    k = stop_index(t, n1, n2, total, e_int1=series["e_int1"], e_int2=series["e_int2"], e_break=series["e_break"],
                   **rule)
    k = len(t) - 1 if k is None else k
    ns = 1.0 - (n1 + n2) / total
    x = (n1 - n2) / total
    chunks = np.cumsum(series["chunk_seconds"])
    frames_per_chunk = max(1, round((len(t) - 1) / max(1, len(chunks))))
    spent = chunks[min(len(chunks), k // frames_per_chunk) - 1] if k > 0 else 0.0
    return {"stop_time": float(t[k]), "cost_fraction": float(spent / chunks[-1]),
            "dNs": float(ns[k] - ns[-1]), "dX": float(x[k] - x[-1]), "Ns_final": float(ns[-1]),
            "X_final": float(x[-1])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stores", nargs="+")
    ap.add_argument("--rules", choices=["default", "grid"], default="grid")
    ap.add_argument("--output", default=None)
    args = ap.parse_args()
    runs = []
    for store in map(Store, args.stores):
        for run_id in store.done_runs():
            spec = json.loads((store.run_dir(run_id) / "spec.json").read_text())["spec"]
            num = spec["numerics"]
            if num["early_stop"]["enabled"] or num["dump_interval"] > CHECK_INTERVAL * (1 + 1e-9):
                continue
            runs.append((run_id, outcome_series(store.run_dir(run_id))))
    if not runs:
        raise SystemExit(f"{', '.join(args.stores)}: no finished run without early stop and with frames every "
                         f"{CHECK_INTERVAL:g} s or closer")
    rules = [DEFAULT_RULE] if args.rules == "default" else GRID
    table = []
    for rule in rules:
        rows = []
        for run_id, series in runs:
            s = series["spec"]
            rows.append({"run_id": run_id, "n_grains": s["n_grains"], "velocity": s["velocity"],
                         "damping_ratio": s["damping_ratio"], "seed": s["orientation_seed"],
                         **replay(series, rule)})
        speedup = sum(1.0 for _ in rows) / sum(r["cost_fraction"] for r in rows)
        entry = {"rule": rule, "speedup": speedup,
                 "mean_abs_dNs": fmean(abs(r["dNs"]) for r in rows), "max_abs_dNs": max(abs(r["dNs"]) for r in rows),
                 "mean_abs_dX": fmean(abs(r["dX"]) for r in rows), "max_abs_dX": max(abs(r["dX"]) for r in rows),
                 "runs": rows}
        table.append(entry)
        limit = rule["internal_energy_limit"]
        print(f"E_int < {'-' if limit is None else f'{limit:g}':>3} E_break/grain, tol {rule['outcome_tolerance']:<5g} "
              f"window {rule['settle_time'] * 1e6:3.1f} us: speed-up {speedup:5.2f}  |dNs| mean {entry['mean_abs_dNs']:.4f} max {entry['max_abs_dNs']:.4f}  "
              f"|dX| mean {entry['mean_abs_dX']:.4f} max {entry['max_abs_dX']:.4f}  ({len(rows)} runs)")
    if args.rules == "default" or len(rules) == 1:
        for r in table[0]["runs"]:
            print(f"  N={r['n_grains']:5d} v={r['velocity']:4.0f} A={r['damping_ratio']:4.2f} seed {r['seed']}: stop "
                  f"{r['stop_time'] * 1e6:5.2f} us, {r['cost_fraction']:.1%} of the engine time, dNs {r['dNs']:+.4f} "
                  f"dX {r['dX']:+.4f} (final Ns {r['Ns_final']:.3f})")
    if args.output:
        Path(args.output).write_text(json.dumps(table, indent=1))


if __name__ == "__main__":
    main()
