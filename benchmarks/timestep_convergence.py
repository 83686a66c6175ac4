"""Convergence of N_s, X and the dissipation channels in the timestep, per reading of the contact model.

    nice python benchmarks/timestep_convergence.py [--n 300] [--velocity 7] [--damping 1] [--repeats 16]
        [--duration 10e-6] [--dt 50e-12,25e-12,12.5e-12] [--variants default,total-reset,...] [--store DIR]

For each variant (a set of sweep `numerics` keys) and each timestep, the same collisions (one aggregate,
orientations 0..repeats-1) are run without early stop; the script prints, per variant, the mean final
N_s and X with their standard errors at every dt, the difference of each dt from the smallest dt of that
variant with the standard error of the difference (the orientations are independent once the collisions
turn chaotic, so the errors add in quadrature), and the mean dissipated energy per channel at the end.
It writes benchmarks/results/timestep_convergence.json (and .md beside it).

A variant converges when N_s at the campaign timestep lies within 0.02 of its smallest-dt value.
Every (variant, dt) is a campaign of its own in one store, so a rerun with --store reuses what is done.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np
import yaml

from dustcampaign.channels import WORK_CHANNELS
from dustcampaign.report.results import campaign_table
from dustcampaign.store.store import Store
from dustcampaign.workflow.campaign import run_program_sweep

RESULTS = Path(__file__).resolve().parent / "results"

# each variant: the sweep `numerics` keys it changes from the defaults
SLIDING_ONLY = {"channels": {"sliding": True, "rolling": False, "twisting": False}}
VARIANTS: dict[str, dict] = {
    "default": {},  # static springs, elastic reset, Y x 0.5 (README "Model")
    "total-reset": {"spring_reset": "total"},
    "Y1-total-reset": {"youngs_modulus_factor": 1.0, "spring_reset": "total"},  # the defaults before this study
    "Y1-elastic-reset": {"youngs_modulus_factor": 1.0, "spring_reset": "elastic"},
    "no-spring-damping": {"spring_damping_ratio": 0.0},
    "sliding-only": SLIDING_ONLY,
    "sliding-only-total-reset": {**SLIDING_ONLY, "spring_reset": "total"},
    "kinetic": {"friction": "kinetic"},
    "no-friction": {"channels": {"sliding": False, "rolling": False, "twisting": False}},
}
CHANNEL_COLUMNS = tuple(c.table_column for c in WORK_CHANNELS)  # W_f_n_J ... W_t_t_J


def sweep_text(name: str, args, dt: float, changes: dict) -> str:
    numerics = {"timestep": dt, "duration": args.duration, "thermo_interval": 10e-9, "dump_interval": 0.25e-6,
                "early_stop": {"enabled": False}, **changes}
    sweep = {"name": name, "axes": {"n_grains": [args.n], "velocity": [args.velocity],
                                    "damping_ratio": [args.damping], "repeats": args.repeats},
             "numerics": numerics}
    return yaml.safe_dump(sweep, sort_keys=False)


def mean_se(values: np.ndarray) -> tuple[float, float]:
    return float(values.mean()), float(values.std(ddof=1) / np.sqrt(len(values))) if len(values) > 1 else 0.0


def run_point(store_dir: Path, variant: str, dt: float, args) -> dict:
    name = f"conv-{variant}-{dt * 1e12:g}ps".replace(".", "p")
    run_ids, _ = run_program_sweep(store_dir, name, sweep_text(name, args, dt, VARIANTS[variant]), args.workers)
    store = Store(store_dir)
    table = campaign_table(store, run_ids)
    engine = sum(json.loads((store.run_dir(r) / "timing.json").read_text())["engine_time"] for r in table["run_id"])
    ns, ns_se = mean_se(table["final_Ns"].to_numpy())
    x, x_se = mean_se(table["final_X"].to_numpy())
    return {"variant": variant, "dt": dt, "runs": len(table), "failed": len(run_ids) - len(table),
            "Ns": ns, "Ns_se": ns_se, "X": x, "X_se": x_se, "engine_s": engine,
            "closure_max": float(np.abs(table["closure_error"]).max()),
            "channels_J": {c: float(table[c].mean()) for c in CHANNEL_COLUMNS if c in table}}


def markdown(points: list[dict], args) -> str:
    lines = [f"N = {args.n}, v = {args.velocity:g} m/s, A = {args.damping:g} A_orig, {args.repeats} orientations, "
             f"{args.duration * 1e6:g} us, no early stop", "",
             "| variant | dt [ps] | N_s | N_s - N_s(smallest dt) | z | X | closure | engine [s] |",
             "|---|---|---|---|---|---|---|---|"]
    for variant in dict.fromkeys(p["variant"] for p in points):
        rows = sorted((p for p in points if p["variant"] == variant), key=lambda p: -p["dt"])
        finest = rows[-1]
        for p in rows:
            diff = p["Ns"] - finest["Ns"]
            err = float(np.hypot(p["Ns_se"], finest["Ns_se"])) if p is not finest else 0.0
            z = f"{diff / err:+.1f}" if err > 0 else ""
            lines.append(f"| {variant} | {p['dt'] * 1e12:g} | {p['Ns']:.3f} ± {p['Ns_se']:.3f} | {diff:+.3f} ± {err:.3f} "
                         f"| {z} | {p['X']:.3f} ± {p['X_se']:.3f} | {p['closure_max']:.1e} | {p['engine_s']:.0f} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=300, help="grains per aggregate")
    ap.add_argument("--velocity", type=float, default=7.0, help="relative velocity [m/s]")
    ap.add_argument("--damping", type=float, default=1.0, help="A / A_orig")
    ap.add_argument("--repeats", type=int, default=16, help="orientations")
    ap.add_argument("--duration", type=float, default=10e-6, help="simulated time [s]")
    ap.add_argument("--dt", default="50e-12,25e-12,12.5e-12", help="timesteps [s], comma-separated")
    ap.add_argument("--variants", default="default,total-reset", help=f"comma-separated, of {', '.join(VARIANTS)}")
    ap.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    ap.add_argument("--store", default=None, help="store directory to keep and reuse (default: temporary)")
    ap.add_argument("--output", default=str(RESULTS / "timestep_convergence"), help="output path without suffix")
    args = ap.parse_args()

    variants = args.variants.split(",")
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown:
        ap.error(f"unknown variants {unknown}; known: {list(VARIANTS)}")
    steps = [float(x) for x in args.dt.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        store_dir = Path(args.store) if args.store else root / "store"
        points = []
        for variant in variants:
            for dt in steps:
                point = run_point(store_dir, variant, dt, args)
                points.append(point)
                print(f"  {variant:20s} dt {dt * 1e12:6.2f} ps: N_s {point['Ns']:.3f} ± {point['Ns_se']:.3f}, "
                      f"X {point['X']:.3f}, {point['runs']} runs, engine {point['engine_s']:.0f} s", flush=True)
    text = markdown(points, args)
    print(text)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".json").write_text(json.dumps({"parameters": vars(args), "points": points}, indent=1))
    out.with_suffix(".md").write_text(text)


if __name__ == "__main__":
    main()
