"""Table 1, the energy balance at 2 us of N = 1250 at 20 m/s: per set the mean energies and their errors
(energy_balance_table), ours beside the paper's (paper_table1_comparison), and each cell's verdict, or, where a set
of N within STAND_IN_N stands in, the same as fractions of the collision energy."""

from __future__ import annotations

import math
import os

import numpy as np
import pandas as pd

from .mass_ratio import has_two_sizes
from .paper_values import PAPER_RUNS, PAPER_TABLE1, PAPER_TABLE1_SET
from .results import READING_COLUMNS, TABLE1_COLUMNS
from .section import STAND_IN_N, Section, paper_set, select_runs
from .statements import MATERIAL_FRACTION, SIGMAS, number_verdict
from .text import fmt as _fmt
from .text import md_table as _md_table
from .text import plus_minus as _pm

__all__ = ["energy_balance_table", "paper_table1_comparison", "add_table1"]

_PJ = 1e12


def energy_balance_table(table: pd.DataFrame) -> pd.DataFrame:
    """Table 1 per set (N, v, A) and model reading: the mean over orientations of the energies [pJ] and
    its standard error (`<quantity>_se`), with E and the relative closure error."""
    columns = ["collision_energy_J", *TABLE1_COLUMNS, "closure_error"]
    sizes = ["n_grains", "projectile_grains"] if has_two_sizes(table) else ["n_grains"]
    sets = table.groupby([*sizes, "velocity", "damping_ratio", *READING_COLUMNS], sort=True)
    out = sets[columns].mean()
    errors = sets[list(TABLE1_COLUMNS)].sem()
    for column in TABLE1_COLUMNS:
        out[f"{column}_se"] = errors[column]
    out.insert(0, "runs", sets.size())
    for column in ["collision_energy_J", *TABLE1_COLUMNS, *(f"{c}_se" for c in TABLE1_COLUMNS)]:
        out[column] = out[column] * _PJ
    out = out.rename(columns={c: c.replace("_J", "_pJ") for c in out.columns})
    out.insert(1, "time_us", sets["table1_time_s"].first() * 1e6)
    return out.reset_index()


def paper_table1_comparison(balance: pd.DataFrame) -> pd.DataFrame:
    """Our Table 1 next to the paper's for the sets the paper reports (N = 1250, v = 20 m/s): one row
    per (A, model reading, quantity) with ours and its standard error, the paper's, and ours / paper.
    Empty if the campaign has no such set."""
    rows = []
    for a, paper in PAPER_TABLE1.items():
        match = balance[(balance.n_grains == PAPER_TABLE1_SET["n_grains"])
                        & np.isclose(balance.velocity, PAPER_TABLE1_SET["velocity"])
                        & np.isclose(balance.damping_ratio, a)]
        for _, ours in match.iterrows():
            reading = {c: ours[c] for c in READING_COLUMNS if c in ours}
            for quantity, value in paper.items():
                se = ours.get(quantity.replace("_pJ", "_pJ_se"), np.nan)
                rows.append({"damping_ratio": a, **reading, "runs": int(ours["runs"]), "quantity": quantity,
                             "ours_pJ": ours[quantity], "ours_se_pJ": se, "paper_pJ": value,
                             "ours_over_paper": ours[quantity] / value})
    return pd.DataFrame(rows, columns=["damping_ratio", *READING_COLUMNS, "runs", "quantity", "ours_pJ",
                                       "ours_se_pJ", "paper_pJ", "ours_over_paper"])


