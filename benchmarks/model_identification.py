"""Which reading of the paper's contact model is the paper's? Each candidate against every checkable statement.

    nice python benchmarks/model_identification.py [--candidates static,kinetic,...] [--repeats 4]
        [--section31 static,...] [--section31-repeats 2] [--section31-duration 12e-6] [--store DIR]

The paper (Umstätter & Urbassek 2021) leaves open how its friction laws (Eqs. 9-12, yield values only)
are integrated and where "only half of Young's modulus" (its §2.2) entered. Each candidate below is one
reading, a set of sweep keys; each is run on

- Table 1's collision: N = 1250, v = 20 m/s, A = A_orig and 0.5 A_orig, `--repeats` orientations, run to
  `--table1-duration` (default 6 us): the ten channel energies at 2 us, E_kin, E_rot and E_diss at 2 us
  against the paper's, and Fig. 9's N_s(t): its maximum in 1-3.5 us (paper: "almost 1 at 1.5-2.5 us"),
  and how far it falls afterwards ("particularly pronounced" at A_orig);
- with `--section31`, the collision of §3.1 (N = 3750, v = 10 m/s, A_orig; "around 52 % of the grains
  were ejected from the merged cluster"): N_1/2N over time, at the end, and the last time it is below 0.48;
- with `--section31-fast`, the same at 30 m/s ("only 3.4 % of the grains are retained in the largest
  fragment").

It writes benchmarks/results/model_identification.{json,md}. Bounds (issue "model fidelity"): f_n, f_s,
E_kin within 10 % of the paper's at both dampings, t_r, t_s, t_t within 25 %.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
import yaml

from dustcampaign.report.figures import PAPER_TABLE1
from dustcampaign.store.store import Store
from dustcampaign.store.summaries import run_summary
from dustcampaign.workflow.campaign import run_program_sweep

RESULTS = Path(__file__).resolve().parent / "results"

# each candidate: the sweep `numerics` keys of its reading (README "Model"); "default" is the sweep defaults
Y1_TOTAL = {"youngs_modulus_factor": 1.0, "spring_reset": "total"}
Y1 = {"youngs_modulus_factor": 1.0}
CANDIDATES: dict[str, dict] = {
    "default": {},  # static springs, elastic reset, spring damping A, Y x 0.5 everywhere
    "static-Y1-total-reset": Y1_TOTAL,  # the defaults before the timestep study
    "static-Y1": Y1,
    "static-Y1-tangential-Y0.5": {**Y1, "tangential_youngs_factor": 0.5},
    "static-Y1-no-spring-damping": {**Y1, "spring_damping": 0.0},
    "static-Y1-half-spring-damping": {**Y1, "spring_damping": 0.5},
    "static-total-reset": {"spring_reset": "total"},
    "static-no-spring-damping": {"spring_damping": 0.0},
    "kinetic-Y1": {**Y1, "friction_mode": "kinetic"},
    "kinetic-Y1-reg8": {**Y1, "friction_mode": "kinetic", "kinetic_reg": 8.0},
    "kinetic-Y1-tangential-Y0.5": {**Y1, "friction_mode": "kinetic", "tangential_youngs_factor": 0.5},
    "kinetic": {"friction_mode": "kinetic"},
}
# Table 1 quantities and the bound of each (relative)
TABLE1_BOUNDS = {"W_f_n": 0.10, "W_f_s": 0.10, "W_t_r": 0.25, "W_t_s": 0.25, "W_t_t": 0.25, "E_kin": 0.10,
                 "E_rot": None, "E_diss": None}
OURS_KEY = {"W_f_n": "f_n", "W_f_s": "f_s", "W_t_r": "t_r", "W_t_s": "t_s", "W_t_t": "t_t", "E_kin": "E_kin",
            "E_rot": "E_rot", "E_diss": "E_diss"}
EJECTED_PAPER = 0.52  # §3.1: fraction of grains ejected from the merged cluster (N = 3750, 10 m/s, A_orig)
RETAINED_30_PAPER = 0.034  # §3.1: "At 30 m/s, only 3.4 % of the grains are retained in the largest fragment"


def run_set(store_dir: Path, name: str, candidate: dict, axes: dict, duration: float) -> list[dict]:
    numerics = {"duration": duration, "thermo_interval": 10e-9, "dump_interval": 0.05e-6,
                "early_stop": {"enabled": False}, **candidate}
    sweep = {"name": name, "axes": axes, "numerics": numerics}
    run_ids, _ = run_program_sweep(store_dir, name, yaml.safe_dump(sweep, sort_keys=False))
    store = Store(store_dir)
    out = []
    for run_id in run_ids:
        if store.state(run_id) != "done":
            continue
        spec = json.loads((store.run_dir(run_id) / "spec.json").read_text())["spec"]
        out.append({"spec": spec, "summary": run_summary(store, run_id)})
    return out


def mean_se(values) -> tuple[float, float]:
    a = np.asarray(values, dtype=float)
    return float(a.mean()), float(a.std(ddof=1) / np.sqrt(len(a))) if len(a) > 1 else 0.0


def table1_result(runs: list[dict]) -> dict:
    """Per damping: each Table 1 quantity (ours mean ± se in pJ, paper, ratio) and Fig. 9's N_s(t)."""
    out = {}
    for a, paper in PAPER_TABLE1.items():
        chosen = [r for r in runs if np.isclose(r["spec"]["damping_ratio"], a)]
        if not chosen:
            continue
        quantities = {}
        for q, key in OURS_KEY.items():
            ours, se = mean_se([r["summary"]["table1"][key] * 1e12 for r in chosen])
            ref = paper[f"{q}_pJ"]
            quantities[q] = {"ours_pJ": ours, "se_pJ": se, "paper_pJ": ref, "ratio": ours / ref,
                             "ratio_se": se / abs(ref)}
        peaks, peak_times, finals = [], [], []
        for r in chosen:
            t = np.asarray(r["summary"]["series"]["time"])
            ns = np.asarray(r["summary"]["series"]["Ns"])
            window = (t >= 1e-6) & (t <= 3.5e-6)
            k = int(np.argmax(np.where(window, ns, -1.0)))
            peaks.append(ns[k])
            peak_times.append(t[k])
            finals.append(ns[-1])
        out[str(a)] = {"runs": len(chosen), "table1": quantities,
                       "fig9": {"Ns_max": mean_se(peaks), "t_max_us": mean_se(np.asarray(peak_times) * 1e6),
                                "Ns_end": mean_se(finals), "fall": mean_se(np.asarray(peaks) - np.asarray(finals)),
                                "t_end_us": float(np.asarray(chosen[0]["summary"]["series"]["time"])[-1] * 1e6)}}
    return out


