"""The paper's quantitative statements, each as cells measured on a reading's runs (identification_score.Cell).

A run here is {"run_id", "spec", "summary"}: its spec.json's spec and its summary with series
(store.summaries.run_summary). Standard errors: of a mean over orientations, sd / sqrt(n); of anything
else (a ratio of means, a share of sets, a difference between dampings), the jackknife over the
orientations (each orientation is one collision geometry in every set, so it is the unit left out).

Bounds (fixed before any run):
- Table 1 (N = 1250, 20 m/s, at 2 us, both dampings; identifies): f_n, f_s, E_kin and E_diss within 10 %
  of the paper's, t_r, t_s, t_t and E_rot within 25 %, E and E_fin within 1 % (the paper's closure).
- Fig. 9 (same runs; identifies): each run's N_s maximum in 1-3.5 us at least 0.9 ("almost 1") at a time
  within 1.5-2.5 us widened by the frame interval of 0.25 us; the fall after it (maximum minus the end)
  larger at A_orig than at 0.5 A_orig ("particularly pronounced for the higher value").
- Fig. 10 (same runs; identifies): f_n / f_s at A_orig (the paper: "very close", 1.013 in Table 1),
  f_n(0.5 A_orig) / f_n(A_orig) ("only reduced by 24 %"), f_s(0.5 A_orig) / f_s(A_orig) (an increase,
  1.130), E_diss(0.5 A_orig) / E_diss(A_orig) ("by 6 %") within 10 %; the forces over the torques
  ("dominant", 7.2 and 7.8 in Table 1) within 25 %.
- §3.1 (N = 3750, A_orig; validates): N_1/2N at 3 us and at the end, at 10 m/s against 0.48 ("around 52 %
  of the grains were ejected") and at 30 m/s against 0.034 ("only 3.4 %"), within 10 % or 0.02 of the
  grains, whichever is wider.
- Fig. 6 (the reduced grid of identification_plan; validates): the share of sets whose mean final X is
  below 0.15, per damping; at 0.5 A_orig at least 0.9 ("nearly all collisions [...] become fragmenting"),
  and larger at 0.5 A_orig than at A_orig ("with increasing dissipation fragmentation is prevented").
- beta (N = 1250 alone, 15 sets x 4 orientations, alpha = 2/3; validates): within 10 % of 0.8, with the
  bootstrap error of report.scaling.fit_beta.
- timestep (numerics): final N_s of N = 300 at 7 m/s, A_orig, 16 orientations, 10 us, at the reading's dt
  against dt/2: within 0.02 (benchmarks/timestep_convergence.py's criterion).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from identification_score import Cell, relative

from dustcampaign.report.paper_values import PAPER_TABLE1

A_ORIG, HALF = 1.0, 0.5
DAMPING_LABEL = {A_ORIG: "A_orig", HALF: "0.5 A_orig", 0.75: "0.75 A_orig"}
TABLE1_SUMMARY_KEY = {"W_f_n": "f_n", "W_f_s": "f_s", "W_t_r": "t_r", "W_t_s": "t_s", "W_t_t": "t_t",
                      "collision_energy": "E", "E_kin": "E_kin", "E_rot": "E_rot", "E_diss": "E_diss",
                      "E_fin": "E_fin"}
TABLE1_BOUNDS = {"W_f_n": 0.10, "W_f_s": 0.10, "W_t_r": 0.25, "W_t_s": 0.25, "W_t_t": 0.25,
                 "collision_energy": 0.01, "E_kin": 0.10, "E_rot": 0.25, "E_diss": 0.10, "E_fin": 0.01}
FIG9_WINDOW_US = (1.0, 3.5)  # where the maximum of N_s is looked for
FIG9_PEAK_AT_LEAST = 0.9
FIG9_PEAK_TIME_US = (1.5 - 0.25, 2.5 + 0.25)
FIG10_RATIO_BOUND, FIG10_FORCES_TORQUES_BOUND = 0.10, 0.25
EJECTED_PAPER = 0.52  # §3.1, N = 3750, 10 m/s, A_orig
RETAINED_30_PAPER = 0.034  # §3.1 at 30 m/s
SECTION31_READ_US = 3.0  # "the collision is terminated within approximately 3 us"
SECTION31_RELATIVE, SECTION31_GRAINS = 0.10, 0.02
FRAGMENTING_X = 0.15  # §3.2: X < 0.15 identifies the fragmentation regime
NEARLY_ALL = 0.9
PAPER_BETA, BETA_BOUND = 0.8, 0.10
TIMESTEP_TOLERANCE = 0.02


def _pj(joules: float) -> float:
    return joules * 1e12


def mean_se(values) -> tuple[float, float]:
    a = np.asarray(values, dtype=float)
    if len(a) == 0:
        return math.nan, math.nan
    return float(a.mean()), float(a.std(ddof=1) / math.sqrt(len(a))) if len(a) > 1 else math.nan


def jackknife(seeds: list[int], estimate: Callable[[set[int]], float]) -> tuple[float, float]:
    """(estimate on every seed, its jackknife standard error leaving one orientation seed out)."""
    value = estimate(set(seeds))
    if len(seeds) < 2:
        return value, math.nan
    parts = np.array([estimate(set(seeds) - {s}) for s in seeds], dtype=float)
    n = len(seeds)
    return value, float(math.sqrt((n - 1) / n * np.sum((parts - parts.mean()) ** 2)))


def select(runs: list[dict], velocity: float | None = None, damping: float | None = None,
           seeds: set[int] | None = None) -> list[dict]:
    def keep(spec: dict) -> bool:
        return ((velocity is None or math.isclose(spec["velocity"], velocity))
                and (damping is None or math.isclose(spec["damping_ratio"], damping))
                and (seeds is None or spec["orientation_seed"] in seeds))
    return [r for r in runs if keep(r["spec"])]


def seeds_of(runs: list[dict]) -> list[int]:
    return sorted({r["spec"]["orientation_seed"] for r in runs})


def _table1_pj(run: dict, quantity: str) -> float:
    return _pj(run["summary"]["table1"][TABLE1_SUMMARY_KEY[quantity]])


# ---------------------------------------------------------------------------
# Table 1, Fig. 9, Fig. 10: the runs of Table 1's scene (N = 1250 at 20 m/s), both dampings
# ---------------------------------------------------------------------------
def table1_cells(runs: list[dict]) -> list[Cell]:
    cells = []
    for damping in (A_ORIG, HALF):
        chosen = select(runs, damping=damping)
        for quantity, paper in ((q, PAPER_TABLE1[damping][f"{q}_pJ"]) for q in TABLE1_SUMMARY_KEY):
            value, se = mean_se([_table1_pj(r, quantity) for r in chosen]) if chosen else (None, None)
            low, high, text = relative(paper, TABLE1_BOUNDS[quantity])
            cells.append(Cell("Table 1", f"{quantity.removeprefix('W_')}, {DAMPING_LABEL[damping]} [pJ]", "identify",
                              value, se, paper, low, high, text))
    return cells


def _peak(run: dict) -> tuple[float, float, float]:
    """(N_s maximum in FIG9_WINDOW_US, its time [us], N_s at the end) of one run."""
    t = np.asarray(run["summary"]["series"]["time"], dtype=float) * 1e6
    ns = np.asarray(run["summary"]["series"]["Ns"], dtype=float)
    window = (t >= FIG9_WINDOW_US[0]) & (t <= FIG9_WINDOW_US[1]) & np.isfinite(ns)
    if not window.any():
        return math.nan, math.nan, float(ns[-1])
    k = int(np.argmax(np.where(window, ns, -np.inf)))
    return float(ns[k]), float(t[k]), float(ns[-1])


def fig9_cells(runs: list[dict]) -> list[Cell]:
    cells, falls = [], {}
    for damping in (A_ORIG, HALF):
        peaks = [_peak(r) for r in select(runs, damping=damping)]
        label = DAMPING_LABEL[damping]
        if peaks:
            ns_max, t_max, end = (mean_se([p[i] for p in peaks]) for i in range(3))
            fall = mean_se([p[0] - p[2] for p in peaks])
        else:
            ns_max = t_max = end = fall = (None, None)
        falls[damping] = fall
        cells += [Cell("Fig. 9", f"N_s maximum in 1-3.5 us, {label}", "identify", *ns_max, 1.0,
                       FIG9_PEAK_AT_LEAST, None, f">= {FIG9_PEAK_AT_LEAST:g}"),
                  Cell("Fig. 9", f"its time [us], {label}", "identify", *t_max, None, *FIG9_PEAK_TIME_US,
                       f"{FIG9_PEAK_TIME_US[0]:g}-{FIG9_PEAK_TIME_US[1]:g}"),
                  Cell("Fig. 9", f"N_s at the end, {label}", "identify", *end),
                  Cell("Fig. 9", f"fall after the maximum, {label}", "identify", *fall)]
    chosen = runs
    both = [s for s in seeds_of(chosen) if all(select(chosen, damping=a, seeds={s}) for a in (A_ORIG, HALF))]

    def fall_difference(seeds: set[int]) -> float:
        per = {a: np.mean([p[0] - p[2] for p in map(_peak, select(chosen, damping=a, seeds=seeds))])
               for a in (A_ORIG, HALF)}
        return float(per[A_ORIG] - per[HALF])
    value, se = jackknife(both, fall_difference) if both else (None, None)
    cells.append(Cell("Fig. 9", "fall at A_orig minus fall at 0.5 A_orig", "identify", value, se, None, 0.0, None,
                      "> 0", low_open=True))
    return cells


def _work(runs: list[dict], damping: float, quantity: str, seeds: set[int]) -> float:
    return float(np.mean([_table1_pj(r, quantity) for r in select(runs, damping=damping, seeds=seeds)]))


def _forces_over_torques(runs: list[dict], damping: float, seeds: set[int]) -> float:
    forces = sum(abs(_work(runs, damping, q, seeds)) for q in ("W_f_n", "W_f_s"))
    return forces / sum(abs(_work(runs, damping, q, seeds)) for q in ("W_t_r", "W_t_s", "W_t_t"))


def _paper_forces_over_torques(damping: float) -> float:
    p = PAPER_TABLE1[damping]
    return (abs(p["W_f_n_pJ"]) + abs(p["W_f_s_pJ"])) / sum(abs(p[f"{q}_pJ"]) for q in ("W_t_r", "W_t_s", "W_t_t"))


def fig10_cells(runs: list[dict]) -> list[Cell]:
    """The ratios of the channels that the text on Fig. 10 (and §3.4) states, from the work done by 2 us."""
    chosen = runs
    both = [s for s in seeds_of(chosen) if all(select(chosen, damping=a, seeds={s}) for a in (A_ORIG, HALF))]
    p1, ph = PAPER_TABLE1[A_ORIG], PAPER_TABLE1[HALF]
    ratios = [
        ("f_n / f_s at A_orig", lambda s: _work(chosen, A_ORIG, "W_f_n", s) / _work(chosen, A_ORIG, "W_f_s", s),
         p1["W_f_n_pJ"] / p1["W_f_s_pJ"], FIG10_RATIO_BOUND),
        ("f_n(0.5 A_orig) / f_n(A_orig)", lambda s: _work(chosen, HALF, "W_f_n", s) / _work(chosen, A_ORIG, "W_f_n", s),
         ph["W_f_n_pJ"] / p1["W_f_n_pJ"], FIG10_RATIO_BOUND),
        ("f_s(0.5 A_orig) / f_s(A_orig)", lambda s: _work(chosen, HALF, "W_f_s", s) / _work(chosen, A_ORIG, "W_f_s", s),
         ph["W_f_s_pJ"] / p1["W_f_s_pJ"], FIG10_RATIO_BOUND),
        ("E_diss(0.5 A_orig) / E_diss(A_orig)",
         lambda s: _work(chosen, HALF, "E_diss", s) / _work(chosen, A_ORIG, "E_diss", s),
         ph["E_diss_pJ"] / p1["E_diss_pJ"], FIG10_RATIO_BOUND),
        ("forces / torques at A_orig", lambda s: _forces_over_torques(chosen, A_ORIG, s),
         _paper_forces_over_torques(A_ORIG), FIG10_FORCES_TORQUES_BOUND),
        ("forces / torques at 0.5 A_orig", lambda s: _forces_over_torques(chosen, HALF, s),
         _paper_forces_over_torques(HALF), FIG10_FORCES_TORQUES_BOUND),
    ]
    cells = []
    for name, estimate, paper, bound in ratios:
        value, se = jackknife(both, estimate) if both else (None, None)
        cells.append(Cell("Fig. 10", name, "identify", value, se, paper, *relative(paper, bound)))
    return cells


# ---------------------------------------------------------------------------
# §3.1: the runs of its scene (N = 3750 at 10 and 30 m/s, A_orig)
# ---------------------------------------------------------------------------
def series_at(run: dict, name: str, t_us: float) -> float:
    """The run's frame series `name` at `t_us` (interpolated; a run that ended sooner keeps its last value)."""
    series = run["summary"]["series"]
    return float(np.interp(t_us, np.asarray(series["time"], dtype=float) * 1e6, np.asarray(series[name], dtype=float)))


