"""Energies and channels against analytic cases, and the paper's Table 1 arithmetic."""

from __future__ import annotations

import numpy as np
import pytest

from dustcampaign.analysis.energy import (
    CHANNELS,
    cumulative_work,
    energy_balance,
    grain_energy,
    relative_translational_energy,
    rotational_energy,
    smoothed_power,
    translational_energy,
    value_at,
)

M = 3.68e-15
R = 0.76e-6


def test_translational_energy():
    v = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(translational_energy(v, M), [0.5 * M * 25, 0.5 * M])
    np.testing.assert_allclose(translational_energy(v, [M, 2 * M]), [0.5 * M * 25, M])


def test_rigid_translation_has_zero_relative_energy():
    rng = np.random.default_rng(0)
    home = np.repeat([0, 1], 50)
    v = np.where(home[:, None] == 0, [5.0, 0.3, -0.1], [-5.0, 0.2, 0.0])
    m = rng.uniform(0.5, 2.0, 100) * M
    assert np.abs(relative_translational_energy(v, m, home)).max() < 1e-12 * translational_energy(v, m).max()
    assert translational_energy(v, m).sum() > 0


def test_relative_energy_obeys_koenig():
    rng = np.random.default_rng(1)
    home = rng.integers(0, 2, 200)
    v = rng.normal(size=(200, 3))
    m = rng.uniform(0.5, 2.0, 200) * M
    e_rel = relative_translational_energy(v, m, home).sum()
    e_cm = 0.0
    for h in (0, 1):
        sel = home == h
        vcm = (m[sel, None] * v[sel]).sum(0) / m[sel].sum()
        e_cm += 0.5 * m[sel].sum() * vcm @ vcm
    assert e_rel + e_cm == pytest.approx(translational_energy(v, m).sum(), rel=1e-12)


def test_rotational_energy_solid_sphere():
    w = np.array([[0.0, 0.0, 1e6], [1e5, 0.0, 0.0]])
    expected = 0.5 * 0.4 * M * R**2 * np.array([1e12, 1e10])
    np.testing.assert_allclose(rotational_energy(w, M, R), expected)


def test_cumulative_work_of_cosine_power_is_sine():
    t = np.sort(np.random.default_rng(2).uniform(0, 1e-6, 4000))
    t[0] = 0.0
    om = 2 * np.pi / 0.4e-6
    w = cumulative_work(t, np.cos(om * t))
    np.testing.assert_allclose(w, np.sin(om * t) / om, atol=1e-4 / om)
    two = cumulative_work(t, np.column_stack([np.ones_like(t), 2 * np.ones_like(t)]))
    np.testing.assert_allclose(two[:, 1], 2 * t)


@pytest.mark.parametrize("uniform", [True, False])
def test_smoothed_power_of_sinusoid_matches_gaussian_transfer(uniform):
    sigma = 15e-9
    om = 2 * np.pi / 200e-9
    if uniform:
        t = np.linspace(0, 2e-6, 4001)
    else:
        rng = np.random.default_rng(4)
        t = np.concatenate([[0.0], np.sort(rng.uniform(0, 2e-6, 6000)), [2e-6]])
    amp = 1e-12
    p = smoothed_power(t, amp * np.sin(om * t), sigma)
    analytic = amp * om * np.cos(om * t) * np.exp(-0.5 * (om * sigma) ** 2)
    interior = (t > 6 * sigma) & (t < t[-1] - 6 * sigma)
    err = np.abs(p - analytic)[interior].max() / (amp * om)
    assert err < 5e-3
    # the smoothing is real: the raw derivative's amplitude is larger by the transfer factor
    assert np.abs(p[interior]).max() < 0.96 * amp * om


def test_smoothed_power_constant_is_exact_at_the_edges():
    t = np.concatenate([[0.0], np.sort(np.random.default_rng(5).uniform(0, 1e-6, 500)), [1e-6]])
    p = smoothed_power(t, -3.0e-12 * t / 1e-6)
    np.testing.assert_allclose(p, -3.0e-6, rtol=1e-8)
    assert smoothed_power(t, t, at=[0.5e-6]).shape == (1,)


def test_smoothed_power_rejects_bad_input():
    with pytest.raises(ValueError):
        smoothed_power([0.0, 0.0, 1.0], [0.0, 1.0, 2.0])


def test_value_at():
    assert value_at([0.0, 1.0, 2.0], [0.0, 10.0, 30.0], 1.5) == pytest.approx(20.0)
    with pytest.raises(ValueError):
        value_at([0.0, 1.0], [0.0, 1.0], 2.0)


def test_energy_balance_reproduces_table1_arithmetic():
    pj = 1e-12
    ch = dict(zip(CHANNELS, np.array([-192.83, -190.28, -4.03, 28.63, -20.48]) * pj, strict=True))
    out = energy_balance(ch, 78.67 * pj, 3.20 * pj, 0.0, 459.69 * pj)
    assert out["sum"] == pytest.approx(-378.99 * pj)
    assert out["E_diss"] == pytest.approx(378.99 * pj)
    assert out["E_fin"] == pytest.approx(460.86 * pj)
    assert out["closure_error"] == pytest.approx((460.86 - 459.69) / 459.69)
    # with the stored potential energy included the balance can close exactly
    closed = energy_balance(ch, 78.67 * pj, 3.20 * pj, -1.17 * pj, 459.69 * pj)
    assert abs(closed["closure_error"]) < 1e-12


def test_grain_energy_is_relative_plus_rotational():
    home = np.array([0, 0, 1])
    v = np.array([[1.0, 0, 0], [3.0, 0, 0], [7.0, 0, 0]])
    w = np.array([[0, 0, 1e6], [0, 0, 0], [0, 0, 0]])
    e = grain_energy(v, w, M, R, home)
    np.testing.assert_allclose(e, [0.5 * M + 0.2 * M * R**2 * 1e12, 0.5 * M, 0.0], atol=1e-30)
