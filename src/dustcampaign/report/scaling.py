"""The paper's scaling (Sect. 3.2): N_s (or X) against s = E / (E_sep (2N)^alpha (A/A_orig)^beta),
and fits of alpha and beta by a collapse-quality measure, with bootstrap uncertainties.

It reads a campaign table (results.campaign_table: one row per run) and nothing else; it never
touches the store, the engine or a plot.

Collapse quality (in the spirit of Houdayer & Hartmann 2004, Phys. Rev. B 70, 014418): the runs
are averaged per set (N, v, A) over orientations, giving points (s, y, sigma) with sigma the
standard error of the mean, never below one grain's share 1/(2N). The points of one (N, A) make a
curve, linear between points in log s. For every two curves of the same stratum, the squared
difference over the summed variance, (y_p - y_q)^2 / (sigma_p^2 + sigma_q^2), is averaged over
their overlap in log s; S is the overlap-weighted mean over all pairs. S is about 1 for curves that
agree within their scatter and grows as they pull apart. It is continuous in the exponents (no
jump when a point enters or leaves an overlap, which with velocity and size ratios of 2 happens at
exactly alpha = 2/3 and would pin a point-wise measure there). Exponents leaving less than
MIN_OVERLAP_FRACTION of the possible overlap are refused. The exponent is the minimiser of S; its
uncertainty is the standard deviation of the exponents fitted to bootstrap resamples of the
orientations within each set.

The paper's protocol: alpha collapses the sizes N at each damping A (stratum = A), then beta,
with alpha fixed, collapses all (N, A) curves into one (one stratum).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from ..errors import DustError

__all__ = [
    "PAPER_ALPHA",
    "PAPER_BETA",
    "ExponentFit",
    "scaling_variable",
    "curve_points",
    "collapse_quality",
    "fit_alpha",
    "fit_beta",
    "fit_scaling",
]

PAPER_ALPHA = 2.0 / 3.0  # Sect. 3.2: "the best results were achieved with alpha in the range 0.6-0.7"
PAPER_BETA = 0.8  # Fig. 8
SET_KEYS = ["n_grains", "velocity", "damping_ratio"]  # one point of a curve: the orientations averaged
MIN_OVERLAP_FRACTION = 0.3  # of the overlap the curves could have (pairwise, the shorter range)
OVERLAP_SAMPLES = 33  # points per overlap at which two curves are compared
ALPHA_BOUNDS, ALPHA_STEP = (0.0, 1.5), 0.02  # scanned range and grid step of alpha
BETA_BOUNDS, BETA_STEP = (-1.0, 3.0), 0.04


def scaling_variable(table: pd.DataFrame, alpha: float = 0.0, beta: float = 0.0) -> np.ndarray:
    """s = E / (E_sep (2N)^alpha (A/A_orig)^beta) of every row (Figs. 6-8; E_sep = N E_break)."""
    n = table["n_grains"].to_numpy(dtype=float)
    return (table["E_over_Esep"].to_numpy(dtype=float) / (2.0 * n) ** alpha
            / table["damping_ratio"].to_numpy(dtype=float) ** beta)


def curve_points(table: pd.DataFrame, quantity: str = "final_Ns") -> pd.DataFrame:
    """The table averaged over orientations per (N, v, A): mean, sigma (standard error of the mean,
    at least 1/(2N)), the number of runs, and E/E_sep."""
    need = {*SET_KEYS, "E_over_Esep", quantity}
    missing = need - set(table.columns)
    if missing:
        raise DustError(f"campaign table lacks column(s) {sorted(missing)} needed by the scaling fit")
    rows = table.dropna(subset=[quantity])
    grouped = rows.groupby(SET_KEYS, sort=True)
    points = grouped.agg(mean=(quantity, "mean"), std=(quantity, "std"), runs=(quantity, "size"),
                         E_over_Esep=("E_over_Esep", "first")).reset_index()
    sem = points["std"].fillna(0.0).to_numpy() / np.sqrt(points["runs"].to_numpy())
    points["sigma"] = np.maximum(sem, 1.0 / (2.0 * points["n_grains"].to_numpy()))
    return points.drop(columns="std")


@dataclass
class _Curves:
    """Points grouped into curves (same N and A), each sorted by E/E_sep; `stratum` of each curve."""

    log_e: list[np.ndarray]  # log(E/E_sep)
    log_scale: list[tuple[float, float]]  # (log 2N, log A) of the curve
    y: list[np.ndarray]
    sigma: list[np.ndarray]
    stratum: list[float]
    # the pairs (p[k], q[k]), p < q, that are compared: same stratum, at least two points each (set by from_points)
    p: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=int))
    q: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=int))

    @classmethod
    def from_points(cls, points: pd.DataFrame, stratify_by_damping: bool) -> _Curves:
        curves = cls([], [], [], [], [])
        for (n, a), curve in points.groupby(["n_grains", "damping_ratio"], sort=True):
            curve = curve.sort_values("E_over_Esep")
            curves.log_e.append(np.log(curve["E_over_Esep"].to_numpy(dtype=float)))
            curves.log_scale.append((float(np.log(2.0 * n)), float(np.log(a))))
            curves.y.append(curve["mean"].to_numpy(dtype=float))
            curves.sigma.append(curve["sigma"].to_numpy(dtype=float))
            curves.stratum.append(float(a) if stratify_by_damping else 0.0)
        pairs = [(p, q) for p in range(len(curves.y)) for q in range(p + 1, len(curves.y))
                 if curves.stratum[q] == curves.stratum[p] and len(curves.y[p]) >= 2 and len(curves.y[q]) >= 2]
        curves.p = np.array([p for p, _ in pairs], dtype=int)
        curves.q = np.array([q for _, q in pairs], dtype=int)
        return curves

    def quality(self, alpha: float, beta: float) -> tuple[float, float, float]:
        """(S, summed overlap, summed possible overlap) at the exponents (alpha, beta); lengths in log s."""
        log_s = [le - alpha * ln - beta * la for le, (ln, la) in zip(self.log_e, self.log_scale, strict=True)]
        p, q = self.p, self.q
        first = np.array([s[0] for s in log_s])
        last = np.array([s[-1] for s in log_s])
        lo, hi = np.maximum(first[p], first[q]), np.minimum(last[p], last[q])
        # every pair sampled at OVERLAP_SAMPLES points of its overlap (pairs without one are dropped below);
        # each curve interpolated once for all the pairs it is in
        u = np.linspace(lo, hi, OVERLAP_SAMPLES, axis=-1)
        y_p, y_q, var_p, var_q = (np.empty_like(u) for _ in range(4))
        for c in np.union1d(p, q):
            for rows, y_at, var_at in ((p == c, y_p, var_p), (q == c, y_q, var_q)):
                if rows.any():
                    y_at[rows] = np.interp(u[rows], log_s[c], self.y[c])
                    var_at[rows] = np.interp(u[rows], log_s[c], self.sigma[c] ** 2)
        live = hi > lo
        width = (hi - lo)[live]
        overlap = float(np.sum(width))
        possible = float(np.sum(np.minimum(last[p] - first[p], last[q] - first[q])))
        if overlap == 0.0:
            return np.inf, 0.0, possible
        weighted = float(np.sum(width * np.mean((y_p - y_q)[live] ** 2 / (var_p + var_q)[live], axis=1)))
        return weighted / overlap, overlap, possible


def collapse_quality(points: pd.DataFrame, alpha: float, beta: float = 0.0, stratify_by_damping: bool = True) -> float:
    """S of the curve points (see the module docstring) at the exponents (alpha, beta); inf when no
    two curves overlap."""
    return _Curves.from_points(points, stratify_by_damping).quality(alpha, beta)[0]


@dataclass
class ExponentFit:
    """One fitted exponent: value, bootstrap standard error and 16-84 % interval, the quality S at
    the minimum, the fraction of the possible overlap the curves have there, the number of curves,
    and the scan S(exponent) for plots."""

    name: str
    value: float
    stderr: float
    interval: tuple[float, float]
    quality: float
    overlap_fraction: float
    n_curves: int
    bootstrap: np.ndarray = field(repr=False)
    scan_x: np.ndarray = field(repr=False)
    scan_quality: np.ndarray = field(repr=False)

    def as_dict(self) -> dict:
        return {"name": self.name, "value": self.value, "stderr": self.stderr, "interval": list(self.interval),
                "quality": self.quality, "overlap_fraction": self.overlap_fraction, "n_curves": self.n_curves,
                "bootstrap_samples": int(len(self.bootstrap))}


def _minimise(objective, bounds: tuple[float, float], step: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Grid scan at `step`, then Brent's method in the bracket around the best grid point."""
    grid = np.arange(bounds[0], bounds[1] + 0.5 * step, step)
    values = np.array([objective(g) for g in grid])
    if not np.isfinite(values).any():
        raise DustError("scaling fit: no exponent in the scanned range makes two curves overlap; the campaign "
                        "needs sizes N (or dampings A) whose E/E_sep ranges overlap after scaling")
    k = int(np.nanargmin(np.where(np.isfinite(values), values, np.nan)))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = grid[k]
    if hi > lo:
        res = minimize_scalar(objective, bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
        if res.fun <= values[k]:
            best = float(res.x)
    return float(best), grid, values


def _fit_one(points: pd.DataFrame, name: str, stratify: bool, fixed: dict, bounds: tuple[float, float],
             step: float) -> tuple[float, float, float, int, np.ndarray, np.ndarray]:
    """(exponent, S there, overlap fraction there, number of curves, scan grid, S on the grid)."""
    curves = _Curves.from_points(points, stratify)
    if len(curves.y) < 2:
        raise DustError(f"scaling fit of {name}: needs at least two curves (sizes N, or dampings A for beta); "
                        f"the table has {len(curves.y)}")

    def objective(x: float) -> float:
        s, overlap, possible = curves.quality(**{name: x}, **fixed)
        return s if overlap >= MIN_OVERLAP_FRACTION * possible else np.inf

    value, grid, values = _minimise(objective, bounds, step)
    s, overlap, possible = curves.quality(**{name: value}, **fixed)
    return value, s, overlap / possible, len(curves.y), grid, values


def _bootstrap_tables(table: pd.DataFrame, samples: int, seed: int):
    """Tables with the orientations resampled (with replacement) within each set (N, v, A)."""
    rng = np.random.default_rng(seed)
    groups = [idx for idx in table.groupby(SET_KEYS, sort=True).indices.values()]
    for _ in range(samples):
        picks = np.concatenate([rng.choice(idx, size=len(idx), replace=True) for idx in groups])
        yield table.iloc[picks]


def _exponent_fit(table, quantity, name, stratify, fixed_of, bounds, step, samples, seed) -> ExponentFit:
    points = curve_points(table, quantity)
    value, s, overlap_fraction, n_curves, grid, values = _fit_one(points, name, stratify, fixed_of(table), bounds, step)
    boot = []
    for sample in _bootstrap_tables(table, samples, seed):
        try:
            boot.append(_fit_one(curve_points(sample, quantity), name, stratify, fixed_of(sample), bounds, step)[0])
        except DustError:
            continue
    boot_arr = np.array(boot)
    stderr = float(boot_arr.std(ddof=1)) if len(boot_arr) > 1 else float("nan")
    interval = tuple(float(v) for v in np.percentile(boot_arr, [16, 84])) if len(boot_arr) else (np.nan, np.nan)
    return ExponentFit(name, value, stderr, interval, s, overlap_fraction, n_curves, boot_arr, grid, values)


def fit_alpha(table: pd.DataFrame, quantity: str = "final_Ns", bounds: tuple[float, float] = ALPHA_BOUNDS,
              step: float = ALPHA_STEP, samples: int = 200, seed: int = 0) -> ExponentFit:
    """alpha that collapses the curves of different N at each damping A (Fig. 7), beta = 0."""
    return _exponent_fit(table, quantity, "alpha", True, lambda t: {"beta": 0.0}, bounds, step, samples, seed)


def fit_beta(table: pd.DataFrame, alpha: float | None = None, quantity: str = "final_Ns",
             bounds: tuple[float, float] = BETA_BOUNDS, step: float = BETA_STEP, samples: int = 200,
             seed: int = 0) -> ExponentFit:
    """beta that collapses all (N, A) curves at a given alpha (Fig. 8). With alpha None, alpha is
    fitted first on each table (and each bootstrap sample), so the uncertainty of beta includes
    that of alpha."""
    if alpha is None:
        def fixed_of(t):
            points = curve_points(t, quantity)
            return {"alpha": _fit_one(points, "alpha", True, {"beta": 0.0}, ALPHA_BOUNDS, ALPHA_STEP)[0]}
    else:
        def fixed_of(t):
            return {"alpha": alpha}
    return _exponent_fit(table, quantity, "beta", False, fixed_of, bounds, step, samples, seed)


def fit_scaling(table: pd.DataFrame, quantity: str = "final_Ns", samples: int = 200,
                seed: int = 0) -> dict[str, ExponentFit]:
    """alpha (collapse of N at each A), then beta at the fitted alpha and at the paper's 2/3; beta
    only when the table has more than one damping."""
    alpha = fit_alpha(table, quantity, samples=samples, seed=seed)
    result = {"alpha": alpha}
    if table["damping_ratio"].nunique() > 1:
        result["beta"] = fit_beta(table, None, quantity, samples=samples, seed=seed)
        result["beta_at_paper_alpha"] = fit_beta(table, PAPER_ALPHA, quantity, samples=samples, seed=seed)
    return result