def largest_fraction(run: dict, t_us: float | None) -> float:
    """N_1 / 2N at `t_us` (series_at), or at the end (None)."""
    n1 = run["summary"]["series"]["N1"][-1] if t_us is None else series_at(run, "N1", t_us)
    return float(n1) / (2.0 * run["spec"]["n_grains"])


def section31_cells(runs: list[dict]) -> list[Cell]:
    cells = []
    for velocity, paper in ((10.0, 1.0 - EJECTED_PAPER), (30.0, RETAINED_30_PAPER)):
        chosen = select(runs, velocity=velocity, damping=A_ORIG)
        half_width = max(SECTION31_RELATIVE * paper, SECTION31_GRAINS)
        for label, t_us in ((f"at {SECTION31_READ_US:g} us", SECTION31_READ_US), ("at the end", None)):
            value, se = mean_se([largest_fraction(r, t_us) for r in chosen]) if chosen else (None, None)
            cells.append(Cell("§3.1", f"N_1/2N at {velocity:g} m/s, {label}", "validate", value, se, paper,
                              paper - half_width, paper + half_width,
                              f"within {100 * SECTION31_RELATIVE:g} % or {SECTION31_GRAINS:g}"))
    return cells


# ---------------------------------------------------------------------------
# Fig. 6: the share of fragmenting sets per damping
# ---------------------------------------------------------------------------
def x_at(run: dict, t_us: float | None) -> float:
    """X at `t_us` (series_at), or at the end (None)."""
    return float(run["summary"]["final_X"]) if t_us is None else series_at(run, "X", t_us)


