"""Benchmark: what drives the late re-assembly? One mechanism of the contact law switched at a time.

    python benchmarks/reassembly.py [--records results/reassembly] [--output benchmarks/results/reassembly.md]

Our collisions fall apart into a cloud of small fragments by about 3 us and then gather again: on the 450
paper records at N = 1250 and 10 m/s, 0.5 A_orig, the largest fragment holds X = 0.04 of the grains at 3 us
and 0.54 at the end of the run (the paper's statements of §3.1 and Fig. 6 hold at 3 us, α at the end). The
runs of campaigns/reassembly/*.yaml repeat the sets where this is strongest (N = 1250 at 10 and 15 m/s, 0.5
and 1.0 A_orig, orientations 0 and 1, campaigns/paper.yaml's protocol) with one part of the model changed
in each: no rolling, no twisting or no sliding resistance, the kinetic friction law, half the surface
energy. Each changed run is paired with the default run of the same aggregates and orientation.

The re-assembly of a run is how much its largest fragment grew after 3 us, X(end) - X(3 us), and how much
its share in small fragments fell, N_s(3 us) - N_s(end). Per variant the table gives each set's values
(mean of the two orientations), their mean over the four sets, and the paired difference from the default
with its standard error over the 8 pairs. The default runs are checked against the committed paper records
of the same specs (a second engine: single runs are chaotic, so only the means are compared). Writes a
markdown table (--output), the numbers as JSON beside it, and a figure of X(t) per set.

Run the campaigns first (a few core-minutes each), e.g.
    for v in default no_rolling no_twisting no_sliding kinetic half_adhesion; do
        campaign run campaigns/reassembly/$v.yaml --records results/reassembly; done
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np
from model_identification import finite_or_none  # a NaN (one pair's standard error) as null

import dustcampaign as dc

ROOT = Path(__file__).resolve().parent.parent
RESULTS = Path(__file__).resolve().parent / "results"
READ_TIME = 3e-6  # [s] the read-out time at which the paper's §3.1 and Fig. 6 statements hold for our runs
# the variants, in the table's order: campaign name suffix -> what is changed
VARIANTS = {
    "default": "the default reading",
    "no_rolling": "no rolling resistance (Eq. 11)",
    "no_twisting": "no twisting resistance (Eq. 12)",
    "no_sliding": "no sliding resistance (Eqs. 9-10)",
    "kinetic": "kinetic friction law",
    "kinetic_torques": "static sliding, kinetic torques",
    "cdt_torques": "static sliding, cdt torques (reading 1)",
    "half_adhesion": "half the surface energy",
}
# a run's values, from its frame series: at the read-out time and at the end
QUANTITIES = ("X_read", "X_end", "Ns_read", "Ns_end", "fragments_read", "fragments_end", "end_time", "Ekin_read")


def run_values(run) -> dict:
    """A run's largest-fragment share X, small-fragment share N_s and fragment count at READ_TIME (the
    nearest frame) and at its end, its end time [s], and the grains' kinetic energy at READ_TIME as a share
    of the collision's (what is left to carry fragments apart, or to dissipate when they meet again)."""
    series = run.series
    time = series["time"].to_numpy()
    k = int(np.argmin(np.abs(time - READ_TIME)))
    return {"X_read": float(series["X"].iloc[k]), "X_end": float(series["X"].iloc[-1]),
            "Ns_read": float(series["N_s"].iloc[k]), "Ns_end": float(series["N_s"].iloc[-1]),
            "fragments_read": float(series["fragments"].iloc[k]), "fragments_end": float(series["fragments"].iloc[-1]),
            "end_time": float(time[-1]), "Ekin_read": float(series["E_kin"].iloc[k] / series["E_kin"].iloc[0])}


def reassembly(values: dict) -> tuple[float, float]:
    """X(end) - X(3 us) and N_s(3 us) - N_s(end): both positive when fragments gathered again."""
    return values["X_end"] - values["X_read"], values["Ns_read"] - values["Ns_end"]


def set_key(spec: dict) -> tuple[float, float]:
    return float(spec["velocity"]), float(spec["damping_ratio"])


def campaign_runs(campaigns, name: str) -> dict[tuple, dict]:
    """(v, A, orientation seed) -> the run's values, for every run of campaign `name` (none if absent)."""
    if name not in campaigns.names:
        return {}
    out = {}
    for run_id in campaigns.table(name)["run_id"]:
        run = campaigns.run(run_id)
        out[set_key(run.spec) + (int(run.spec["orientation_seed"]),)] = run_values(run)
    return out