def largest_fragment_series(runs: list[dict], times_us=(1, 2, 3, 4, 6, 8, 10, 12, 16)) -> dict:
    """N_1/2N at the given times [us] (within each run's length), per orientation."""
    out = {}
    for t_us in times_us:
        values = []
        for r in runs:
            s = r["summary"]["series"]
            t = np.asarray(s["time"])
            if t_us * 1e-6 <= t[-1] + 1e-12:
                values.append(float(np.interp(t_us * 1e-6, t, np.asarray(s["N1"]) / (2.0 * r["spec"]["n_grains"]))))
        if values:
            out[f"{t_us:g}"] = values
    return out


def section31_result(runs: list[dict]) -> dict:
    """N_1/2N at the end and the last time it is below 1 - 0.52, per orientation and mean."""
    ends, passes = [], []
    for r in runs:
        s = r["summary"]["series"]
        t = np.asarray(s["time"])
        largest = np.asarray(s["N1"]) / (2.0 * r["spec"]["n_grains"])
        ends.append(float(largest[-1]))
        below = np.nonzero(largest < 1.0 - EJECTED_PAPER)[0]
        passes.append(float(t[below[-1]] * 1e6) if len(below) else float("nan"))
    return {"runs": len(runs), "N1_over_2N_end": mean_se(ends), "per_orientation_end": ends,
            "N1_over_2N_at_us": largest_fragment_series(runs),
            "last_time_below_0.48_us": passes, "t_end_us": float(np.asarray(runs[0]["summary"]["series"]["time"])[-1] * 1e6)
            if runs else None, "paper_N1_over_2N": 1.0 - EJECTED_PAPER}