def _table1_verdict(sec: Section, a: float, name: str, ours: float, ours_se: float, runs: int, paper: float,
                    scale: float, unit: str, where: str) -> tuple[float, str]:
    """(z, verdict) of one Table 1 cell, recorded as a verdict line: z is (ours - paper) over the standard error of
    that difference, ours and the paper's mean of PAPER_RUNS runs together, each taken to scatter as ours do;
    E_fin within the paper's stated 1 % of E is at most detectable. `scale`: E in the cell's unit."""
    diff_se = ours_se * math.sqrt(1.0 + runs / PAPER_RUNS)  # ours: sd / sqrt(n); the paper's: sd / sqrt(10)
    z = (ours - paper) / diff_se if np.isfinite(diff_se) and diff_se > 0 else math.nan
    accuracy = 0.01 * scale if name == "E_fin" else None  # Sect. 3.3: "within better than 1%"
    verdict = number_verdict(ours, diff_se if math.isfinite(z) else None, paper, accuracy)
    digits = 2 if unit == " pJ" else 4
    detail = (f"Table 1, A = {a:g} A_orig, {name}: ours {_pm(ours, ours_se, digits)}{unit}, the paper's "
              f"{paper:.{digits}f}{unit} (ratio {ours / paper:.3f}, z = {z:.1f}).")
    if name == "E_fin":  # E_fin should equal E
        detail += (f" E_fin should equal E = {scale:.{digits}f}{unit}; the paper's is off by {100 * (paper / scale - 1):+.2f} %"
                   f" (its integration error, 'better than 1%'), ours by {100 * (ours / scale - 1):+.2f} %.")
    sec.statements.add(where, f"A = {a:g} A_orig: {name}", f"{_pm(ours, ours_se, digits)}{unit}",
                       f"{paper:.{digits}f}{unit}", verdict, detail)
    return z, verdict


