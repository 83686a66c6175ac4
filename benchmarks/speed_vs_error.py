"""Speed against error of the numerical shortcuts, measured side by side on the same collisions.

    nice python benchmarks/speed_vs_error.py [--n 300] [--velocity 7] [--damping 1] [--repeats 8]
                                             [--duration 10e-6] [--store DIR]

One set of collisions (two aggregates of N grains, the same orientations throughout) is run with the
reference numerics (dt = 25 ps, static friction, all channels, fixed duration), with dt = 12.5 ps
(to see whether the reference itself has converged) and with one shortcut at a time: the paper's dt = 50 ps, dt = 100 and 150 ps (0.13 and 0.19 Rayleigh times), the early stop,
kinetic (regularised) friction, sliding friction only (no rolling or twisting resistance), and the
campaigns' own choice (dt = 50 ps with the early stop). The default collision is mid-way into
fragmentation (N_s about 0.3 in campaigns/scaling.yaml), where N_s is most sensitive. For each
it prints the engine time against the reference's and the errors it costs:

- closure: the largest |energy closure error| of its runs (integrator accuracy);
- E_diss(2 us): relative difference of the dissipated energy at 2 us from the reference run with the
  same orientation (mean and max over orientations; deterministic before the collision turns chaotic);
- N_s: difference of the mean final N_s from the reference's, and that difference over the standard
  error of the difference, z. The collisions are chaotic: any change of round-off (here a larger
  neighbour skin, which reorders the force sums but not the physics) gives every orientation a
  different outcome, so the skin variant's |dN_s| is the floor against which the others are read.

Every variant is a campaign of its own in one store, so rerunning reuses finished runs (pass --store).
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from dustcampaign.model.materials import SILICA
from dustcampaign.report.results import campaign_table
from dustcampaign.store.store import Store
from dustcampaign.workflow.campaign import run_program_sweep

SWEEP = """\
name: {name}
axes:
  n_grains: [{n}]
  velocity: [{velocity}]
  damping_ratio: [{damping}]
  repeats: {repeats}
numerics:
  timestep: {timestep}
  duration: {duration}
  thermo_interval: 10.0e-9
  dump_interval: 0.25e-6
  friction: {friction}
  neighbor_skin: {skin}
  channels: {{sliding: true, rolling: {rolling}, twisting: {rolling}}}
  early_stop: {{enabled: {early}, settle_time: 2.0e-6, check_interval: 0.25e-6, outcome_tolerance: 0.01,
               min_time: 4.0e-6}}
"""

REFERENCE = {"timestep": 25e-12, "friction": "static", "rolling": "true", "early": "false", "skin": 0.3}
VARIANTS = {
    "reference (dt 25 ps)": {},
    "skin 0.6 r (same physics: chaos floor)": {"skin": 0.6},
    "dt 12.5 ps (is the reference converged?)": {"timestep": 12.5e-12},
    "dt 50 ps (paper)": {"timestep": 50e-12},
    "dt 100 ps": {"timestep": 100e-12},
    "dt 150 ps": {"timestep": 150e-12},
    "early stop (dt 25 ps)": {"early": "true"},
    "kinetic friction": {"friction": "kinetic"},
    "sliding only": {"rolling": "false"},
    "dt 50 ps + early stop": {"timestep": 50e-12, "early": "true"},
}


def run_variant(store: Path, key: int, changes: dict, args) -> tuple[list[str], dict]:
    numerics = {**REFERENCE, **changes}
    text = SWEEP.format(name=f"variant{key}", n=args.n, velocity=args.velocity, damping=args.damping,
                        repeats=args.repeats, duration=args.duration, **numerics)
    run_ids, _ = run_program_sweep(store, f"variant{key}", text, args.workers)
    return run_ids, numerics


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=300, help="grains per aggregate")
    ap.add_argument("--velocity", type=float, default=7.0, help="relative velocity [m/s]")
    ap.add_argument("--damping", type=float, default=1.0, help="A / A_orig")
    ap.add_argument("--repeats", type=int, default=8, help="orientations")
    ap.add_argument("--duration", type=float, default=10e-6, help="simulated time without early stop [s]")
    ap.add_argument("--workers", type=int, default=None, help="local workers (default: cores)")
    ap.add_argument("--store", default=None, help="store directory to keep and reuse (default: temporary)")
    args = ap.parse_args()

    tmp = tempfile.TemporaryDirectory()
    root = Path(tmp.name)
    store_dir = Path(args.store) if args.store else root / "store"
    store = Store(store_dir)
    rayleigh = SILICA.rayleigh_time
    print(f"two aggregates of {args.n} grains, v = {args.velocity:g} m/s, A = {args.damping:g} A_orig, "
          f"{args.repeats} orientations, {args.duration * 1e6:g} us; Rayleigh time {rayleigh * 1e12:.0f} ps")
    rows = []
    for key, (label, changes) in enumerate(VARIANTS.items()):
        run_ids, numerics = run_variant(store_dir, key, changes, args)
        table = campaign_table(store, run_ids).sort_values("orientation_seed").reset_index(drop=True)
        failed = len(run_ids) - len(table)
        engine = sum(json.loads((store.run_dir(r) / "timing.json").read_text())["engine_time"]
                     for r in table["run_id"])
        rows.append({"label": label, "table": table, "engine_s": engine, "failed": failed,
                     "dt": numerics["timestep"]})
        print(f"  ran {label}: {len(table)} runs, {failed} failed, engine {engine:.1f} s")

    ref = rows[0]["table"]
    ref_engine = rows[0]["engine_s"]
    ref_ns = ref["final_Ns"].to_numpy()
    print()
    print(f"{'variant':40s} {'dt/T_R':>6s} {'speed-up':>8s} {'closure':>9s} {'E_diss(2us) err':>16s} "
          f"{'N_s':>6s} {'dN_s':>7s} {'z':>5s} {'t_end us':>8s}")
    for row in rows:
        t = row["table"]
        if row["failed"] or len(t) != len(ref):
            print(f"{row['label']:40s} {row['dt'] / rayleigh:6.2f}   {row['failed']} of {args.repeats} runs failed")
            continue
        closure = float(np.abs(t["closure_error"]).max())
        rel = np.abs(t["E_diss_J"].to_numpy() / ref["E_diss_J"].to_numpy() - 1.0)
        ns = t["final_Ns"].to_numpy()
        diff = ns - ref_ns
        d_mean = float(diff.mean())
        d_err = float(diff.std(ddof=1) / np.sqrt(len(diff))) if len(diff) > 1 else float("nan")
        z = d_mean / d_err if d_err > 0 else 0.0
        print(f"{row['label']:40s} {row['dt'] / rayleigh:6.2f} {ref_engine / row['engine_s']:7.2f}x "
              f"{closure:9.1e} {rel.mean():7.1e} (max {rel.max():6.1e}) {ns.mean():6.3f} {d_mean:+7.3f} "
              f"{z:+5.1f} {t['final_time_s'].mean() * 1e6:8.2f}")
    print("\nspeed-up: engine time of the reference / of the variant (same runs, this machine, one process)")
    tmp.cleanup()


if __name__ == "__main__":
    main()
