"""The scaling fit: exponents recovered from synthetic campaign tables built with known alpha and beta,
a bootstrap error that matches the scatter of independent data sets, and the paper's E/E_sep."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dustcampaign.errors import DustError
from dustcampaign.model.materials import resolve_material
from dustcampaign.report import scaling
from dustcampaign.report.paper_values import PAPER_ALPHA
from dustcampaign.report.scaling import (
    collapse_quality,
    curve_points,
    fit_alpha,
    fit_beta,
    fit_scaling,
    fits_at_paper_alpha,
    jackknife_scaling,
    scaling_variable,
)

SIZES = (150, 300, 600, 1200)
VELOCITIES = (5.0, 7.0, 10.0, 14.0, 20.0)
E_OVER_ESEP_AT_10 = 1344.4  # 92.0 fJ / 68.46 aJ per grain at 10 m/s (paper Sect. 2.3)


def sigmoid(s: np.ndarray, s0: float) -> np.ndarray:
    return 0.5 / (1.0 + (s0 / s) ** 2)


def synthetic_table(alpha0: float, beta0: float, master=lambda s: sigmoid(s, 20.0), noise: float = 0.01,
                    repeats: int = 6, dampings=(0.5, 0.75, 1.0), seed: int = 0) -> pd.DataFrame:
    """A campaign table whose N_s follows master(E / (E_sep (2N)^alpha0 A^beta0)) plus Gaussian noise."""
    rng = np.random.default_rng(seed)
    rows = []
    for n in SIZES:
        for v in VELOCITIES:
            e_over_esep = E_OVER_ESEP_AT_10 * (v / 10.0) ** 2
            for a in dampings:
                s = e_over_esep / (2 * n) ** alpha0 / a**beta0
                for k in range(repeats):
                    rows.append({"n_grains": n, "velocity": v, "damping_ratio": a, "orientation_seed": k,
                                 "E_over_Esep": e_over_esep, "final_Ns": float(master(s) + noise * rng.normal())})
    return pd.DataFrame(rows)


def test_e_over_esep_of_the_paper_and_the_scaling_variable():
    silica = resolve_material("silica")
    n = 1250
    ratio = silica.collision_energy(n, 10.0) / silica.separation_energy(n)
    assert ratio == pytest.approx(E_OVER_ESEP_AT_10, rel=2e-3)
    table = pd.DataFrame({"n_grains": [n], "E_over_Esep": [ratio], "damping_ratio": [0.5]})
    expected = ratio / 2500 ** (2 / 3) / 0.5**0.8
    assert scaling_variable(table, 2 / 3, 0.8)[0] == pytest.approx(expected, rel=1e-12)
    assert scaling_variable(table)[0] == pytest.approx(ratio, rel=1e-12)


def test_quality_vanishes_for_an_exact_collapse_and_grows_away_from_it():
    """A master curve linear in log s is interpolated exactly, so noise-free data give S = 0 at alpha0."""
    table = synthetic_table(0.5, 0.0, master=lambda s: 0.1 * np.log(s), noise=0.0, repeats=1, dampings=(1.0,))
    points = curve_points(table)
    assert collapse_quality(points, 0.5) < 1e-20
    assert collapse_quality(points, 0.4) > 10.0
    assert collapse_quality(points, 0.6) > 10.0


def test_sigma_is_the_standard_error_with_a_one_grain_floor():
    table = synthetic_table(2 / 3, 0.0, repeats=4, dampings=(1.0,), noise=0.05)
    points = curve_points(table)
    one = points.iloc[0]
    runs = table[(table.n_grains == one.n_grains) & (table.velocity == one.velocity)]["final_Ns"]
    assert one["runs"] == 4
    assert one["mean"] == pytest.approx(runs.mean())
    assert one["sigma"] == pytest.approx(max(runs.std(ddof=1) / 2.0, 1 / (2 * one.n_grains)))
    single = curve_points(synthetic_table(2 / 3, 0.0, repeats=1, dampings=(1.0,)))
    assert np.allclose(single["sigma"], 1 / (2 * single["n_grains"]))


def test_fit_recovers_the_papers_exponents():
    table = synthetic_table(2 / 3, 0.8)
    result = fit_scaling(table, samples=40)
    alpha, beta = result["alpha"], result["beta"]
    assert abs(alpha.value - 2 / 3) < 0.02
    assert abs(alpha.value - 2 / 3) < 3 * alpha.stderr + 1e-3
    assert 0 < alpha.stderr < 0.02
    assert abs(beta.value - 0.8) < 0.05
    assert abs(beta.value - 0.8) < 3 * beta.stderr + 5e-3
    assert abs(result["beta_at_paper_alpha"].value - 0.8) < 0.05
    assert alpha.quality < 5 and alpha.overlap_fraction > 0.5


@pytest.mark.parametrize("alpha0, s0", [(0.0, 4000.0), (0.3, 500.0), (1.0, 3.0)])
def test_fit_recovers_other_exponents(alpha0, s0):
    """Not only 2/3 (where the design's size and velocity ratios make points coincide)."""
    table = synthetic_table(alpha0, 0.0, master=lambda s: sigmoid(s, s0), dampings=(1.0,))
    fit = fit_alpha(table, samples=0)
    assert fit.value == pytest.approx(alpha0, abs=0.03)


def test_bootstrap_error_matches_the_scatter_of_independent_campaigns():
    fits = [fit_alpha(synthetic_table(2 / 3, 0.0, dampings=(1.0,), seed=s), samples=0).value for s in range(1, 9)]
    boot = fit_alpha(synthetic_table(2 / 3, 0.0, dampings=(1.0,), seed=0), samples=60)
    ratio = boot.stderr / np.std(fits, ddof=1)
    assert 0.5 < ratio < 2.0


def test_beta_with_alpha_fitted_carries_alphas_uncertainty():
    table = synthetic_table(2 / 3, 0.8, seed=3)
    free = fit_beta(table, None, samples=30)
    fixed = fit_beta(table, 2 / 3, samples=30)
    assert free.value == pytest.approx(0.8, abs=0.06)
    assert free.stderr >= 0.8 * fixed.stderr


def test_one_size_or_no_overlap_is_refused():
    table = synthetic_table(2 / 3, 0.0, dampings=(1.0,))
    with pytest.raises(DustError, match="two curves"):
        fit_alpha(table[table.n_grains == 300], samples=0)
    with pytest.raises(DustError, match="lacks column"):
        fit_alpha(table.drop(columns="E_over_Esep"), samples=0)


def test_beta_from_the_alpha_fits_resamples_equals_refitting_alpha():
    """fit_scaling hands fit_beta the alphas fit_alpha found on the same resamples instead of refitting them."""
    table = synthetic_table(2 / 3, 0.8, seed=5)
    alpha = fit_alpha(table, samples=12, seed=4)
    refit = fit_beta(table, None, samples=12, seed=4)
    reused = fit_beta(table, None, samples=12, seed=4, alpha_fit=alpha)
    assert reused.value == pytest.approx(refit.value, abs=1e-12)
    assert np.allclose(reused.bootstrap, refit.bootstrap, rtol=0, atol=1e-12)
    assert len(reused.bootstrap) == 12


def test_jackknife_error_matches_the_scatter_of_independent_campaigns():
    """The jackknife over orientations (leave one out, refit): its error is of the size of the scatter of
    fits to independent synthetic campaigns, and each of its fits is fit_alpha of the table without that
    orientation."""
    fits = [fit_alpha(synthetic_table(2 / 3, 0.0, dampings=(1.0,), seed=s), samples=0).value for s in range(1, 9)]
    table = synthetic_table(2 / 3, 0.0, dampings=(1.0,), seed=0)
    jack = jackknife_scaling(table)["alpha"]
    assert jack["left_out"] == list(range(6))
    assert jack["values"][2] == pytest.approx(fit_alpha(table[table.orientation_seed != 2], samples=0).value,
                                              abs=1e-12)
    assert 0.5 < jack["stderr"] / np.std(fits, ddof=1) < 2.0
    assert jackknife_scaling(table[table.orientation_seed < 2]) == {}  # two orientations: no jackknife


def test_jackknife_runs_the_fits_it_is_given():
    """With fits=fits_at_paper_alpha the jackknife fits alpha and beta at 2/3 only, each without one
    orientation exactly as fit_beta fits that table."""
    table = synthetic_table(2 / 3, 0.8, seed=3)
    jack = jackknife_scaling(table, fits=fits_at_paper_alpha)
    assert set(jack) == {"alpha", "beta_at_paper_alpha"}
    without_4 = table[table.orientation_seed != 4]
    assert jack["beta_at_paper_alpha"]["values"][4] == pytest.approx(
        fit_beta(without_4, PAPER_ALPHA, samples=0).value, abs=1e-12)
    assert set(jackknife_scaling(table)) == {"alpha", "beta", "beta_at_paper_alpha"}


def test_bootstrap_draws_whole_orientations():
    """One orientation is one collision geometry in every set, so a resample draws orientation seeds and
    takes each drawn seed's runs in every set: with N_s = the seed's own value everywhere, every set of a
    resample has the same mean, that of the drawn seeds; without seeds, runs are drawn within each set."""
    table = synthetic_table(2 / 3, 0.0, dampings=(1.0,), repeats=5, noise=0.0)
    value_of_seed = np.array([0.1, 0.2, 0.4, 0.7, 0.9])
    table["final_Ns"] = value_of_seed[table["orientation_seed"]]
    sets = scaling._Sets(table, "final_Ns")
    spreads, means = [], []
    for points in sets.resamples(20, seed=3):
        assert len(points.mean) == len(SIZES) * len(VELOCITIES)
        spreads.append(np.ptp(points.mean))
        means.append(points.mean[0])
    assert max(spreads) < 1e-12
    assert len(set(np.round(means, 12))) > 5  # the draws differ from resample to resample
    within = scaling._Sets(table.drop(columns="orientation_seed"), "final_Ns")
    assert min(np.ptp(p.mean) for p in within.resamples(20, seed=3)) > 0.05