def score(t1: dict) -> dict:
    """How many of the bounded Table 1 cells meet their bound, and the RMS of log(ours/paper) over all ten
    channel cells plus E_kin at both dampings."""
    met, total, logs = 0, 0, []
    for per_a in t1.values():
        for q, bound in TABLE1_BOUNDS.items():
            ratio = per_a["table1"][q]["ratio"]
            if q.startswith("W_") or q == "E_kin":
                logs.append(np.log(ratio) if ratio > 0 else np.log(1e-3))
            if bound is not None:
                total += 1
                met += abs(ratio - 1.0) <= bound
    return {"bounds_met": met, "bounds_total": total, "rms_log_ratio": float(np.sqrt(np.mean(np.square(logs))))}


def markdown(results: dict) -> str:
    lines = ["## Table 1 (N = 1250, v = 20 m/s, at 2 us): ours / paper, A_orig | 0.5 A_orig", "",
             "| candidate | f_n | f_s | t_r | t_s | t_t | E_kin | E_rot | E_diss | bounds met | rms log |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        t1 = res["table1"]
        cells = []
        for q in OURS_KEY:
            cells.append(" / ".join(f"{t1[a]['table1'][q]['ratio']:.2f}" for a in ("1.0", "0.5") if a in t1))
        sc = res["score"]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {sc['bounds_met']}/{sc['bounds_total']} | "
                     f"{sc['rms_log_ratio']:.3f} |")
    lines += ["", "## Fig. 9 (same runs): N_s maximum in 1-3.5 us, its time, N_s at the end, and the fall",
              "(paper: N_s almost 1 at 1.5-2.5 us, then falls, more at A_orig)", "",
              "| candidate | A | N_s max | t_max [us] | N_s end | fall | end [us] |", "|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        for a, per_a in res["table1"].items():
            f = per_a["fig9"]
            lines.append(f"| {name} | {a} | {f['Ns_max'][0]:.3f} ± {f['Ns_max'][1]:.3f} | {f['t_max_us'][0]:.2f} | "
                         f"{f['Ns_end'][0]:.3f} ± {f['Ns_end'][1]:.3f} | {f['fall'][0]:.3f} | {f['t_end_us']:.1f} |")
    with31 = {n: r["section31"] for n, r in results.items() if r.get("section31")}
    if with31:
        lines += ["", "## §3.1 (N = 3750, v = 10 m/s, A_orig): N_1/2N (paper: about 0.48 at the end)", "",
                  "| candidate | runs | N_1/2N at the end | per orientation | last time below 0.48 [us] | end [us] |",
                  "|---|---|---|---|---|---|"]
        for name, s in with31.items():
            per = ", ".join(f"{v:.3f}" for v in s["per_orientation_end"])
            passes = ", ".join(f"{v:.2f}" for v in s["last_time_below_0.48_us"])
            lines.append(f"| {name} | {s['runs']} | {s['N1_over_2N_end'][0]:.3f} ± {s['N1_over_2N_end'][1]:.3f} | "
                         f"{per} | {passes} | {s['t_end_us']:.1f} |")
        lines += ["", "N_1/2N over time (mean of the orientations):", "",
                  "| candidate | " + " | ".join(f"{t} us" for t in next(iter(with31.values()))["N1_over_2N_at_us"]) + " |",
                  "|---|" + "---|" * len(next(iter(with31.values()))["N1_over_2N_at_us"])]
        for name, s in with31.items():
            lines.append(f"| {name} | " + " | ".join(f"{np.mean(v):.3f}" for v in s["N1_over_2N_at_us"].values()) + " |")
    with30 = {n: r["section31_30"] for n, r in results.items() if r.get("section31_30")}
    if with30:
        lines += ["", "## §3.1 at 30 m/s (N = 3750, A_orig): N_1/2N (paper: 0.034)", "",
                  "| candidate | runs | N_1/2N at the end | over time |", "|---|---|---|---|"]
        for name, s in with30.items():
            over = ", ".join(f"{t} us {np.mean(v):.3f}" for t, v in s["N1_over_2N_at_us"].items())
            lines.append(f"| {name} | {s['runs']} | {s['N1_over_2N_end'][0]:.3f} ± {s['N1_over_2N_end'][1]:.3f} | {over} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--candidates", default="default,static-Y1-total-reset,kinetic", help=f"comma-separated, of {', '.join(CANDIDATES)}")
    ap.add_argument("--repeats", type=int, default=4, help="orientations of the Table 1 collision")
    ap.add_argument("--table1-duration", type=float, default=6e-6, help="simulated time of the Table 1 runs [s]")
    ap.add_argument("--section31", default="", help="candidates also run on the §3.1 collision (comma-separated)")
    ap.add_argument("--section31-repeats", type=int, default=2)
    ap.add_argument("--section31-duration", type=float, default=16e-6)
    ap.add_argument("--section31-fast", default="", help="candidates also run at 30 m/s (N = 3750, A_orig; paper: "
                    "3.4 %% of the grains in the largest fragment)")
    ap.add_argument("--section31-fast-duration", type=float, default=8e-6)
    ap.add_argument("--store", default=None, help="store directory to keep and reuse (default: temporary)")
    ap.add_argument("--output", default=str(RESULTS / "model_identification"), help="output path without suffix")
    args = ap.parse_args()
    names = [n for n in args.candidates.split(",") if n]
    names31 = [n for n in args.section31.split(",") if n]
    names30 = [n for n in args.section31_fast.split(",") if n]
    unknown = [n for n in names + names31 + names30 if n not in CANDIDATES]
    if unknown:
        ap.error(f"unknown candidates {unknown}; known: {list(CANDIDATES)}")

    out = Path(args.output)
    previous = json.loads(out.with_suffix(".json").read_text())["candidates"] if out.with_suffix(".json").is_file() else {}
    results: dict[str, dict] = dict(previous)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        store_dir = Path(args.store) if args.store else root / "store"
        for name in dict.fromkeys(names + names31 + names30):
            cand = CANDIDATES[name]
            res = dict(results.get(name, {}), reading=cand)
            if name in names:
                runs = run_set(store_dir, f"id-{name}-table1", cand,
                               {"n_grains": [1250], "velocity": [20.0], "damping_ratio": [0.5, 1.0],
                                "repeats": args.repeats}, args.table1_duration)
                res["table1"] = table1_result(runs)
                res["score"] = score(res["table1"])
                print(f"  {name}: Table 1 bounds met {res['score']['bounds_met']}/{res['score']['bounds_total']}, "
                      f"rms log ratio {res['score']['rms_log_ratio']:.3f}", flush=True)
            if name in names31:
                runs = run_set(store_dir, f"id-{name}-sec31", cand,
                               {"n_grains": [3750], "velocity": [10.0], "damping_ratio": [1.0],
                                "repeats": args.section31_repeats}, args.section31_duration)
                res["section31"] = section31_result(runs)
                print(f"  {name}: §3.1 N_1/2N at the end {res['section31']['N1_over_2N_end'][0]:.3f}", flush=True)
            if name in names30:
                runs = run_set(store_dir, f"id-{name}-sec31-30", cand,
                               {"n_grains": [3750], "velocity": [30.0], "damping_ratio": [1.0],
                                "repeats": args.section31_repeats}, args.section31_fast_duration)
                res["section31_30"] = {"runs": len(runs), "paper_N1_over_2N": RETAINED_30_PAPER,
                                       "N1_over_2N_end": mean_se([r["summary"]["series"]["N1"][-1]
                                                                  / (2.0 * r["spec"]["n_grains"]) for r in runs]),
                                       "N1_over_2N_at_us": largest_fragment_series(runs, (1, 2, 3, 4, 6, 8))}
                print(f"  {name}: 30 m/s N_1/2N at the end {res['section31_30']['N1_over_2N_end'][0]:.3f}", flush=True)
            results[name] = res
            out.parent.mkdir(parents=True, exist_ok=True)
            out.with_suffix(".json").write_text(json.dumps({"candidates": results}, indent=1))
            out.with_suffix(".md").write_text(markdown({n: r for n, r in results.items() if "table1" in r}))
    print(markdown({n: r for n, r in results.items() if "table1" in r}))


if __name__ == "__main__":
    main()