def fragmenting_share(runs: list[dict], damping: float, seeds: set[int], t_us: float | None = None) -> float:
    """Of the sets (N, v) at `damping`, the share whose mean X over `seeds` (at the end, or at `t_us`) is below
    FRAGMENTING_X."""
    sets: dict[tuple, list[float]] = {}
    for r in select(runs, damping=damping, seeds=seeds):
        sets.setdefault((r["spec"]["n_grains"], r["spec"]["velocity"]), []).append(x_at(r, t_us))
    if not sets:
        return math.nan
    return float(np.mean([np.mean(x) < FRAGMENTING_X for x in sets.values()]))


def fig6_cells(runs: list[dict]) -> list[Cell]:
    seeds = seeds_of(runs)
    cells = []
    dampings = sorted({r["spec"]["damping_ratio"] for r in runs}) or [HALF, 0.75, A_ORIG]
    for damping in dampings:
        value, se = jackknife(seeds, lambda s, a=damping: fragmenting_share(runs, a, s)) if runs else (None, None)
        bound = (NEARLY_ALL, 1.0, f">= {NEARLY_ALL:g}") if math.isclose(damping, HALF) else (None, None, "")
        cells.append(Cell("Fig. 6", f"share of sets at X < {FRAGMENTING_X:g}, {DAMPING_LABEL.get(damping, damping)}",
                          "validate", value, se, None, *bound))
    value, se = (jackknife(seeds, lambda s: fragmenting_share(runs, HALF, s) - fragmenting_share(runs, A_ORIG, s))
                 if runs else (None, None))
    cells.append(Cell("Fig. 6", "share at 0.5 A_orig minus share at A_orig", "validate", value, se, None, 0.0, None,
                      "> 0", low_open=True))
    # shown, not scored: the same shares read at the time of §3.1's reading (the paper's snapshots), so that
    # the table says whether a reading meets Fig. 6 and §3.1 at one read-out time
    for damping in dampings:
        value, se = (jackknife(seeds, lambda s, a=damping: fragmenting_share(runs, a, s, SECTION31_READ_US))
                     if runs else (None, None))
        cells.append(Cell("Fig. 6", f"share of sets at X < {FRAGMENTING_X:g} at {SECTION31_READ_US:g} us, "
                          f"{DAMPING_LABEL.get(damping, damping)}", "validate", value, se, None))
    return cells


