"""The analysis of a campaign of two sizes (report/mass_ratio.py) on synthetic tables with known answers."""

import numpy as np
import pandas as pd
import pytest

from dustcampaign.errors import DustError
from dustcampaign.model.materials import SILICA
from dustcampaign.model.pair import collision_energy, mean_separation_energy, scaling_grains
from dustcampaign.report.mass_ratio import collapse_onto_equal, has_two_sizes, mass_change, outcome_map


def rows(classes: list[str], ratio: float = 0.5, velocity: float = 10.0, **extra) -> list[dict]:
    return [{"n_grains": 100, "projectile_grains": int(100 * ratio), "damping_ratio": 1.0, "mass_ratio": ratio,
             "velocity": velocity, "orientation_seed": k, "outcome_class": c, **extra} for k, c in enumerate(classes)]


def test_outcome_map_majority_share_and_ties():
    table = pd.DataFrame(rows(["erosion", "erosion", "mass transfer", "erosion"])
                         + rows(["bouncing", "sticking"], velocity=2.0) + rows(["fragmentation", None], ratio=0.1))
    cells = outcome_map(table).set_index(["mass_ratio", "velocity"])
    assert cells.loc[(0.5, 10.0), "majority"] == "erosion" and cells.loc[(0.5, 10.0), "share"] == 0.75
    assert cells.loc[(0.5, 10.0), "mass transfer"] == 1 and cells.loc[(0.5, 10.0), "runs"] == 4
    assert cells.loc[(0.5, 2.0), "majority"] == "sticking" and cells.loc[(0.5, 2.0), "share"] == 0.5  # tie: listed first
    assert cells.loc[(0.1, 10.0), "runs"] == 1 and cells.loc[(0.1, 10.0), "share"] == 1.0  # unclassified left out
    assert has_two_sizes(table) and not has_two_sizes(table.assign(projectile_grains=100))


def test_mass_change_mean_and_standard_error():
    grain = 3.0e-15
    changes = [0.2, 0.1, 0.3]  # G / M_t of three orientations; M_t = 100 grains, M_p = 50
    table = pd.DataFrame([{**row, "target_mass_change": g, "remnant_mass_kg": (1 + g) * 100 * grain,
                           "transferred_mass_kg": (g * 100 + 5) * grain, "target_mass_lost_kg": 5 * grain}
                          for row, g in zip(rows(["mass transfer"] * 3), changes, strict=True)])
    out = mass_change(table).iloc[0]
    assert out["mass_change"] == pytest.approx(0.2) and out["runs"] == 3
    assert out["mass_change_se"] == pytest.approx(np.std(changes, ddof=1) / np.sqrt(3))
    assert out["lost_share"] == pytest.approx(0.05)
    assert out["transferred_share"] == pytest.approx((0.2 * 100 + 5) / 50)


def synthetic_collapse(alpha: float, size: str, noise: float = 0.01) -> pd.DataFrame:
    """N_s a logistic of log s, s = E / (E_sep N^alpha) with N = scaling_grains(size), for a target of 1000 grains
    against projectiles of 1000, 500 and 250, and two equal aggregates of 500, at 8 velocities, 4 orientations
    (each its own offset). With one target size alone the two choices of N would be nearly degenerate (log N of
    the curves nearly proportional); the second equal size, 2N under both, tells them apart."""
    rng = np.random.default_rng(1)
    offsets = rng.normal(0.0, noise, 4)
    out = []
    for n_t, n_p in ((1000, 1000), (1000, 500), (1000, 250), (500, 500)):
        for v in np.geomspace(3.0, 60.0, 8):
            ratio = collision_energy(SILICA, n_t, n_p, v) / mean_separation_energy(SILICA, n_t, n_p)
            s = ratio / scaling_grains(n_t, n_p, size) ** alpha
            for seed, offset in enumerate(offsets):
                out.append({"n_grains": n_t, "projectile_grains": n_p, "mass_ratio": n_p / n_t, "velocity": v,
                            "damping_ratio": 1.0, "orientation_seed": seed, "E_over_Esep": ratio,
                            "final_Ns": 1.0 / (1.0 + np.exp(-2.0 * (np.log(s) - 3.0))) + offset})
    return pd.DataFrame(out)


@pytest.mark.parametrize(("alpha", "size"), [(0.6, "total"), (0.4, "smaller")])
def test_collapse_recovers_the_exponent_of_the_scaling_it_was_made_with(alpha, size):
    table = synthetic_collapse(alpha, size)
    fit = collapse_onto_equal(table, size=size, samples=20, jackknife=True)
    assert fit.fit.value == pytest.approx(alpha, abs=0.03)
    # within the scatter (S about 1: the curves' linear interpolation between velocities included), and worse at 2/3
    assert fit.fit.quality < 3.0 and fit.quality_at_paper_alpha > fit.fit.quality
    assert set(fit.quality_per_ratio) == {0.25, 0.5} and max(fit.quality_per_ratio.values()) < 3.0
    assert np.isfinite(fit.jackknife_stderr) and fit.jackknife_stderr < 0.05
    # the other choice of N does not collapse these curves as well
    other = collapse_onto_equal(table, size="smaller" if size == "total" else "total", samples=0, jackknife=False)
    assert other.fit is None or other.fit.quality > 3 * fit.fit.quality


def test_collapse_needs_equal_sizes():
    table = synthetic_collapse(0.6, "total")
    with pytest.raises(DustError, match="no run of equal sizes"):
        collapse_onto_equal(table[table.projectile_grains != table.n_grains], samples=0)
