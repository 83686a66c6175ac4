"""Grains that have left for good leave the integration (analysis.departure, compute dust/fragments,
collision.lmp.j2 with remove_departed), and the analysis still counts them."""

import numpy as np
import pytest

from conftest import run_sweep
from dustcampaign.analysis.departure import closest_gap, departed
from dustcampaign.analysis.energy import rotational_energy, translational_energy

R, M = 0.76e-6, 4e-15
D = 2.0 * R * 1.02  # a contact cut-off
BIG = 10  # grains of the two large fragments the cases below add far away, so that the others may leave


def with_two_large_fragments(x, v, labels):
    """The case plus two fragments of BIG grains 1000 R away on either side along z, flying off along z at 100 m/s
    (they stay, being the largest two)."""
    x, v, labels = np.asarray(x, float), np.asarray(v, float), np.asarray(labels)
    line = np.arange(BIG)[:, None] * np.array([2 * R, 0, 0])
    far = np.concatenate([line + [0, 0, 1000 * R], line + [0, 0, -1000 * R]])
    top = labels.max() + 1
    away = np.concatenate([np.tile([0, 0, 100.0], (BIG, 1)), np.tile([0, 0, -100.0], (BIG, 1))])
    return (np.concatenate([x, far]), np.concatenate([v, away]),
            np.concatenate([labels, np.full(BIG, top), np.full(BIG, top + 1)]))


def rule(x, v, labels, energy=0.0, omegas=None):
    x, v, labels = with_two_large_fragments(x, v, labels)
    w = np.zeros_like(x) if omegas is None else np.concatenate([omegas, np.zeros((2 * BIG, 3))])
    return departed(labels, x, v, w, R, M, D, energy)[:-2 * BIG]


def test_a_receding_monomer_beyond_reach_has_left_and_an_approaching_one_has_not():
    # a dimer at rest at the origin, and three monomers 10 grain radii away along +x, +y, -z
    x = np.array([[-R, 0, 0], [R, 0, 0], [10 * R, 0, 0], [0, 10 * R, 0], [0, 0, -10 * R]])
    v = np.array([[0, 0, 0], [0, 0, 0], [5.0, 0, 0], [0, -5.0, 0], [1.0, -2.0, -3.0]])
    labels = np.array([0, 0, 1, 2, 3])
    got = rule(x, v, labels)
    # recedes / comes back / recedes although it also moves sideways; the dimer stays at rest beside the one coming
    assert got.tolist() == [False, False, True, False, True]


def test_the_closest_gap_is_the_least_over_time_by_brute_force():
    rng = np.random.default_rng(7)
    a, b = rng.normal(size=(400, 3)), rng.normal(size=(400, 3))
    s = rng.uniform(0.0, 1.5, size=400) * np.linalg.norm(b, axis=1)  # growing slower and faster than parting
    t = np.linspace(0.0, 200.0, 400_001)
    got = closest_gap(a, b, s)
    for k in range(len(a)):
        h = np.linalg.norm(a[k] + b[k] * t[:, None], axis=1) - s[k] * t
        if s[k] >= np.linalg.norm(b[k]):
            assert got[k] == -np.inf
        else:
            assert got[k] == pytest.approx(h.min(), abs=1e-6)
            assert got[k] <= h.min() + 1e-12
    assert closest_gap([[3.0, 4.0, 0.0]], [[0.0, 0.0, 0.0]], [0.0]).tolist() == [5.0]  # at rest together


def test_a_monomer_passing_by_leaves_and_one_passing_close_stays():
    # a dimer at rest at the origin; a monomer 20 R up the y axis flies along -x past it, 20 R or 3 R away
    for height, leaves in ((20 * R, True), (3 * R, False)):
        x = np.array([[-R, 0, 0], [R, 0, 0], [30 * R, height, 0]])
        v = np.array([[0, 0, 0], [0, 0, 0], [-5.0, 0, 0]])
        assert rule(x, v, np.array([0, 0, 1]))[2] == leaves


def test_a_monomer_within_reach_stays_however_fast_it_recedes():
    x = np.array([[-R, 0, 0], [R, 0, 0], [2 * R + D, 0, 0]])  # the gap to the dimer's bounding sphere < D
    v = np.array([[0, 0, 0], [0, 0, 0], [100.0, 0, 0]])
    assert not rule(x, v, np.array([0, 0, 1]))[2]


def test_a_fragment_that_spreads_faster_than_the_monomer_recedes_keeps_it():
    # the dimer's grains move apart at 4 m/s each, faster than the monomer's 3 m/s: it could still be hit
    x = np.array([[-R, 0, 0], [R, 0, 0], [20 * R, 0, 0]])
    v = np.array([[-4.0, 0, 0], [4.0, 0, 0], [3.0, 0, 0]])
    assert not rule(x, v, np.array([0, 0, 1]))[2]
    v[2, 0] = 4.5
    assert rule(x, v, np.array([0, 0, 1]))[2]


def test_a_rigid_turn_does_not_spread_a_fragment():
    # a dimer turning rigidly about z, its grains at 3 m/s, and a monomer 30 R away drifting off at 1 m/s: the
    # turn moves no grain away from the dimer's centre, so the monomer leaves, unless the dimer's grains also
    # move apart faster than the monomer drifts off (here along its axis, at 1.5 m/s each; the departure energy
    # lets it count as cold)
    spin = 3.0 / R
    x = np.array([[-R, 0, 0], [R, 0, 0], [30 * R, 0, 0]])
    w = np.array([[0, 0, spin], [0, 0, spin], [0, 0, 0]])
    for apart, leaves in ((0.0, True), (1.5, False)):
        v = np.array([[-apart, -3.0, 0], [apart, 3.0, 0], [1.0, 0, 0]])
        assert rule(x, v, np.array([0, 0, 1]), energy=1.0, omegas=w)[2] == leaves


