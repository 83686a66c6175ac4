"""One lever's speed against its error, from the run records of two protocols, paired by orientation.

    python benchmarks/paired_records.py BASE_RECORDS LEVER_RECORDS [--label NAME] [--output PATH]

BASE_RECORDS and LEVER_RECORDS are folders of run records (RECORDS/<campaign>/runs/*.json.gz, as
`campaign export` writes them, searched recursively): the same collisions under two protocols that differ
in one lever (e.g. the early-stop protocol without and with `remove_departed`). Runs are paired by
(N, v, A/A_orig, orientation); for every pair the script takes

- the engine's core-seconds of each (timing.json's engine_cpu_time, else wall time times ranks);
- the differences, lever minus base, of the final N_s and X, and the relative difference of the
  dissipated energy at the Table 1 time (2 us), which is deterministic before the collision turns chaotic;
- the energy closure error of the lever's run.

Collisions are chaotic: any change that reorders the force sums (deleting grains does) gives each
orientation its own outcome, so a single pair's dN_s is read against the chaos floor, and a lever's bias
against the mean of dN_s over pairs with its standard error. It prints per pair and in total, and writes
a JSON with the pairs and the summary (`--output`, default benchmarks/results/paired_<label>.json).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from dustcampaign.store.records import read_record
from dustcampaign.workflow.cost import core_seconds_of

RESULTS = Path(__file__).resolve().parent / "results"


def load(records_dir: Path) -> dict[tuple, dict]:
    """(N, v, A, seed) -> the first record of that collision under `records_dir`."""
    out: dict[tuple, dict] = {}
    for path in sorted(records_dir.glob("**/runs/*.json.gz")):
        record = read_record(path)
        spec = record["spec"]
        key = (spec["n_grains"], spec["velocity"], spec["damping_ratio"], spec["orientation_seed"])
        out.setdefault(key, record)
    return out


def pair_row(key: tuple, base: dict, lever: dict) -> dict:
    b, m = base["summary"], lever["summary"]
    return {"n_grains": key[0], "velocity": key[1], "damping_ratio": key[2], "seed": key[3],
            "base_core_seconds": core_seconds_of(base["timing"]), "core_seconds": core_seconds_of(lever["timing"]),
            "base_final_time": b["final_time"], "final_time": m["final_time"],
            "dNs": m["final_Ns"] - b["final_Ns"], "dX": m["final_X"] - b["final_X"],
            "dE_diss_rel": (m["table1"]["E_diss"] - b["table1"]["E_diss"]) / b["table1"]["E_diss"],
            "closure": m["closure_error_max"]}


def standard_error(values: np.ndarray) -> float:
    return float(values.std(ddof=1) / np.sqrt(len(values))) if len(values) > 1 else 0.0


def summarise(pairs: list[dict]) -> dict:
    d_ns = np.array([p["dNs"] for p in pairs])
    d_x = np.array([p["dX"] for p in pairs])
    d_e = np.abs([p["dE_diss_rel"] for p in pairs])
    return {"pairs": len(pairs),
            "speedup": sum(p["base_core_seconds"] for p in pairs) / sum(p["core_seconds"] for p in pairs),
            "mean_dNs": float(d_ns.mean()), "se_dNs": standard_error(d_ns), "mean_abs_dNs": float(np.abs(d_ns).mean()),
            "max_abs_dNs": float(np.abs(d_ns).max()),
            "mean_dX": float(d_x.mean()), "se_dX": standard_error(d_x), "mean_abs_dX": float(np.abs(d_x).mean()),
            "max_abs_dX": float(np.abs(d_x).max()),
            "mean_abs_dE_diss_rel": float(d_e.mean()), "max_abs_dE_diss_rel": float(d_e.max()),
            "max_abs_closure": float(max(abs(p["closure"]) for p in pairs))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("base", type=Path, help="records of the base protocol")
    ap.add_argument("lever", type=Path, help="records of the protocol with the lever")
    ap.add_argument("--label", default="lever", help="the lever's name, for the output file")
    ap.add_argument("--output", default=None, help="JSON path (default benchmarks/results/paired_<label>.json)")
    args = ap.parse_args()
    base, lever = load(args.base), load(args.lever)
    keys = sorted(set(base) & set(lever))
    if not keys:
        raise SystemExit(f"no collision is in both {args.base} ({len(base)} records) and {args.lever} ({len(lever)})")
    pairs = [pair_row(key, base[key], lever[key]) for key in keys]
    print(f"{'N':>5} {'v':>5} {'A':>5} {'seed':>4} {'base s':>8} {'lever s':>8} {'ratio':>6} {'dN_s':>8} {'dX':>8} "
          f"{'dE_diss':>9} {'closure':>8}")
    for p in pairs:
        print(f"{p['n_grains']:>5} {p['velocity']:>5g} {p['damping_ratio']:>5g} {p['seed']:>4} "
              f"{p['base_core_seconds']:>8.1f} {p['core_seconds']:>8.1f} "
              f"{p['base_core_seconds'] / p['core_seconds']:>6.2f} {p['dNs']:>+8.4f} {p['dX']:>+8.4f} "
              f"{p['dE_diss_rel']:>+9.1e} {p['closure']:>8.1e}")
    summary = summarise(pairs)
    print(f"{summary['pairs']} pairs: speed-up {summary['speedup']:.2f} (total core-seconds); "
          f"dN_s {summary['mean_dNs']:+.4f} +- {summary['se_dNs']:.4f} (max |.| {summary['max_abs_dNs']:.4f}), "
          f"dX {summary['mean_dX']:+.4f} +- {summary['se_dX']:.4f} (max |.| {summary['max_abs_dX']:.4f}), "
          f"|dE_diss(2 us)| mean {summary['mean_abs_dE_diss_rel']:.1e} max {summary['max_abs_dE_diss_rel']:.1e}, "
          f"largest |closure| {summary['max_abs_closure']:.1e}")
    out = Path(args.output) if args.output else RESULTS / f"paired_{args.label}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"base": str(args.base), "lever": str(args.lever), "label": args.label,
                               "summary": summary, "pairs": pairs}, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
