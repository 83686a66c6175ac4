"""The target's fate and the outcome class (analysis/mass_transfer.py): one synthetic fragment set per class,
a target of 60 grains and a projectile of 20 (TOLERANCE: 2 grains)."""

import numpy as np
import pytest

from dustcampaign.analysis.mass_transfer import CLASSES, outcome_class, target_fate


def fragments(*pieces: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Labels and homes of fragments given as (target grains, projectile grains), labelled in that order."""
    labels = np.concatenate([np.full(t + p, k) for k, (t, p) in enumerate(pieces)])
    home = np.concatenate([np.r_[np.zeros(t, int), np.ones(p, int)] for t, p in pieces])
    return labels, home


# (fragments, class, remnant mass, transferred, target mass lost) in grains
CASES = {
    "sticking": ([(60, 19), (0, 1)], 79, 19, 0),
    "bouncing": ([(60, 1), (0, 18), (0, 1)], 61, 1, 0),
    "mass transfer": ([(60, 8), (0, 3), (0, 3), (0, 3), (0, 3)], 68, 8, 0),
    "erosion": ([(50, 2), (5, 0), (5, 0)] + [(0, 1)] * 18, 52, 2, 10),
    "fragmentation": ([(20, 4), (15, 6), (0, 10)] + [(1, 0)] * 25, 24, 4, 40),
}


@pytest.mark.parametrize("expected", sorted(CASES))
def test_one_synthetic_fragment_set_per_class(expected):
    pieces, remnant, transferred, lost = CASES[expected]
    labels, home = fragments(*pieces)
    assert (home == 0).sum() == 60 and (home == 1).sum() == 20
    fate = target_fate(labels, home)
    assert (fate.remnant_mass, fate.transferred_mass, fate.target_mass_lost) == (remnant, transferred, lost)
    assert fate.target_mass_change == remnant - 60
    assert outcome_class(fate) == expected


def test_every_class_is_tested():
    assert set(CASES) == set(CLASSES)


def test_the_remnant_is_the_largest_fragment_holding_target_grains():
    # the projectile leaves whole (20 grains) and is the largest fragment; the target is in pieces of 15
    labels, home = fragments((0, 20), (15, 0), (15, 0), (15, 0), (15, 0))
    fate = target_fate(labels, home)
    assert fate.remnant_mass == 15 and fate.transferred_mass == 0 and fate.target_mass_lost == 45
    assert fate.projectile_piece_mass == 20
    assert outcome_class(fate) == "fragmentation"


def test_masses_weigh_the_grains_and_the_order_of_grains_does_not_matter():
    labels, home = fragments((60, 8), (0, 12))
    rng = np.random.default_rng(0)
    order = rng.permutation(len(labels))
    fate = target_fate(labels[order], home[order], np.full(len(labels), 2.5e-15))
    assert fate.remnant_mass == pytest.approx(68 * 2.5e-15) and fate.transferred_mass == pytest.approx(8 * 2.5e-15)
    assert fate.target_mass == pytest.approx(60 * 2.5e-15) and fate.projectile_mass == pytest.approx(20 * 2.5e-15)
    # the projectile's largest piece (12 of 20) left whole enough, but the target gained 8 grains: not a bounce
    assert outcome_class(fate) == "mass transfer"


def test_equal_sizes_read_as_the_paper_does():
    # fusion: one body of both aggregates; two survivors: bouncing; shattered: fragmentation
    assert outcome_class(target_fate(*fragments((100, 100)))) == "sticking"
    assert outcome_class(target_fate(*fragments((98, 3), (2, 97)))) == "bouncing"
    assert outcome_class(target_fate(*fragments(*[(10, 10)] * 10))) == "fragmentation"


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="length"):
        target_fate([0, 0], [0])
    with pytest.raises(ValueError, match="home"):
        target_fate([0, 0], [0, 2])
    with pytest.raises(ValueError, match="no grain of the target"):
        target_fate([0, 0], [1, 1])
