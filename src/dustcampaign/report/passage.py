"""Passage times (Sect. 3.4, Eq. 19): t_pass per (N, v) from the material (model.pair.passage_time) against the
paper's at 20 m/s, and the dissipation time over t_pass against its "(2-3) t_pass"."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..model.materials import Material
from ..model.pair import passage_time as pair_passage_time
from .fig10 import DISSIPATION_FRACTION, dissipation_time
from .mass_ratio import has_two_sizes
from .paper_values import PAPER_PASSAGE_20
from .section import Section
from .text import md_table as _md_table

__all__ = ["add_passage"]

_US = 1e6


def add_passage(sec: Section, table: pd.DataFrame, by_id: dict) -> None:
    """Passage times per (N, v) (two sizes: (N_t, N_p, v), t_pass of the smaller aggregate, model.pair); the
    paper's statements on the equal sizes only."""
    rows, out = [], []
    two_sizes = has_two_sizes(table)
    for (n, n_p, v), runs in table.groupby(["n_grains", "projectile_grains", "velocity"], sort=True):
        material = Material(**by_id[runs["run_id"].iloc[0]]["spec"]["material"])
        t_pass = pair_passage_time(material, int(n), int(n_p), float(v), float(runs["filling_factor"].iloc[0]))
        t_diss = [d for d in (dissipation_time(by_id[r]) for r in runs["run_id"]) if d is not None]
        mean = float(np.mean(t_diss)) if t_diss else float("nan")
        paper = PAPER_PASSAGE_20.get(int(n)) if np.isclose(v, 20.0) and n == n_p else None
        out.append({"n_grains": int(n), **({"projectile_grains": int(n_p)} if two_sizes else {}), "velocity": float(v),
                    "t_pass_us": t_pass * _US, "t_diss_us": mean * _US, "ratio": mean / t_pass,
                    "paper_t_pass_us": paper * _US if paper else None})
        rows.append([int(n), *([int(n_p)] if two_sizes else []), f"{v:g}", f"{t_pass * _US:.3f}",
                     f"{paper * _US:.2f}" if paper else "", len(t_diss), f"{mean * _US:.3f}", f"{mean / t_pass:.2f}"])
    sec.data["passage"] = out
    sec.add("### Passage times (Eq. 19)", "",
            "> Paper: \"t_pass = 0.63 (0.79, 0.9) us for cluster sizes of N = 1250 (2500, 3750) grains\" at 20 m/s; "
            "\"the collisions are indeed over after around (2-3) t_pass\"; the time scale of dissipation is \"around "
            "three times the cluster passage time\".", "",
            "Ours: t_pass = R/v with R = r (N/phi)^(1/3)"
            + (" of the smaller aggregate (model.pair.passage_time)" if two_sizes else "")
            + f"; t_diss: the time at which the dissipated energy reaches "
            f"{100 * DISSIPATION_FRACTION:.0f} % of its value at the end of the run (thermo), mean over all runs "
            + ("of (N_t, N_p, v); the paper's statements on the equal sizes only." if two_sizes else "of (N, v)."), "",
            _md_table([*(["N_t", "N_p"] if two_sizes else ["N"]), "v [m/s]", "t_pass [us]", "paper t_pass [us]", "runs", "t_diss [us]", "t_diss / t_pass"],
                      rows))
    for row in out:
        if row["paper_t_pass_us"]:
            given = f"{row['paper_t_pass_us']:g}"
            rounding = 0.5 * 10.0 ** -len(given.partition(".")[2])  # half the paper's last digit
            sec.number("Sect. 3.4, Eq. 19", f"t_pass at N = {row['n_grains']}, 20 m/s", row["t_pass_us"], None,
                       row["paper_t_pass_us"], f"{given} us", " us", rounding=rounding,
                       detail=f"t_pass at N = {row['n_grains']}: ours {row['t_pass_us']:.3f} us, the paper's {given} us.")
    at20 = [row for row in out if np.isclose(row["velocity"], 20.0) and math.isfinite(row["ratio"])
            and row.get("projectile_grains", row["n_grains"]) == row["n_grains"]]
    if at20:
        ratios = [row["ratio"] for row in at20]
        sec.statements.claim("Sect. 3.4", "at 20 m/s \"the collisions are indeed over after around (2-3) t_pass\" "
                             f"(read: {100 * DISSIPATION_FRACTION:.0f} % of the dissipation done within 2-3 t_pass)",
                             ", ".join(f"{r:.2f}" for r in ratios) + " t_pass (N = "
                             + ", ".join(str(row["n_grains"]) for row in at20) + ")", "2-3 t_pass",
                             all(2.0 <= r <= 3.0 for r in ratios),
                             "Sect. 3.4: t_diss / t_pass = " + ", ".join(f"{r:.2f}" for r in ratios)
                             + " at 20 m/s; the paper: 2-3.")