# ---------------------------------------------------------------------------
# beta of N = 1250 alone
# ---------------------------------------------------------------------------
def beta_cells(table, samples: int = 200) -> list[Cell]:
    """`table`: the campaign table (report.results.campaign_table) of the runs of N = 1250, or None."""
    from dustcampaign.errors import DustError
    from dustcampaign.report.paper_values import PAPER_ALPHA
    from dustcampaign.report.scaling import fit_beta

    value = se = None
    if table is not None and len(table):
        try:
            fit = fit_beta(table, PAPER_ALPHA, samples=samples)
            value, se = float(fit.value), float(fit.stderr)
        except DustError:  # too few sets or too little overlap to collapse: not measured
            pass
    return [Cell("beta", "beta at alpha = 2/3", "validate", value, se, PAPER_BETA,
                 *relative(PAPER_BETA, BETA_BOUND))]


# ---------------------------------------------------------------------------
# the timestep convergence of N_s
# ---------------------------------------------------------------------------
def timestep_cells(coarse: list[dict], fine: list[dict], dt: float) -> list[Cell]:
    """Final N_s at the reading's dt (`coarse`) and at dt/2 (`fine`), and their difference."""
    ns = [mean_se([r["summary"]["final_Ns"] for r in runs]) if runs else (None, None) for runs in (coarse, fine)]
    diff = diff_se = None
    if coarse and fine:
        diff, diff_se = ns[0][0] - ns[1][0], math.hypot(ns[0][1], ns[1][1])
    return [Cell("timestep", f"final N_s at {dt * 1e12:g} ps", "numerics", *ns[0]),
            Cell("timestep", f"final N_s at {dt * 0.5e12:g} ps", "numerics", *ns[1]),
            Cell("timestep", f"N_s({dt * 1e12:g} ps) - N_s({dt * 0.5e12:g} ps)", "numerics", diff, diff_se, None,
                 -TIMESTEP_TOLERANCE, TIMESTEP_TOLERANCE, f"within {TIMESTEP_TOLERANCE:g}")]