def paper_runs(paper_records: Path, keys: set[tuple]) -> dict[tuple, dict]:
    """The committed paper records of the same N = 1250 specs (the default reading, another engine)."""
    campaigns = dc.open_campaigns(paper_records)
    table = campaigns.table("paper")
    rows = table[table["n_grains"] == 1250]
    out = {}
    for run_id in rows["run_id"]:
        run = campaigns.run(run_id)
        key = set_key(run.spec) + (int(run.spec["orientation_seed"]),)
        if key in keys:
            out[key] = run_values(run)
    return out


def mean_and_error(values: list[float]) -> tuple[float, float]:
    """The mean and its standard error (NaN with fewer than two values)."""
    if not values:
        return math.nan, math.nan
    mean = float(np.mean(values))
    error = float(np.std(values, ddof=1) / math.sqrt(len(values))) if len(values) > 1 else math.nan
    return mean, error


def summarise(runs: dict[str, dict[tuple, dict]]) -> dict:
    """Per variant: each set's mean values and re-assembly, the mean over the sets, and the paired
    differences of the re-assembly from the default's (mean and standard error over the pairs)."""
    default = runs.get("default", {})
    out = {}
    for variant, by_run in runs.items():
        sets: dict[tuple, list[dict]] = {}
        for key, values in by_run.items():
            sets.setdefault(key[:2], []).append(values)
        per_set = {}
        for key in sorted(sets):
            rows = sets[key]
            mean = {q: float(np.mean([r[q] for r in rows])) for q in QUANTITIES}
            dx, dns = zip(*(reassembly(r) for r in rows), strict=True)
            per_set[f"{key[0]:g} m/s, {key[1]:g} A_orig"] = {**mean, "dX": float(np.mean(dx)),
                                                           "dNs": float(np.mean(dns)), "runs": len(rows)}
        pairs = [key for key in by_run if key in default]
        paired = {}
        for name, index in (("dX", 0), ("dNs", 1)):
            diffs = [reassembly(by_run[k])[index] - reassembly(default[k])[index] for k in pairs]
            paired[name] = mean_and_error(diffs)
        for q in ("X_read", "Ns_read", "X_end", "Ekin_read"):
            paired[q] = mean_and_error([by_run[k][q] - default[k][q] for k in pairs])
        all_runs = list(by_run.values())
        out[variant] = {"sets": per_set, "runs": len(all_runs), "pairs": len(pairs),
                        "mean": {q: float(np.mean([r[q] for r in all_runs])) for q in QUANTITIES}
                        | {"dX": float(np.mean([reassembly(r)[0] for r in all_runs])),
                           "dNs": float(np.mean([reassembly(r)[1] for r in all_runs]))},
                        "paired": {k: {"mean": m, "stderr": e} for k, (m, e) in paired.items()}}
    return out


def fmt(value: float, error: float | None = None) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    if error is None or math.isnan(error):
        return f"{value:+.3f}" if error is not None else f"{value:.3f}"
    return f"{value:+.3f} ± {error:.3f}"


