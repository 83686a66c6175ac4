"""The target's fate and the outcome class (analysis/mass_transfer.py): one synthetic fragment set per class,
a target of 60 grains and a projectile of 20 (TOLERANCE: 2 grains)."""

import json

import numpy as np
import pytest

from conftest import run_sweep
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


REAL_TINY_SWEEP = """\
name: classes
material: silica
store: store
axes:
  n_grains: [60]
  projectile_grains: [20]
  velocity: [0.5, 2.0, 4.0, 15.0]
numerics:
  timestep: 50.0e-12
  duration: 4.0e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
  remove_departed: true
  early_stop: {enabled: true, settle_time: 0.5e-6, check_interval: 0.1e-6, min_time: 1.0e-6}
"""
# measured here (orientation 0): at 0.5 m/s one body of 80 grains; at 2 m/s a remnant of 71 grains holding 18 of the
# projectile's and 53 of the target's; at 4 m/s 47 (8 + 39, the target lost 21); at 15 m/s nothing above 2 grains
REAL_TINY_CLASSES = {0.5: "sticking", 2.0: "mass transfer", 4.0: "erosion", 15.0: "fragmentation"}


@pytest.mark.engine
def test_real_tiny_runs_of_four_classes(tmp_path):
    """A target of 60 grains and a projectile of 20 (about 30 s of engine time in all): a class per velocity."""
    from dustcampaign.store.store import SPEC_FILE

    runs = run_sweep(tmp_path, REAL_TINY_SWEEP, "classes")
    assert len(runs) == 4
    found = {}
    for run_dir, summary in runs:
        spec = json.loads((run_dir / SPEC_FILE).read_text())["spec"]
        assert (spec["n_grains"], spec["projectile_grains"], summary["n_atoms"]) == (60, 20, 80)
        fate = summary["target_fate"]
        grain = fate["target_mass"] / 60
        assert fate["projectile_mass"] == pytest.approx(20 * grain, rel=1e-12)
        assert fate["remnant_mass"] == pytest.approx(fate["remnant_target_mass"] + fate["transferred_mass"], rel=1e-12)
        found[spec["velocity"]] = (summary["outcome_class"], round(fate["target_mass_change"] / grain))
    assert {v: cls for v, (cls, _) in found.items()} == REAL_TINY_CLASSES
    assert found[0.5][1] == 20 and found[2.0][1] > 2 and found[4.0][1] < -2 and found[15.0][1] < -30
