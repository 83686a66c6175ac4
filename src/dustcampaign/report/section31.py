"""Sect. 3.1's two numbers, the largest fragment's share N_1 / 2N of N = 3750 at A_orig at 10 and 30 m/s, at the
end of the runs and at the times of the paper's snapshots."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .paper_values import PAPER_SECTION31
from .section import SNAPSHOT_TIMES_US, Section, paper_set, select_runs, series_at, set_label
from .text import md_table as _md_table
from .text import plus_minus as _pm

__all__ = ["largest_fragment_share", "add_section31"]

_US = 1e6


def largest_fragment_share(table: pd.DataFrame, series: dict, t_us: float | None) -> np.ndarray:
    """N_1 / 2N of each run of `table`: its largest fragment's share of all grains, at the end of the run (None)
    or read at t_us (series_at)."""
    n1 = (table["N1"].to_numpy(dtype=float) if t_us is None
          else np.array([series_at(series[r], "N1", t_us) for r in table["run_id"]]))
    return n1 / (2.0 * table["n_grains"].to_numpy(dtype=float))


def add_section31(sec: Section, table: pd.DataFrame, series: dict) -> None:
    """Sect. 3.1's two numbers (N = 3750 at A_orig, 10 and 30 m/s): the largest fragment's share N_1 / 2N, mean
    ± standard error over the orientations, at the end of the runs and at SNAPSHOT_TIMES_US."""
    sec.add("### Sect. 3.1: the largest fragment", "",
            "> Paper (N = 3750, A = A_orig): \"Already in this simulation [10 m/s], around 52% of the grains were "
            "ejected from the merged cluster; this fraction keeps increasing with collision velocity. At 30 m/s, only "
            "3.4% of the grains are retained in the largest fragment.\"", "",
            "The paper gives no time. It says this after its snapshots of Figs. 3-5 (0, 1, 2, 3 and 10 us; Fig. 5 "
            "ends at 3 us) and concludes from them that \"the collision is terminated within approximately 3 us\"; "
            "its runs last 60 us. Ours are read at the end of each run, at 3 us (the last of Figs. 3-5's snapshots "
            "before 10 us and the paper's end of the collision) and at 2 us (the snapshot of Figs. 2-5 nearest the "
            "peak of N_s, Fig. 9), each at the first frame at or after it: N_1/2N, the largest fragment's share of all grains (52 % ejected: "
            "0.48), mean ± standard error over the orientations.", "")
    rows, data = [], {}
    for n, v, a, paper, words in PAPER_SECTION31:
        chosen, exact = paper_set(table, n_grains=n, velocity=v, damping_ratio=a)
        claim = f"N = {n}, {v:g} m/s, A_orig: {words}"
        if chosen is None:
            sec.statements.not_compared("Sect. 3.1", claim, f"N_1/2N = {paper:g}",
                                        f"no set N = {n}, v = {v:g} m/s, A = {a:g} A_orig in this campaign")
            rows.append([set_label(n, v, a), "", "not in this campaign", "", "", f"{paper:g}"])
            continue
        runs = select_runs(table, **chosen)
        label = set_label(chosen["n_grains"], chosen["velocity"], chosen["damping_ratio"]) + ("" if exact else
                                                                                               " (stands in)")
        data[f"{v:g}"] = {"set": label, "runs": len(runs), "paper": paper}
        for t_us in (None, *SNAPSHOT_TIMES_US):
            share = largest_fragment_share(runs, series, t_us)
            mean = float(share.mean())
            se = float(share.std(ddof=1) / math.sqrt(len(share))) if len(share) > 1 else float("nan")
            when = "end" if t_us is None else f"{t_us:g} us"
            data[f"{v:g}"][when] = {"mean": mean, "se": se}
            where = "Sect. 3.1, " + ("at the end of the runs" if t_us is None else f"read at {t_us:g} us")
            verdict = sec.number(where, claim, mean, se, paper, f"{paper:g}",
                                 detail=f"Sect. 3.1, {label}, {'at the end' if t_us is None else 'at ' + when}: "
                                 f"N_1/2N = {_pm(mean, se)} against the paper's {paper:g}.")
            ends = runs["final_time_s"].to_numpy(dtype=float) * _US
            rows.append([label, len(runs), "end of the run" if t_us is None else when,
                         f"{ends.min():.3g}-{ends.max():.3g}" if t_us is None else "", _pm(mean, se), f"{paper:g}",
                         verdict])
    sec.data["section31"] = data
    sec.add(_md_table(["set", "runs", "read at", "run ends [us]", "N_1/2N", "paper", "verdict"],
                      [r + [""] * (7 - len(r)) for r in rows]))
