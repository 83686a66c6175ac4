"""One campaign's section of the report (`Section`: its Markdown lines, its numbers for report.json, its verdict
lines) and what every claim's unit reads the run records with: a set's label and keys, the paper's set or the
one that stands in for it, a run's thermo columns by time and its frame series at a time, and the panel
of a figure for a set the campaign lacks.

It computes no physics; it selects and reads.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.energy import CHANNELS
from ..channels import BY_KEY
from .mass_ratio import has_two_sizes
from .scaling import SET_KEYS
from .statements import Statements, number_verdict
from .text import plus_minus as _pm

__all__ = ["Section", "STAND_IN_N", "SNAPSHOT_TIMES_US", "AXIS_SYMBOLS", "AXIS_UNITS", "set_label", "set_keys",
           "equal_sizes", "paper_set", "select_runs", "thermo_of", "channel_columns", "series_at", "paper_panels",
           "empty_panel"]

STAND_IN_N = 0.1  # a set of the paper's v and A, and N within this fraction of the paper's N, stands in for its set
# when the paper's snapshots suggest its Sect. 3.1 numbers are read: Figs. 3-5 end at 3 us, where "the collision is
# terminated"; and 2 us, the snapshot of Figs. 2-5 nearest the peak of N_s (Fig. 9: 1.5-2.5 us)
SNAPSHOT_TIMES_US = (2.0, 3.0)
_US = 1e6
AXIS_SYMBOLS = {"n_grains": "N", "velocity": "v", "damping_ratio": "A"}
AXIS_UNITS = {"n_grains": "", "velocity": " m/s", "damping_ratio": " A_orig"}


def set_label(n, v, a) -> str:
    return f"N = {int(n)}, v = {v:g} m/s, A = {a:g} A_orig"


def set_keys(table: pd.DataFrame) -> list[str]:
    """The keys of one set (the orientations averaged): N, v, A, and for a campaign of two sizes also N_p, so
    that each (N_t, N_p) stays apart (N is then the target's)."""
    return ["n_grains", "projectile_grains", "velocity", "damping_ratio"] if has_two_sizes(table) else SET_KEYS


def equal_sizes(table: pd.DataFrame) -> pd.DataFrame:
    """The runs of equal sizes (N_p = N_t), on which the paper's statements are judged: all of an equal-size
    campaign's."""
    return table[table["projectile_grains"] == table["n_grains"]] if has_two_sizes(table) else table


def paper_set(table: pd.DataFrame, **wanted) -> tuple[dict | None, bool]:
    """The set of `table` (its N, v, A values for the keys in `wanted`) equal to `wanted`, else the one that may
    stand in for it: every value but N the same and N within STAND_IN_N of the wanted N (the nearest such);
    (None, False) when there is neither. Second: exact? A set further off is no comparison with the paper's."""
    keys = list(wanted)
    cand = table[keys].drop_duplicates()
    for k in keys:
        if k != "n_grains":
            cand = cand[np.isclose(cand[k].to_numpy(dtype=float), wanted[k])]
    if cand.empty:
        return None, False
    if "n_grains" not in wanted:
        return {k: cand.iloc[0][k].item() for k in keys}, True
    off = np.abs(cand["n_grains"].to_numpy(dtype=float) / wanted["n_grains"] - 1.0)
    i = int(np.argmin(off))
    if off[i] > STAND_IN_N:
        return None, False
    return {k: cand.iloc[i][k].item() for k in keys}, bool(off[i] == 0.0)


def select_runs(table: pd.DataFrame, **values) -> pd.DataFrame:
    mask = np.ones(len(table), bool)
    for k, v in values.items():
        mask &= np.isclose(table[k].to_numpy(dtype=float), v)
    return table[mask]


def thermo_of(record: dict, columns: list[str] | None = None) -> dict[str, np.ndarray]:
    """The record's thermo columns (all, or `columns` and Time), by time, strictly increasing (the newest of
    equal times kept); a value the record rounded away as non-finite (None) is NaN."""
    th = record["thermo"]
    t = np.asarray(th["Time"], dtype=float)
    order = np.argsort(t, kind="stable")
    t = t[order]
    keep = np.concatenate([np.diff(t) > 0, [True]]) if len(t) else np.zeros(0, bool)
    names = th if columns is None else ["Time", *(c for c in columns if c in th)]
    return {k: np.asarray(th[k], dtype=float)[order][keep] for k in names}


def channel_columns(record: dict) -> dict[str, str]:
    names = (record["summary"].get("channel_names") or {}).get("thermo") or {}
    return {c: names.get(c, BY_KEY[c].engine) for c in CHANNELS}


class Section:
    """Markdown lines, numbers for report.json and the plain differences of one campaign."""

    def __init__(self, name: str, fig_dir: Path, md_root: Path) -> None:
        self.name, self.fig_dir, self.md_root = name, fig_dir, md_root
        self.lines: list[str] = []
        self.data: dict = {"campaign": name}
        self.differences: list[str] = []  # material differences that are no statement of the paper's
        self.statements = Statements()
        self.figures: list[Path] = []

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def number(self, where: str, claim: str, ours: float, se: float | None, paper: float | tuple[float, float],
               paper_text: str | None = None, unit: str = "", digits: int = 3, accuracy: float | None = None,
               rounding: float = 0.0, detail: str = "") -> str:
        """Judge our value ± se against the paper's (statements.number_verdict) and record the verdict line;
        returns the verdict."""
        verdict = number_verdict(ours, se, paper, accuracy, rounding)
        ours_text = (_pm(ours, se, digits) if se is not None and math.isfinite(se) else f"{ours:.{digits}f}") + unit
        if paper_text is None:
            paper_text = f"{paper:.{digits}f}{unit}" if not isinstance(paper, tuple) else f"{paper[0]:g}-{paper[1]:g}"
        return self.statements.add(where, claim, ours_text, paper_text, verdict, detail)

    def figure(self, path: Path, caption: str) -> None:
        self.figures.append(path)
        self.add(f"![{caption}]({os.path.relpath(path, self.md_root)})", "")


def series_at(series: dict, key: str, t_us: float) -> float:
    """`key` (Ns, X, N1) of a run's frame series at its first frame at or after t_us from its first frame; a run
    that ended sooner (stopped early, or at its duration) keeps its last value."""
    t = (np.asarray(series["time"], dtype=float) - series["time"][0]) * _US
    k = min(int(np.searchsorted(t, t_us - 1e-6)), len(t) - 1)
    return float(series[key][k])


def paper_panels(table: pd.DataFrame, sets) -> list[tuple[dict, pd.DataFrame]]:
    """For each (panel, N, v, A) of `sets` (a figure's panels of the paper's sets): ({"panel", "wanted": its
    (N, v, A), "chosen": the set of `table` that is it or stands in for it (paper_set; None when there is none,
    or it has no runs), "exact": whether it is that set, "label": the chosen set's}, the chosen set's runs)."""
    out = []
    for panel, n, v, a in sets:
        chosen, exact = paper_set(table, n_grains=n, velocity=v, damping_ratio=a)
        runs = select_runs(table, **chosen) if chosen else table.iloc[:0]
        entry = {"panel": panel, "wanted": (n, v, a), "chosen": chosen if not runs.empty else None, "exact": exact}
        if entry["chosen"] is not None:
            entry["label"] = set_label(chosen["n_grains"], chosen["velocity"], chosen["damping_ratio"])
        out.append((entry, runs))
    return out


def empty_panel(ax, text: str) -> None:
    """A panel whose set the campaign lacks: the text alone, without axes that would read as data."""
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=8)
    ax.set_axis_off()
