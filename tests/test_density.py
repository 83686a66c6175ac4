"""Eq. 18 densities: integrals give the number of grains/contacts, the map agrees with a direct sum."""

from __future__ import annotations

import numpy as np
import pytest

from dustcampaign.analysis.density import contact_midpoints, density_map, gaussian_density, plane_grid
from dustcampaign.analysis.fragments import contact_pairs
from dustcampaign.testing import R, two_clusters

SIGMA = 2 * R


@pytest.fixture(scope="module")
def scene():
    x, home = two_clusters(120, seed=7)
    return x, home


def _grid3d(x, spacing):
    lo = x.min(0) - 6 * SIGMA
    hi = x.max(0) + 6 * SIGMA
    axes = [np.arange(a, b + spacing, spacing) for a, b in zip(lo, hi, strict=True)]
    g = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    return g, spacing**3


def test_grain_density_integrates_to_grain_count_3d(scene):
    x, _ = scene
    g, dv = _grid3d(x, SIGMA / 2)
    total = gaussian_density(x, g, SIGMA).sum() * dv
    assert total == pytest.approx(len(x), rel=1e-2)


def test_contact_density_integrates_to_contact_count_3d(scene):
    x, _ = scene
    mid = contact_midpoints(x, contact_pairs(x, R))
    assert len(mid) >= len(x) - 2  # a hit-and-stick cluster has >= N - 1 contacts
    g, dv = _grid3d(mid, SIGMA / 2)
    assert gaussian_density(mid, g, SIGMA).sum() * dv == pytest.approx(len(mid), rel=1e-2)


def test_plane_map_integrates_to_analytic_out_of_plane_weight(scene):
    x, _ = scene
    rng = np.random.default_rng(0)
    energy = rng.uniform(0, 1e-15, len(x))
    for weights in (None, energy):
        dm = density_map(x, R, weights=weights, shape=(200, 200))
        z = (x - dm.origin) @ np.cross(dm.e_u, dm.e_v)
        w = np.ones(len(x)) if weights is None else weights
        expected = (w * np.exp(-0.5 * (z / SIGMA) ** 2)).sum() / (np.sqrt(2 * np.pi) * SIGMA)
        assert dm.integral() == pytest.approx(expected, rel=1e-2)


def test_map_equals_direct_sum(scene):
    x, _ = scene
    dm = density_map(x, R, shape=(40, 30))
    _, _, pts, _, _ = plane_grid(dm.origin, (0, 0, 1), (dm.u[0], dm.u[-1], dm.v[0], dm.v[-1]), (40, 30))
    d2 = ((pts[:, None, :] - x[None, :, :]) ** 2).sum(-1)
    direct = np.exp(-0.5 * d2 / SIGMA**2).sum(1) / ((2 * np.pi) ** 1.5 * SIGMA**3)
    np.testing.assert_allclose(dm.values.ravel(), direct, rtol=1e-4, atol=1e-5 * direct.max())  # 5-sigma cut-off
    assert dm.values.shape == (40, 30)


def test_plane_contains_collision_axis_and_rejects_x_normal(scene):
    x, _ = scene
    dm = density_map(x, R, normal=(0, 1, 1), shape=(10, 10))
    np.testing.assert_allclose(dm.e_u, [1, 0, 0])
    with pytest.raises(ValueError):
        density_map(x, R, normal=(1, 0, 0))


def test_single_grain_peak_value():
    v = gaussian_density(np.zeros((1, 3)), np.zeros((1, 3)), SIGMA)
    assert v[0] == pytest.approx(1 / ((2 * np.pi) ** 1.5 * SIGMA**3))