def test_two_monomers_on_a_collision_course_stay():
    x = np.array([[0, 0, 0], [20 * R, 0, 0]])
    v = np.array([[1.0, 0, 0], [-1.0, 0, 0]])
    assert rule(x, v, np.array([0, 1])).tolist() == [False, False]
    assert rule(x, -v, np.array([0, 1])).tolist() == [True, True]


def test_a_cold_dimer_leaves_a_hot_one_stays_and_the_two_largest_never_leave():
    # a dimer 40 R from a monomer at rest, flying off at 5 m/s; its grains vibrate along its axis at +-u
    x = np.array([[40 * R, 0, 0], [42 * R, 0, 0], [0, 0, 0]])
    labels = np.array([0, 0, 1])
    for u, leaves in ((0.01, True), (1.0, False)):
        v = np.array([[5.0 - u, 0, 0], [5.0 + u, 0, 0], [0, 0, 0]])
        e_int = M * u * u  # two grains, each m u^2 / 2
        assert rule(x, v, labels, energy=2 * M * 0.01**2)[:2].tolist() == [leaves, leaves], e_int
    # alone with a monomer, the dimer is the largest fragment and the monomer the second: neither leaves
    v = np.array([[5.0, 0, 0], [5.0, 0, 0], [-5.0, 0, 0]])
    assert not departed(labels, x, v, np.zeros_like(x), R, M, D, 1.0).any()
    # a spinning monomer is still a monomer: no internal energy
    assert rule(x[2:], np.array([[0, 0, -5.0]]), np.array([0]), omegas=np.array([[0, 0, 1e7]])).tolist() == [True]


SWEEP = """
name: departure_{flag}
material: silica
store: store
axes:
  n_grains: [100]
  velocity: [30.0]
  damping_ratio: [1.0]
  repeats: 1
numerics:
  duration: 3.0e-6
  dump_interval: 0.1e-6
  remove_departed: {flag}
  early_stop: {{enabled: false, check_interval: 0.1e-6}}
"""


@pytest.mark.engine
def test_removing_departed_grains_keeps_the_outcome_and_the_energy_balance(tmp_path):
    from dustcampaign.analysis.fragments import fragment_labels
    from dustcampaign.analysis.summary import analyze_run
    from dustcampaign.engine.contact_graph import DEFAULT_TOL
    from dustcampaign.io.dumps import read_thermo
    from dustcampaign.io.runfile import RunFile
    from dustcampaign.model.materials import resolve_material

    silica = resolve_material("silica")
    r, m = silica.grain_radius, silica.grain_mass
    (tmp_path / "kept").mkdir()
    (tmp_path / "gone").mkdir()
    (kept_dir, kept), = run_sweep(tmp_path / "kept", SWEEP.format(flag="false"))
    (gone_dir, gone), = run_sweep(tmp_path / "gone", SWEEP.format(flag="true"))
    thermo = read_thermo(gone_dir / "log.liggghts")
    n_left = int(thermo["n_left"][-1])
    assert n_left > 20  # the case does remove grains
    # the outcome and the balance of the run that kept every grain (round-off aside: deleting reorders the
    # force sums, so the runs part once the collision is chaotic)
    assert gone["n_fragments"] == pytest.approx(kept["n_fragments"], abs=3)
    assert gone["final_Ns"] == pytest.approx(kept["final_Ns"], abs=0.02)
    assert gone["final_X"] == pytest.approx(kept["final_X"], abs=0.02)
    assert gone["table1"]["E_diss"] == pytest.approx(kept["table1"]["E_diss"], rel=1e-3)
    assert gone["closure_error_max"] < 1e-3
    with RunFile(gone_dir / "run.h5") as rf:
        frames = [rf.frame(i, extra=[]) for i in range(rf.n_frames)]
    assert int((~frames[-1].present).sum()) == n_left
    # the grains missing from a frame are exactly those the rule flags in the frame before (a check is a dump)
    removed_energy = 0.0
    for before, after in zip(frames, frames[1:], strict=False):
        ok = before.present
        labels = fragment_labels(before.positions[ok], r, DEFAULT_TOL)
        flagged = departed(labels, before.positions[ok], before.velocities[ok], before.omegas[ok], r, m,
                           2.0 * r * (1.0 + DEFAULT_TOL), silica.e_break)
        left_now = ok & ~after.present
        assert np.array_equal(np.flatnonzero(ok)[flagged], np.flatnonzero(left_now))
        removed_energy += (translational_energy(before.velocities[left_now], m).sum()
                           + rotational_energy(before.omegas[left_now], m, r).sum())
    # the kinetic energy the deck banked is that of the grains in their last frame
    assert thermo["e_left"][-1] == pytest.approx(removed_energy, rel=1e-9)
    # the engine's fragments count those that left, as the analysis does: N1, N2 and the count on every frame
    series = analyze_run(gone_dir / "run.h5", series=True)["series"]
    for k, frame in enumerate(frames):
        row = np.flatnonzero(thermo["Step"] == frame.step)[-1]  # (a check's step is shown again after it)
        assert (thermo["n1"][row], thermo["n2"][row], thermo["n_fragme"][row]) == (
            series["N1"][k], series["N2"][k], series["n_fragments"][k])
