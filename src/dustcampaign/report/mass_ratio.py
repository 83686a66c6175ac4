"""A campaign of two sizes from its table: the outcome map (velocity against mass ratio, the majority class
of each cell and its share), the target's mass gain or loss per mass ratio and velocity, and whether a
scaling variable collapses the unequal runs onto the equal ones (the fit of alpha with its bootstrap and
jackknife errors, as report.scaling does for the paper's sizes).

It reads a campaign table (results.campaign_table, with the columns of model.pair and
analysis.mass_transfer) and nothing else; the figures are drawn by report.figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
import pandas as pd

from ..analysis.mass_transfer import CLASSES
from ..errors import DustError
from ..model.pair import SCALING_SIZES, ScalingSize
from .paper_values import PAPER_ALPHA
from .scaling import ExponentFit, alpha_only, collapse_quality, curve_points, fit_alpha, jackknife_scaling

__all__ = ["has_two_sizes", "outcome_map", "mass_change", "CollapseFit", "collapse_onto_equal", "collapse_table"]

CELL_KEYS = ["n_grains", "damping_ratio", "mass_ratio", "velocity"]  # one cell of the map


def has_two_sizes(table: pd.DataFrame) -> bool:
    """Whether any run of the table has a projectile of another size than its target."""
    return "projectile_grains" in table.columns and bool((table["projectile_grains"] != table["n_grains"]).any())


def _classified(table: pd.DataFrame) -> pd.DataFrame:
    missing = {*CELL_KEYS, "outcome_class"} - set(table.columns)
    if missing:
        raise DustError(f"campaign table lacks column(s) {sorted(missing)} needed by the outcome map")
    return table[table["outcome_class"].notna()]


def outcome_map(table: pd.DataFrame) -> pd.DataFrame:
    """One row per cell (target N, A, mass ratio N_p/N_t, v): its runs, the count of every class (CLASSES),
    the majority class and its share of the cell's runs. A tie goes to the class listed first in CLASSES
    (sticking before bouncing ... before fragmentation). Runs without a class (no home aggregates) are left out."""
    rows = []
    for keys, cell in _classified(table).groupby(CELL_KEYS, sort=True):
        counts = {c: int((cell["outcome_class"] == c).sum()) for c in CLASSES}
        majority = max(CLASSES, key=lambda c: (counts[c], -CLASSES.index(c)))
        rows.append({**dict(zip(CELL_KEYS, keys, strict=True)), "runs": len(cell), **counts, "majority": majority,
                     "share": counts[majority] / len(cell)})
    return pd.DataFrame(rows, columns=[*CELL_KEYS, "runs", *CLASSES, "majority", "share"])


def mass_change(table: pd.DataFrame) -> pd.DataFrame:
    """Per cell (target N, A, mass ratio, v): the mean over orientations of the target's mass change G / M_t
    (analysis.mass_transfer: the remnant's mass minus the target's, over the target's; > 0 a gain), its
    standard error (NaN for one run), and the mean transferred and lost masses over the projectile's and the
    target's mass."""
    data = _classified(table).dropna(subset=["target_mass_change"]).copy()
    # M_t = M_L,t + lost = (M_L - M_L,p) + lost; M_p = M_t N_p / N_t
    target = data["remnant_mass_kg"] - data["transferred_mass_kg"] + data["target_mass_lost_kg"]
    data["transferred_share"] = data["transferred_mass_kg"] / (target * data["mass_ratio"])
    data["lost_share"] = data["target_mass_lost_kg"] / target
    groups = data.groupby(CELL_KEYS, sort=True)
    out = groups["target_mass_change"].agg(["mean", "sem", "size"]).rename(
        columns={"mean": "mass_change", "sem": "mass_change_se", "size": "runs"})
    out["transferred_share"] = groups["transferred_share"].mean()
    out["lost_share"] = groups["lost_share"].mean()
    return out.reset_index()


@dataclass
class CollapseFit:
    """alpha that collapses the curves of every (N_t, N_p) at each A for one choice of the N in N^alpha
    (model.pair.scaling_grains), with its bootstrap and jackknife errors over the orientations; the quality S
    at the fit and at the paper's 2/3; and per mass ratio the S of that ratio's curve with the equal-size
    curves alone, at the fitted alpha (about 1: within their scatter of the equal runs)."""

    size: ScalingSize
    fit: ExponentFit | None
    jackknife_stderr: float
    quality_at_paper_alpha: float
    quality_per_ratio: dict[float, float]
    problem: str = ""  # why alpha could not be fitted, when fit is None

    def as_dict(self) -> dict:
        out = {"size": self.size, "problem": self.problem, "jackknife_stderr": self.jackknife_stderr,
               "quality_at_paper_alpha": self.quality_at_paper_alpha,
               "quality_per_ratio": {f"{k:g}": v for k, v in self.quality_per_ratio.items()}}
        if self.fit is not None:
            out["alpha"] = self.fit.as_dict()
        return out


def collapse_onto_equal(table: pd.DataFrame, quantity: str = "final_Ns", size: ScalingSize = "total",
                        samples: int = 200, seed: int = 0, jackknife: bool = True) -> CollapseFit:
    """The collapse of the table's curves (equal and unequal sizes together) under s = E / (E_sep N^alpha),
    N = scaling_grains(N_t, N_p, size). With one target size, as in campaigns/mass_ratio.yaml, the two choices
    of N are nearly degenerate (the curves' log N nearly proportional, so each finds its own alpha); equal-size
    runs of other sizes (the paper's, at the same damping), whose N is 2N under both, tell them apart: add them
    to the table."""
    if size not in SCALING_SIZES:
        raise DustError(f"scaling size {size!r} is not one of {SCALING_SIZES}")
    equal = table[table["projectile_grains"] == table["n_grains"]]
    if equal.empty:
        raise DustError("collapse onto the equal sizes: the table holds no run of equal sizes")
    points = curve_points(table, quantity, size)
    paper_quality = collapse_quality(points, PAPER_ALPHA)
    try:
        fit = fit_alpha(table, quantity, samples=samples, seed=seed, size=size)
    except DustError as exc:
        return CollapseFit(size, None, float("nan"), paper_quality, {}, str(exc))
    per_ratio = {}
    for ratio in sorted(set(table["mass_ratio"]) - {1.0}):
        pair = pd.concat([equal, table[table["mass_ratio"] == ratio]])
        per_ratio[float(ratio)] = collapse_quality(curve_points(pair, quantity, size), fit.value)
    stderr = float("nan")
    if jackknife:
        try:
            stderr = jackknife_scaling(table, quantity, fits=partial(alpha_only, size=size)).get("alpha", {}).get("stderr", float("nan"))
        except DustError:
            pass
    return CollapseFit(size, fit, stderr, paper_quality, per_ratio)


def collapse_table(fits: list[CollapseFit]) -> pd.DataFrame:
    """The fits side by side: size, alpha, its errors, S at the fit and at 2/3, the worst ratio's S."""
    rows = []
    for f in fits:
        rows.append({"N in N^alpha": f.size, "alpha": f.fit.value if f.fit else np.nan,
                     "bootstrap_se": f.fit.stderr if f.fit else np.nan, "jackknife_se": f.jackknife_stderr,
                     "S_fit": f.fit.quality if f.fit else np.nan, "S_at_2/3": f.quality_at_paper_alpha,
                     "worst_ratio_S": max(f.quality_per_ratio.values(), default=np.nan), "problem": f.problem})
    return pd.DataFrame(rows)
