"""The physics of two aggregates of unequal size (model/pair.py) against analytic values and the paper's."""

import math

import pytest

from dustcampaign.assembly.aggregate import Aggregate
from dustcampaign.assembly.scene import collision_setup
from dustcampaign.model.materials import SILICA
from dustcampaign.model.pair import (
    collision_energy,
    mass_ratio,
    mean_separation_energy,
    pair_separation_energy,
    passage_time,
    reduced_grains,
    scaling_grains,
    scaling_variable,
)
from dustcampaign.testing import random_cluster

GRAIN_MASS = 4.0 / 3.0 * math.pi * 0.76e-6**3 * 2000.0  # silica: r = 0.76 um, rho = 2000 kg/m^3


@pytest.mark.parametrize("n", [2, 150, 1250, 2500, 3750])
def test_equal_sizes_are_the_papers_equations_exactly(n):
    assert reduced_grains(n, n) == n
    assert collision_energy(SILICA, n, n, 20.0) == SILICA.collision_energy(n, 20.0)  # Eq. 13
    assert mean_separation_energy(SILICA, n, n) == SILICA.separation_energy(n)  # Eq. 15
    assert pair_separation_energy(SILICA, n, n) == 2 * SILICA.separation_energy(n)
    assert passage_time(SILICA, n, n, 20.0) == SILICA.passage_time(n, 20.0)  # Eq. 19
    assert scaling_grains(n, n, "total") == scaling_grains(n, n, "smaller") == 2 * n  # the paper's 2N


def test_the_papers_numbers():
    # §2.2: E = 92.0 N fJ at 10 m/s; §2.3: E_sep = 85.6, 171.6 fJ (N_c = 1251, 2506; ours N_c = N);
    # §3.4: t_pass = 0.63 and 0.79 us at 20 m/s
    assert collision_energy(SILICA, 1000, 1000, 10.0) / 1000 == pytest.approx(92.0e-15, rel=1e-3)
    assert mean_separation_energy(SILICA, 1250, 1250) == pytest.approx(85.6e-15 * 1250 / 1251, rel=1e-3)
    assert mean_separation_energy(SILICA, 2500, 2500) == pytest.approx(171.6e-15 * 2500 / 2506, rel=1e-3)
    assert passage_time(SILICA, 1250, 1250, 20.0) == pytest.approx(0.63e-6, rel=0.01)
    assert passage_time(SILICA, 2500, 2500, 20.0) == pytest.approx(0.79e-6, rel=0.01)


def test_unequal_energy_is_half_the_reduced_mass_times_v_squared():
    m_t, m_p = 2500 * GRAIN_MASS, 300 * GRAIN_MASS
    mu = m_t * m_p / (m_t + m_p)
    assert collision_energy(SILICA, 2500, 300, 10.0) == pytest.approx(0.5 * mu * 10.0**2, rel=1e-12)
    assert reduced_grains(2500, 300) == pytest.approx(2 * 2500 * 300 / 2800, rel=1e-15)
    # a projectile much smaller than the target: mu -> m_p, E -> (1/2) m_p v^2
    assert collision_energy(SILICA, 10**6, 10, 5.0) == pytest.approx(0.5 * 10 * GRAIN_MASS * 25.0, rel=1e-4)


def test_the_energy_is_the_scenes_kinetic_energy():
    """The scene (assembly.scene) gives the two aggregates the centre-of-mass frame's velocities: its kinetic
    energy is E, summed grain by grain."""
    target = Aggregate(random_cluster(60, seed=1), SILICA, 60, 0.28, 0)
    projectile = Aggregate(random_cluster(20, seed=2), SILICA, 20, 0.28, 0)
    scene = collision_setup(target, 7.0, seed=3, projectile=projectile)
    kinetic = 0.5 * GRAIN_MASS * float((scene.velocities**2).sum())
    assert kinetic == pytest.approx(collision_energy(SILICA, 60, 20, 7.0), rel=1e-12)
    assert abs(scene.velocities[:, 0].sum()) < 1e-12 * 7.0 * 80  # no net momentum (equal grains)
    assert scene.velocities[0, 0] - scene.velocities[-1, 0] == pytest.approx(7.0, rel=1e-12)


def test_separation_energy_and_energy_ratio():
    e_break = SILICA.quoted_e_break
    assert e_break == pytest.approx(68.46e-18, rel=1e-3)
    assert pair_separation_energy(SILICA, 2500, 150) == pytest.approx(2650 * e_break, rel=1e-12)
    assert mean_separation_energy(SILICA, 2500, 150) == pytest.approx(1325 * e_break, rel=1e-12)
    # E / E_sep = 2 Q_R m_g / E_break, Q_R = (1/2) mu v^2 / (m_t + m_p) (Leinhardt & Stewart 2012)
    n_t, n_p, v = 2500, 150, 20.0
    mu = GRAIN_MASS * n_t * n_p / (n_t + n_p)
    q_r = 0.5 * mu * v**2 / (GRAIN_MASS * (n_t + n_p))
    ratio = collision_energy(SILICA, n_t, n_p, v) / mean_separation_energy(SILICA, n_t, n_p)
    assert ratio == pytest.approx(2 * q_r * GRAIN_MASS / e_break, rel=1e-12)


def test_passage_time_is_the_smaller_aggregates():
    r_small = 0.76e-6 * (150 / 0.28) ** (1 / 3)
    assert passage_time(SILICA, 2500, 150, 10.0) == pytest.approx(r_small / 10.0, rel=1e-12)
    assert passage_time(SILICA, 150, 2500, 10.0) == passage_time(SILICA, 2500, 150, 10.0)


def test_scaling_grains_and_variable():
    assert scaling_grains(2500, 300) == 2800
    assert scaling_grains(2500, 300, "smaller") == 600
    with pytest.raises(ValueError, match="scaling size"):
        scaling_grains(2500, 300, "larger")
    # the paper's s = E / (E_sep (2N)^alpha (A/A_orig)^beta)
    assert scaling_variable(3.0, 2500.0, 2 / 3, 0.5, 0.8) == pytest.approx(3.0 / 2500 ** (2 / 3) / 0.5**0.8, rel=1e-14)
    assert mass_ratio(2500, 625) == 0.25
