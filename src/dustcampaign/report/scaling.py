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
orientations: each resample draws the campaign's orientation seeds with replacement and takes, in
every set, the runs of the drawn seeds. An orientation is one collision geometry (the same
aggregates, the same rotation) in every set, so the sets' means are correlated through it and the
resampled unit is the orientation, not the run (a bootstrap within each set, drawn independently per
set, would treat them as independent). A table without orientation seeds is resampled within each set.

The paper's protocol: alpha collapses the sizes N at each damping A (stratum = A), then beta,
with alpha fixed, collapses all (N, A) curves into one (one stratum).

A table of two sizes (a `projectile_grains` column, model.pair) has a curve per (N_t, N_p, A) and a set
per (N_t, N_p, v, A); 2N becomes the N of model.pair.scaling_grains (`size`: N_t + N_p by default, or twice
the smaller aggregate's), and one grain's share 1/(N_t + N_p). For equal sizes all of it is the above.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar

from ..errors import DustError
from ..model.pair import ScalingSize, scaling_grains
from .paper_values import PAPER_ALPHA

__all__ = [
    "ExponentFit",
    "scaling_variable",
    "curve_points",
    "collapse_quality",
    "fit_alpha",
    "fit_beta",
    "fit_scaling",
    "fits_at_paper_alpha",
    "alpha_only",
    "jackknife_scaling",
]

SET_KEYS = ["n_grains", "velocity", "damping_ratio"]  # one point of a curve: the orientations averaged
PROJECTILE = "projectile_grains"  # a table of two sizes: its sets are (N_t, N_p, v, A)
ORIENTATION = "orientation_seed"  # the bootstrap's and the jackknife's unit
MIN_OVERLAP_FRACTION = 0.3  # of the overlap the curves could have (pairwise, the shorter range)
OVERLAP_SAMPLES = 33  # points per overlap at which two curves are compared
ALPHA_BOUNDS, ALPHA_STEP = (0.0, 1.5), 0.02  # scanned range and grid step of alpha
BETA_BOUNDS, BETA_STEP = (-1.0, 3.0), 0.04


def _projectiles(table: pd.DataFrame) -> np.ndarray:
    """N_p of every row: the projectile_grains column, else (equal sizes) n_grains."""
    return table[PROJECTILE if PROJECTILE in table.columns else "n_grains"].to_numpy()


def _scale(n: np.ndarray, n_p: np.ndarray, size: ScalingSize) -> np.ndarray:
    """The N of N^alpha per row (model.pair.scaling_grains): 2N for equal sizes."""
    return np.array([scaling_grains(int(a), int(b), size) for a, b in zip(n, n_p, strict=True)], dtype=float)


def scaling_variable(table: pd.DataFrame, alpha: float = 0.0, beta: float = 0.0,
                     size: ScalingSize = "total") -> np.ndarray:
    """s = E / (E_sep (2N)^alpha (A/A_orig)^beta) of every row (Figs. 6-8; E_sep = N E_break); for two
    sizes 2N is model.pair.scaling_grains of `size`."""
    n = _scale(table["n_grains"].to_numpy(), _projectiles(table), size)
    return (table["E_over_Esep"].to_numpy(dtype=float) / n ** alpha
            / table["damping_ratio"].to_numpy(dtype=float) ** beta)


def _check_columns(table: pd.DataFrame, quantity: str) -> None:
    missing = {*SET_KEYS, "E_over_Esep", quantity} - set(table.columns)
    if missing:
        raise DustError(f"campaign table lacks column(s) {sorted(missing)} needed by the scaling fit")


@dataclass
class _Points:
    """Curve points as arrays, one entry per set (N, v, A) that has a value (see curve_points)."""

    n_grains: np.ndarray
    velocity: np.ndarray
    damping: np.ndarray
    e_over_esep: np.ndarray
    mean: np.ndarray
    sigma: np.ndarray
    runs: np.ndarray
    projectile: np.ndarray  # N_p (N_t for equal sizes)
    scale: np.ndarray  # the N of N^alpha (2N for equal sizes)

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame({"n_grains": self.n_grains, "velocity": self.velocity, "damping_ratio": self.damping,
                             "mean": self.mean, "runs": self.runs, "E_over_Esep": self.e_over_esep,
                             "sigma": self.sigma, PROJECTILE: self.projectile, "scaling_grains": self.scale})


class _Sets:
    """A table's runs grouped by set (N, v, A), the sets in sorted order: each set's keys, the table
    positions of its runs, and the quantity of every run; with orientation seeds, each set's
    positions per seed. The bootstrap resamples the positions (see the module docstring)."""

    def __init__(self, table: pd.DataFrame, quantity: str, size: ScalingSize = "total"):
        _check_columns(table, quantity)
        keys = [*SET_KEYS, PROJECTILE] if PROJECTILE in table.columns else SET_KEYS
        self.rows = list(table.groupby(keys, sort=True).indices.values())
        first = np.array([idx[0] for idx in self.rows], dtype=int)
        self.keys = {c: table[c].to_numpy()[first] for c in (*SET_KEYS, "E_over_Esep")}
        self.keys["projectile"] = _projectiles(table)[first]
        self.keys["scale"] = _scale(self.keys["n_grains"], self.keys["projectile"], size)
        self.keys["grains"] = self.keys["n_grains"] + self.keys["projectile"]  # N_t + N_p, 2N for equal sizes
        self.values = table[quantity].to_numpy(dtype=float)
        self.seeds = self.by_seed = None
        if ORIENTATION in table.columns:
            seed_of = table[ORIENTATION].to_numpy()
            self.seeds = np.unique(seed_of)
            self.by_seed = [{s: idx[seed_of[idx] == s] for s in np.unique(seed_of[idx])} for idx in self.rows]

    def points(self, picks: list[np.ndarray] | None = None) -> _Points:
        """The runs at `picks` (default: every run) averaged per set: mean, sigma = standard error of
        the mean but at least one grain's share 1/(2N) (1/(N_t + N_p)); runs without a value are left out,
        and so are sets with none."""
        picks = self.rows if picks is None else picks
        mean, sigma, runs, kept = [], [], [], []
        for k, idx in enumerate(picks):
            values = self.values[idx]
            values = values[np.isfinite(values)]
            if len(values) == 0:
                continue
            sem = values.std(ddof=1) / np.sqrt(len(values)) if len(values) > 1 else 0.0
            mean.append(values.mean())
            sigma.append(max(sem, 1.0 / float(self.keys["grains"][k])))
            runs.append(len(values))
            kept.append(k)
        keys = {c: v[kept] for c, v in self.keys.items()}
        return _Points(keys["n_grains"], keys["velocity"], keys["damping_ratio"], keys["E_over_Esep"],
                       np.array(mean, dtype=float), np.array(sigma, dtype=float), np.array(runs, dtype=int),
                       keys["projectile"], keys["scale"])

    def resamples(self, samples: int, seed: int):
        """`samples` bootstrap resamples: the orientation seeds drawn with replacement (as many as there
        are), and in every set the runs of the drawn seeds (a set that has none of them is left out of
        that resample); without seeds, the runs drawn with replacement within each set."""
        rng = np.random.default_rng(seed)
        empty = np.zeros(0, dtype=int)
        for _ in range(samples):
            if self.seeds is None:
                yield self.points([rng.choice(idx, size=len(idx), replace=True) for idx in self.rows])
                continue
            drawn = rng.choice(self.seeds, size=len(self.seeds), replace=True)
            yield self.points([np.concatenate([runs[s] for s in drawn if s in runs] or [empty])
                               for runs in self.by_seed])


def curve_points(table: pd.DataFrame, quantity: str = "final_Ns", size: ScalingSize = "total") -> pd.DataFrame:
    """The table averaged over orientations per (N, v, A) (two sizes: (N_t, N_p, v, A)): mean, sigma
    (standard error of the mean, at least 1/(2N)), the number of runs, E/E_sep, N_p and the N of N^alpha."""
    return _Sets(table, quantity, size).points().frame()


@dataclass
class _Curves:
    """Points grouped into curves (same N and A), each sorted by E/E_sep; `stratum` of each curve."""

    log_e: list[np.ndarray]  # log(E/E_sep)
    log_scale: np.ndarray  # (curves, 2): (log 2N, log A) of each curve (2N: the N of N^alpha)
    y: list[np.ndarray]
    sigma: list[np.ndarray]
    # the pairs (p[k], q[k]), p < q, that are compared: same stratum, at least two points each
    p: np.ndarray
    q: np.ndarray

    @classmethod
    def from_points(cls, points: _Points, stratify_by_damping: bool) -> _Curves:
        # by N (N_t, then N_p), then A, then E
        order = np.lexsort((points.e_over_esep, points.damping, points.projectile, points.n_grains))
        n, a = points.n_grains[order].astype(float), points.damping[order].astype(float)
        n_p, scale = points.projectile[order].astype(float), points.scale[order].astype(float)
        e, y, sigma = points.e_over_esep[order].astype(float), points.mean[order], points.sigma[order]
        starts = np.flatnonzero(np.r_[True, (np.diff(n) != 0) | (np.diff(n_p) != 0) | (np.diff(a) != 0)])
        curves = [np.arange(s, t) for s, t in zip(starts, np.r_[starts[1:], len(n)], strict=True)]
        stratum = [a[c[0]] if stratify_by_damping else 0.0 for c in curves]
        pairs = [(p, q) for p in range(len(curves)) for q in range(p + 1, len(curves))
                 if stratum[q] == stratum[p] and len(curves[p]) >= 2 and len(curves[q]) >= 2]
        return cls([np.log(e[c]) for c in curves],
                   np.array([(np.log(scale[c[0]]), np.log(a[c[0]])) for c in curves]).reshape(-1, 2),
                   [y[c] for c in curves], [sigma[c] for c in curves],
                   np.array([p for p, _ in pairs], dtype=int), np.array([q for _, q in pairs], dtype=int))

    def quality(self, alpha, beta) -> tuple[np.ndarray, np.ndarray, float]:
        """(S, summed overlap, summed possible overlap) at exponents (alpha, beta), lengths in log s;
        alpha and beta are numbers or arrays of one shape (a scan), S and the overlap arrays of it."""
        alpha, beta = np.broadcast_arrays(np.atleast_1d(np.asarray(alpha, dtype=float)),
                                          np.atleast_1d(np.asarray(beta, dtype=float)))
        # log s = log(E/E_sep) - shift, shift = alpha log 2N + beta log A: (exponents, curves)
        shift = np.outer(alpha, self.log_scale[:, 0]) + np.outer(beta, self.log_scale[:, 1])
        p, q = self.p, self.q
        first = np.array([le[0] for le in self.log_e]) - shift
        last = np.array([le[-1] for le in self.log_e]) - shift
        lo, hi = np.maximum(first[:, p], first[:, q]), np.minimum(last[:, p], last[:, q])
        # every pair sampled at OVERLAP_SAMPLES points of its overlap (pairs without one weigh 0);
        # a curve is interpolated once, at the points of all its pairs and exponents
        u = np.linspace(lo, hi, OVERLAP_SAMPLES, axis=-1)
        y_p, y_q, var_p, var_q = (np.empty_like(u) for _ in range(4))
        for c in np.union1d(p, q):
            for rows, y_at, var_at in ((p == c, y_p, var_p), (q == c, y_q, var_q)):
                if rows.any():
                    at = u[:, rows] + shift[:, c, None, None]  # the overlap's log s as log(E/E_sep) of curve c
                    y_at[:, rows] = np.interp(at, self.log_e[c], self.y[c])
                    var_at[:, rows] = np.interp(at, self.log_e[c], self.sigma[c] ** 2)
        width = np.where(hi > lo, hi - lo, 0.0)
        overlap = width.sum(axis=1)
        # a curve's length in log s does not depend on the exponents
        length = np.array([le[-1] - le[0] for le in self.log_e])
        possible = float(np.sum(np.minimum(length[p], length[q])))
        weighted = np.sum(width * np.mean((y_p - y_q) ** 2 / (var_p + var_q), axis=-1), axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            s = np.where(overlap > 0.0, weighted / overlap, np.inf)
        return s, overlap, possible


def collapse_quality(points: pd.DataFrame, alpha: float, beta: float = 0.0, stratify_by_damping: bool = True) -> float:
    """S of the curve points (a curve_points table; see the module docstring) at the exponents
    (alpha, beta); inf when no two curves overlap."""
    columns = ("n_grains", "velocity", "damping_ratio", "E_over_Esep", "mean", "sigma", "runs")
    n = points["n_grains"].to_numpy()
    n_p = points[PROJECTILE].to_numpy() if PROJECTILE in points.columns else n
    scale = points["scaling_grains"].to_numpy() if "scaling_grains" in points.columns else 2.0 * n
    arrays = _Points(*(points[c].to_numpy() for c in columns), n_p, scale)
    return float(_Curves.from_points(arrays, stratify_by_damping).quality(alpha, beta)[0][0])


@dataclass
class ExponentFit:
    """One fitted exponent: value, bootstrap standard error and 16-84 % interval, the quality S at
    the minimum, the fraction of the possible overlap the curves have there, the number of curves,
    and the scan S(exponent) for plots. `per_sample`: the exponent of each bootstrap resample, NaN
    where that resample could not be fitted; `bootstrap` the finite ones."""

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
    per_sample: np.ndarray = field(repr=False)

    def as_dict(self) -> dict:
        return {"name": self.name, "value": self.value, "stderr": self.stderr, "interval": list(self.interval),
                "quality": self.quality, "overlap_fraction": self.overlap_fraction, "n_curves": self.n_curves,
                "bootstrap_samples": int(len(self.bootstrap))}


def _minimise(objective, bounds: tuple[float, float], step: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Grid scan at `step` (the objective takes the whole grid at once), then Brent's method in the
    bracket around the best grid point."""
    grid = np.arange(bounds[0], bounds[1] + 0.5 * step, step)
    values = objective(grid)
    if not np.isfinite(values).any():
        raise DustError("scaling fit: no exponent in the scanned range makes two curves overlap; the campaign "
                        "needs sizes N (or dampings A) whose E/E_sep ranges overlap after scaling")
    k = int(np.nanargmin(np.where(np.isfinite(values), values, np.nan)))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = grid[k]
    if hi > lo:
        res = minimize_scalar(lambda x: float(objective(x)[0]), bounds=(lo, hi), method="bounded",
                              options={"xatol": 1e-4})
        if res.fun <= values[k]:
            best = float(res.x)
    return float(best), grid, values


def _fit_one(points: _Points, name: str, stratify: bool, fixed: dict, bounds: tuple[float, float],
             step: float) -> tuple[float, float, float, int, np.ndarray, np.ndarray]:
    """(exponent, S there, overlap fraction there, number of curves, scan grid, S on the grid)."""
    curves = _Curves.from_points(points, stratify)
    if len(curves.y) < 2:
        raise DustError(f"scaling fit of {name}: needs at least two curves (sizes N, or dampings A for beta); "
                        f"the table has {len(curves.y)}")

    def objective(x) -> np.ndarray:
        s, overlap, possible = curves.quality(**{name: x}, **fixed)
        return np.where(overlap >= MIN_OVERLAP_FRACTION * possible, s, np.inf)

    value, grid, values = _minimise(objective, bounds, step)
    s, overlap, possible = curves.quality(**{name: value}, **fixed)
    return value, float(s[0]), float(overlap[0]) / possible, len(curves.y), grid, values


def _exponent_fit(table, quantity, name, stratify, fixed_of, bounds, step, samples, seed,
                  size: ScalingSize = "total") -> ExponentFit:
    """Fit `name` on the table's points and on each bootstrap resample; fixed_of(points, k) gives the
    other exponent for the table's points (k = None) and for resample k."""
    sets = _Sets(table, quantity, size)
    value, s, overlap_fraction, n_curves, grid, values = _fit_one(sets.points(), name, stratify,
                                                                  fixed_of(sets.points(), None), bounds, step)
    per_sample = np.full(samples, np.nan)
    for k, points in enumerate(sets.resamples(samples, seed)):
        try:
            per_sample[k] = _fit_one(points, name, stratify, fixed_of(points, k), bounds, step)[0]
        except DustError:
            continue
    boot_arr = per_sample[np.isfinite(per_sample)]
    stderr = float(boot_arr.std(ddof=1)) if len(boot_arr) > 1 else float("nan")
    interval = tuple(float(v) for v in np.percentile(boot_arr, [16, 84])) if len(boot_arr) else (np.nan, np.nan)
    return ExponentFit(name, value, stderr, interval, s, overlap_fraction, n_curves, boot_arr, grid, values,
                       per_sample)


def fit_alpha(table: pd.DataFrame, quantity: str = "final_Ns", bounds: tuple[float, float] = ALPHA_BOUNDS,
              step: float = ALPHA_STEP, samples: int = 200, seed: int = 0, size: ScalingSize = "total") -> ExponentFit:
    """alpha that collapses the curves of different N (two sizes: (N_t, N_p), with the N of N^alpha of
    `size`) at each damping A (Fig. 7), beta = 0."""
    return _exponent_fit(table, quantity, "alpha", True, lambda points, k: {"beta": 0.0}, bounds, step, samples,
                         seed, size)


def fit_beta(table: pd.DataFrame, alpha: float | None = None, quantity: str = "final_Ns",
             bounds: tuple[float, float] = BETA_BOUNDS, step: float = BETA_STEP, samples: int = 200,
             seed: int = 0, alpha_fit: ExponentFit | None = None) -> ExponentFit:
    """beta that collapses all (N, A) curves at a given alpha (Fig. 8). With alpha None, alpha is
    fitted first on each table (and each bootstrap sample), so the uncertainty of beta includes
    that of alpha; `alpha_fit`, fit_alpha of the same table, quantity, samples and seed (so of the
    same resamples), saves fitting alpha again."""
    if alpha is not None:
        def fixed_of(points, k):
            return {"alpha": alpha}
    elif alpha_fit is not None:
        def fixed_of(points, k):
            value = alpha_fit.value if k is None else alpha_fit.per_sample[k]
            if not np.isfinite(value):
                raise DustError(f"bootstrap resample {k}: alpha could not be fitted")
            return {"alpha": value}
    else:
        def fixed_of(points, k):
            return {"alpha": _fit_one(points, "alpha", True, {"beta": 0.0}, ALPHA_BOUNDS, ALPHA_STEP)[0]}
    return _exponent_fit(table, quantity, "beta", False, fixed_of, bounds, step, samples, seed)


def fit_scaling(table: pd.DataFrame, quantity: str = "final_Ns", samples: int = 200,
                seed: int = 0) -> dict[str, ExponentFit]:
    """alpha (collapse of N at each A), then beta at the fitted alpha and at the paper's 2/3; beta
    only when the table has more than one damping."""
    alpha = fit_alpha(table, quantity, samples=samples, seed=seed)
    result = {"alpha": alpha}
    if table["damping_ratio"].nunique() > 1:
        result["beta"] = fit_beta(table, None, quantity, samples=samples, seed=seed, alpha_fit=alpha)
        result["beta_at_paper_alpha"] = fit_beta(table, PAPER_ALPHA, quantity, samples=samples, seed=seed)
    return result


def alpha_only(table: pd.DataFrame, quantity: str = "final_Ns", samples: int = 200, seed: int = 0,
               size: ScalingSize = "total") -> dict[str, ExponentFit]:
    """{"alpha": fit_alpha}: the fits of jackknife_scaling for alpha alone (`size`: the N of N^alpha)."""
    return {"alpha": fit_alpha(table, quantity, samples=samples, seed=seed, size=size)}


def fits_at_paper_alpha(table: pd.DataFrame, quantity: str = "final_Ns", samples: int = 200,
                        seed: int = 0) -> dict[str, ExponentFit]:
    """alpha, and beta at the paper's 2/3 (as Fig. 8 plots it): fit_scaling without beta at the fitted
    alpha, which the tables of X and of the read-out times do not show."""
    return {"alpha": fit_alpha(table, quantity, samples=samples, seed=seed),
            "beta_at_paper_alpha": fit_beta(table, PAPER_ALPHA, quantity, samples=samples, seed=seed)}


def jackknife_scaling(table: pd.DataFrame, quantity: str = "final_Ns", group: str = ORIENTATION,
                      fits=fit_scaling) -> dict[str, dict]:
    """A second error of the exponents of `fits` (fit_scaling by default, or fits_at_paper_alpha): the
    jackknife over the values of `group` (by default the orientations; each left out in turn, the rest
    fitted without resampling). For k groups with fits x_i and mean x: stderr = sqrt((k - 1)/k * sum
    (x_i - x)^2). Per exponent {"stderr", "left_out" (the group values), "values" (the fits without
    each)}; {} with fewer than three groups."""
    groups = sorted(table[group].unique())
    if len(groups) < 3:
        return {}
    without = [fits(table[table[group] != g], quantity, samples=0) for g in groups]
    out = {}
    for name in without[0]:
        values = np.array([f[name].value for f in without])
        k = len(values)
        out[name] = {"stderr": float(np.sqrt((k - 1) / k * ((values - values.mean()) ** 2).sum())),
                     "left_out": [int(g) if isinstance(g, (int, np.integer)) else g for g in groups],
                     "values": values.tolist()}
    return out
