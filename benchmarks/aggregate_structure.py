"""The paper's aggregates as we build them, against its §2.3: contacts after relaxation, coordination, filling.

    nice python benchmarks/aggregate_structure.py [--sizes 1250,2500,3750] [--seeds 0,1] [--youngs-factor 0.5]
                                                  [--cache DIR]

The paper builds its clusters after its Ref. 21 (new grains where the local filling factor, in 3r spheres,
is smallest; a grain rejected 9 times is attached to a random grain), relaxes them, and finds 1251, 2506
and 3754 contacts for N = 1250, 2500, 3750 ("N_c = N to a good approximation"), a coordination of 2
("characteristic for clusters assembled by ballistic aggregation"). It gives no radial profile; a uniform
phi = 0.28 is the stated target. This prints, per size and seed, our contact count after relaxation, its
excess over the paper's, the mean coordination and the share of grains with 1, 2, 3+ contacts, the
filling factor in 0.8 R and the radial filling profile (shells between 0.2 R and 0.8 R). It writes
benchmarks/results/aggregate_structure.json.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

import numpy as np

from dustcampaign.assembly.cache import get_aggregate
from dustcampaign.model.materials import SILICA

RESULTS = Path(__file__).resolve().parent / "results"
PAPER_CONTACTS = {1250: 1251, 2500: 2506, 3750: 3754}


def structure(n: int, seed: int, factor: float, cache: Path) -> dict:
    agg = get_aggregate(n, 0.28, seed, SILICA.with_factor(factor), cache_dir=cache, relax=True)
    summary = agg.summary()
    pairs, _ = agg.contacts()
    degree = np.bincount(pairs.ravel(), minlength=n) if len(pairs) else np.zeros(n, dtype=int)
    return {
        "n_grains": n, "seed": seed, "youngs_modulus_factor": factor,
        "contacts": summary["n_contacts"], "paper_contacts": PAPER_CONTACTS.get(n),
        "mean_coordination": summary["mean_coordination"],
        "share_coordination": {"1": float(np.mean(degree == 1)), "2": float(np.mean(degree == 2)),
                               "3+": float(np.mean(degree >= 3))},
        "filling_factor_0.8R": summary["filling_factor"],
        "radial_shell_edges_over_R": (np.asarray(summary["radial_shell_edges_m"]) / summary["radius_m"]).tolist(),
        "radial_shell_filling": summary["radial_shell_filling"],
        "components": summary["n_components"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="1250,2500,3750")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--youngs-factor", type=float, default=0.5, help="the default reading's factor on Y")
    ap.add_argument("--cache", default=None, help="aggregate cache directory (default: temporary)")
    ap.add_argument("--output", default=str(RESULTS / "aggregate_structure.json"))
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(args.cache) if args.cache else Path(tmp)
        for n in (int(x) for x in args.sizes.split(",")):
            for seed in (int(x) for x in args.seeds.split(",")):
                row = structure(n, seed, args.youngs_factor, cache)
                rows.append(row)
                shares = row["share_coordination"]
                paper = row["paper_contacts"]
                excess = f"{row['contacts'] - paper:+d} vs the paper's {paper}" if paper else ""
                print(f"N = {n} seed {seed}: {row['contacts']} contacts ({excess}), coordination "
                      f"{row['mean_coordination']:.4f} (1: {shares['1']:.2f}, 2: {shares['2']:.2f}, 3+: "
                      f"{shares['3+']:.2f}), phi(0.8 R) {row['filling_factor_0.8R']:.3f}, shells "
                      + " ".join(f"{v:.3f}" for v in row["radial_shell_filling"]), flush=True)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"aggregates": rows}, indent=1))


if __name__ == "__main__":
    main()