def markdown(summary: dict, check: dict | None) -> str:
    lines = ["# What drives the late re-assembly (`python benchmarks/reassembly.py`)", "",
             "N = 1250 at 10 and 15 m/s, 0.5 and 1.0 A_orig, orientations 0 and 1, the protocol of "
             "campaigns/paper.yaml; one part of the model changed per variant (campaigns/reassembly/). "
             f"Read-out at {READ_TIME * 1e6:g} us and at the end of each run. Re-assembly: ΔX = X(end) - X(3 us), "
             "ΔN_s = N_s(3 us) - N_s(end); positive when fragments gathered again.", "",
             "## Per variant, over the four sets, paired with the default run of the same aggregates and orientation", "",
             "| variant | runs | X(3 us) | X(end) | ΔX | ΔN_s | E_kin(3 us) / E | ΔX − default's | ΔN_s − default's | "
             "X(3 us) − default's | E_kin(3 us) / E − default's |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for variant, what in VARIANTS.items():
        if variant not in summary:
            lines.append(f"| {what} | not run | | | | | | | | | |")
            continue
        s = summary[variant]
        m, p = s["mean"], s["paired"]
        paired = ["-"] * 4 if variant == "default" else [
            fmt(p[q]["mean"], p[q]["stderr"]) for q in ("dX", "dNs", "X_read", "Ekin_read")]
        lines.append(f"| {what} | {s['runs']} | {m['X_read']:.3f} | {m['X_end']:.3f} | {m['dX']:.3f} | {m['dNs']:.3f} | "
                     f"{m['Ekin_read']:.3f} | " + " | ".join(paired) + " |")
    lines += ["", "## Per set (mean of the two orientations)", "",
              "| variant | set | X(3 us) | X(end) | ΔX | N_s(3 us) | N_s(end) | fragments 3 us / end | end [us] |",
              "|---|---|---|---|---|---|---|---|---|"]
    for variant, what in VARIANTS.items():
        for name, row in summary.get(variant, {}).get("sets", {}).items():
            lines.append(f"| {what} | {name} | {row['X_read']:.3f} | {row['X_end']:.3f} | {row['dX']:+.3f} | "
                         f"{row['Ns_read']:.3f} | {row['Ns_end']:.3f} | {row['fragments_read']:.0f} / "
                         f"{row['fragments_end']:.0f} | {row['end_time'] * 1e6:.1f} |")
    if check:
        lines += ["", "## The default runs against the committed paper records of the same specs", "",
                  f"Paired over {check['pairs']} runs (the records were made by another engine; single runs are chaotic, "
                  "so the means are what should agree):", "",
                  "| quantity | this engine | records | difference |", "|---|---|---|---|"]
        for q in ("X_read", "X_end", "Ns_read", "Ns_end"):
            c = check[q]
            lines.append(f"| {q} | {c['this']:.3f} | {c['records']:.3f} | {fmt(c['diff'], c['stderr'])} |")
    return "\n".join(lines) + "\n"


def records_check(default: dict, paper: dict) -> dict | None:
    pairs = [k for k in default if k in paper]
    if not pairs:
        return None
    out = {"pairs": len(pairs)}
    for q in ("X_read", "X_end", "Ns_read", "Ns_end"):
        diff, err = mean_and_error([default[k][q] - paper[k][q] for k in pairs])
        out[q] = {"this": float(np.mean([default[k][q] for k in pairs])),
                  "records": float(np.mean([paper[k][q] for k in pairs])), "diff": diff, "stderr": err}
    return out


def figure(campaigns, path: Path) -> None:
    """X(t) of every variant, one panel per set, the two orientations' mean on a common time grid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sets = [(10.0, 0.5), (10.0, 1.0), (15.0, 0.5), (15.0, 1.0)]
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True, sharey=True)
    for ax, (v, a) in zip(axes.flat, sets, strict=True):
        for variant, what in VARIANTS.items():
            name = f"reassembly_{variant}"
            if name not in campaigns.names:
                continue
            table = campaigns.table(name)
            rows = table[(table["velocity"] == v) & (table["damping_ratio"] == a)]
            curves = [campaigns.run(r).series for r in rows["run_id"]]
            if not curves:
                continue
            end = min(c["time"].iloc[-1] for c in curves)
            grid = np.linspace(0.0, end, 200)
            mean = np.mean([np.interp(grid, c["time"], c["X"]) for c in curves], axis=0)
            ax.plot(grid * 1e6, mean, label=what, lw=2.0 if variant == "default" else 1.2,
                    color="black" if variant == "default" else None)
        ax.axvline(READ_TIME * 1e6, color="grey", ls=":", lw=1)
        ax.set_title(f"N = 1250, {v:g} m/s, {a:g} A_orig", fontsize=10)
    for ax in axes[1]:
        ax.set_xlabel("time [µs]")
    for ax in axes[:, 0]:
        ax.set_ylabel("X, largest fragment's share")
    axes[0, 0].legend(fontsize=8, frameon=False)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--records", type=Path, default=ROOT / "results" / "reassembly")
    ap.add_argument("--paper-records", type=Path, default=ROOT / "results")
    ap.add_argument("--output", type=Path, default=RESULTS / "reassembly.md")
    args = ap.parse_args()
    campaigns = dc.open_campaigns(args.records)
    runs = {v: r for v in VARIANTS if (r := campaign_runs(campaigns, f"reassembly_{v}"))}
    summary = summarise(runs)
    check = records_check(runs.get("default", {}), paper_runs(args.paper_records, set(runs.get("default", {}))))
    text = markdown(summary, check)
    args.output.write_text(text)
    numbers = {"read_time": READ_TIME, "variants": summary, "records_check": check}
    args.output.with_suffix(".json").write_text(json.dumps(finite_or_none(numbers), indent=1, allow_nan=False) + "\n")
    figure(campaigns, args.output.with_suffix(".png"))
    print(text)


if __name__ == "__main__":
    main()