def add_table1(sec: Section, table: pd.DataFrame) -> None:
    sec.add("### Table 1: energy balance at 2 us (N = 1250, v = 20 m/s)", "")
    balance = energy_balance_table(table)
    versus = paper_table1_comparison(balance)
    cells = []
    z_rule = ("z: (ours - paper) over the standard error of that difference, ours and the paper's together (the "
              f"paper's values are means of its {PAPER_RUNS} orientations, Sect. 2.3, each taken to scatter as ours "
              f"do); the verdict by the rule of the statements below (|z| > {SIGMAS:g}: beyond our error; within "
              f"{100 * MATERIAL_FRACTION:.0f} % of the paper's, or E_fin within its stated 1 % of E: detectable only).")
    if not versus.empty:
        sec.add(f"Ours: mean ± standard error over the orientations; ratio ours/paper; {z_rule}", "")
        rows = []
        for r in versus.itertuples():
            name = r.quantity.replace("_pJ", "").replace("W_", "")
            if name == "collision_energy":  # an input (Eq. 13), the same in every run
                rows.append([f"{r.damping_ratio:g}", name, r.runs, f"{r.ours_pJ:.2f}", f"{r.paper_pJ:.2f}",
                             f"{r.ours_over_paper:.3f}", "n/a", "input (Eq. 13)"])
                cells.append({"damping_ratio": r.damping_ratio, "quantity": r.quantity, "runs": r.runs,
                              "ours_pJ": r.ours_pJ, "ours_se_pJ": r.ours_se_pJ, "paper_pJ": r.paper_pJ, "z": math.nan,
                              "differs": False, "verdict": "input", **{c: getattr(r, c) for c in READING_COLUMNS}})
                continue
            e = PAPER_TABLE1[r.damping_ratio]["collision_energy_pJ"]
            z, verdict = _table1_verdict(sec, r.damping_ratio, name, r.ours_pJ, r.ours_se_pJ, r.runs, r.paper_pJ, e,
                                         " pJ", "Sect. 3.4, Table 1")
            rows.append([f"{r.damping_ratio:g}", name, r.runs, _pm(r.ours_pJ, r.ours_se_pJ, 2), f"{r.paper_pJ:.2f}",
                         f"{r.ours_over_paper:.3f}", _fmt(z, 2), verdict])
            cells.append({"damping_ratio": r.damping_ratio, "quantity": r.quantity, "runs": r.runs,
                          "ours_pJ": r.ours_pJ, "ours_se_pJ": r.ours_se_pJ, "paper_pJ": r.paper_pJ, "z": z,
                          "differs": bool(abs(z) > SIGMAS), "verdict": verdict,
                          **{c: getattr(r, c) for c in READING_COLUMNS}})
        sec.add(_md_table(["A/A_orig", "quantity", "runs", "ours [pJ]", "paper [pJ]", "ours/paper", "z", "verdict"],
                          rows))
        missing = [a for a in PAPER_TABLE1 if not np.isclose(versus["damping_ratio"], a).any()]
        for a in missing:
            sec.add(f"- A = {a:g} A_orig: no N = 1250, 20 m/s runs in this campaign.", "")
            sec.statements.not_compared("Sect. 3.4, Table 1", f"A = {a:g} A_orig: the energy balance at 2 us", "",
                                        "no set N = 1250, v = 20 m/s at this A")
    else:
        chosen, _ = paper_set(table, n_grains=PAPER_TABLE1_SET["n_grains"], velocity=PAPER_TABLE1_SET["velocity"])
        if chosen is None:
            sec.add("Not compared: this campaign has no set at v = 20 m/s with N within "
                    f"{100 * STAND_IN_N:.0f} % of 1250 (the paper's Table 1 is of N = 1250, 20 m/s; a set further "
                    "off dissipates in other proportions).", "")
            sec.statements.not_compared("Sect. 3.4, Table 1", "the energy balance at 2 us of N = 1250, 20 m/s", "",
                                        f"no set at 20 m/s with N within {100 * STAND_IN_N:.0f} % of 1250")
            sec.data["table1"] = cells
            return
        sec.add(f"The set N = 1250, v = 20 m/s is not in this campaign. It is stood in for by N = "
                f"{int(chosen['n_grains'])}, v = {chosen['velocity']:g} m/s (N within {100 * STAND_IN_N:.0f} %), "
                "compared as fractions of the collision energy E (each quantity / E, ours against the paper's), mean "
                f"± standard error; {z_rule}", "")
        rows = []
        for a, paper in PAPER_TABLE1.items():
            runs = select_runs(table, n_grains=chosen["n_grains"], velocity=chosen["velocity"], damping_ratio=a)
            if runs.empty:
                sec.add(f"- A = {a:g} A_orig: no runs of the set that stands in.")
                sec.statements.not_compared("Sect. 3.4, Table 1", f"A = {a:g} A_orig: the energy balance at 2 us",
                                            "", f"no set N = {int(chosen['n_grains'])}, 20 m/s at this A")
                continue
            for quantity, value in paper.items():
                if quantity == "collision_energy_pJ":
                    continue
                col = quantity.replace("_pJ", "_J")
                frac = runs[col].to_numpy(dtype=float) / runs["collision_energy_J"].to_numpy(dtype=float)
                se = float(frac.std(ddof=1) / np.sqrt(len(frac))) if len(frac) > 1 else float("nan")
                ref = value / paper["collision_energy_pJ"]
                name = quantity.replace("_pJ", "").replace("W_", "")
                _, verdict = _table1_verdict(sec, a, name, float(frac.mean()), se, len(frac), ref, 1.0, " E",
                                             f"Sect. 3.4, Table 1 (N = {int(chosen['n_grains'])} stands in)")
                rows.append([f"{a:g}", name, len(runs), _pm(float(frac.mean()), se, 4), f"{ref:.4f}",
                             f"{frac.mean() / ref:.3f}", verdict])
                cells.append({"damping_ratio": a, "quantity": quantity, "runs": len(runs),
                              "ours_fraction_of_E": float(frac.mean()), "ours_se": se, "paper_fraction_of_E": ref,
                              "verdict": verdict})
        sec.add(_md_table(["A/A_orig", "quantity", "runs", "ours / E", "paper / E", "ratio", "verdict"], rows))
    sec.data["table1"] = cells
    sec.add("Every set's balance: " + f"`{os.path.relpath(sec.fig_dir / 'table1_energy_balance.md', sec.md_root)}`.", "")
