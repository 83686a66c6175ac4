"""The early stop (dustcampaign.settle): the replay of the rule, and the deck that applies it in the engine."""

import numpy as np
import pytest

from conftest import run_sweep
from dustcampaign.analysis.settle import internal_energy, stop_index

RULE = {"outcome_tolerance": 0.01, "settle_time": 1.0, "min_time": 2.0}


def test_a_settled_outcome_stops_after_the_window_and_the_minimum_time():
    # 2N = 1000, so the tolerance is 10 grains; N1 + N2 = 1000 until t = 1.5, then 800 for good
    times = np.arange(0.0, 10.0, 0.5)
    n1 = np.where(times < 1.5, 500, 700)
    n2 = np.where(times < 1.5, 500, 100)
    k = stop_index(times, n1, n2, 1000, **RULE)
    assert times[k] == 2.5  # the reference was taken at 1.5, one settle_time before


def test_min_time_holds_back_a_run_settled_from_the_start():
    times = np.arange(0.0, 10.0, 0.5)
    k = stop_index(times, np.full(times.size, 600), np.full(times.size, 300), 1000, **RULE)
    assert times[k] == 2.0


def test_changes_within_the_tolerance_do_not_reset_the_window_but_their_sum_does():
    times = np.arange(0.0, 10.0, 0.5)
    # N1 grows one grain per check: within 10 grains of the reference for 10 checks (5 time units),
    # so the window (1.0) closes first at 2.0 (min_time); a rule with a long window sees the drift
    n1 = 600 + np.arange(times.size)
    n2 = np.full(times.size, 300)
    assert times[stop_index(times, n1, n2, 1000, **RULE)] == 2.0
    long_window = {**RULE, "settle_time": 6.0}
    # resets at 5.5 (11 grains past the reference at 0); the next window of 6.0 would end at 11.5
    assert stop_index(times, n1, n2, 1000, **long_window) is None


def test_a_change_of_x_alone_resets_the_window():
    # a grain moves from the second-largest to the largest fragment: N1 + N2 stays, N1 - N2 jumps by 2 x 20
    times = np.arange(0.0, 6.0, 0.5)
    n1 = np.where(times < 1.5, 500, 520)
    n2 = np.where(times < 1.5, 400, 380)
    assert times[stop_index(times, n1, n2, 1000, **RULE)] == 2.5


def test_an_outcome_that_never_settles_never_stops():
    times = np.arange(0.0, 10.0, 0.5)
    n1 = 400 + 20 * np.arange(times.size)
    assert stop_index(times, n1, np.zeros(times.size, dtype=int), 1000, **RULE) is None


def test_a_rigidly_moving_and_turning_fragment_has_no_internal_energy():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(40, 3)) * 1e-6
    spin = np.array([2e5, -1e5, 3e5])  # [1/s]
    v = np.array([3.0, -1.0, 0.5]) + np.cross(spin, x - x.mean(axis=0))
    w = np.tile(spin, (40, 1))  # every grain turns with the body
    e = internal_energy(np.zeros(40, dtype=int), x, v, w, 0.7e-6, 3e-15)
    rigid = 0.5 * 3e-15 * np.einsum("ij,ij->", v, v) + 0.5 * 0.4 * 3e-15 * 0.49e-12 * 40 * spin @ spin
    assert e[0] < 1e-12 * rigid


def test_two_grains_flying_apart_hold_their_relative_kinetic_energy():
    # two grains of mass m at +-u along x from their centre: E_int = 2 x m u^2 / 2, nothing of it rigid rotation;
    # a third grain is a fragment of its own (E_int = 0 whatever it does)
    m, u = 2e-15, 1.5
    x = np.array([[-1e-6, 0, 0], [1e-6, 0, 0], [5e-6, 5e-6, 0]])
    v = np.array([[-u, 0, 0], [u, 0, 0], [7.0, 0, 0]]) + np.array([0.3, 0.2, 0.1])
    w = np.array([[0, 0, 0], [0, 0, 0], [0, 1e6, 0]], dtype=float)
    e = internal_energy(np.array([0, 0, 1]), x, v, w, 0.7e-6, m)
    assert e == pytest.approx([m * u * u, 0.0], abs=1e-12 * m * u * u)


def test_a_hot_largest_fragment_holds_back_the_stop():
    times = np.arange(0.0, 10.0, 0.5)
    n1, n2 = np.full(times.size, 600), np.full(times.size, 300)
    e_break = 1e-16
    # the largest fragment cools from 10 to 0 E_break per grain, below 2 at t = 8.5
    e1 = np.maximum(10.0 - times, 0.0) * e_break * 600
    e2 = np.zeros(times.size)
    k = stop_index(times, n1, n2, 1000, e_int1=e1, e_int2=e2, e_break=e_break, internal_energy_limit=2.0, **RULE)
    assert times[k] == 8.5
    assert times[stop_index(times, n1, n2, 1000, **RULE)] == 2.0  # without the energy condition


SWEEP = """
name: settle
material: silica
store: store
axes:
  n_grains: [100]
  velocity: [10.0]
  damping_ratio: [1.0]
  repeats: 2
numerics:
  duration: 4.0e-6
  dump_interval: 0.1e-6
  early_stop: {enabled: true, settle_time: 0.5e-6, check_interval: 0.1e-6, outcome_tolerance: 0.01, min_time: 1.0e-6,
               internal_energy_limit: 2.0}
"""


def run_spec_material(run_dir):
    import json

    from dustcampaign.model.materials import material_from_dict

    return material_from_dict(json.loads((run_dir / "spec.json").read_text())["spec"]["material"])


@pytest.mark.engine
def test_the_deck_stops_where_the_replay_of_its_own_fragments_says(tmp_path):
    from dustcampaign.analysis.fragments import fragment_labels, fragment_summary
    from dustcampaign.io.dumps import read_thermo
    from dustcampaign.io.runfile import RunFile
    from dustcampaign.model.materials import resolve_material

    radius = resolve_material("silica").grain_radius
    stopped_early = 0
    for run_dir, summary in run_sweep(tmp_path, SWEEP):
        thermo = read_thermo(run_dir / "log.liggghts")
        steps, n1, n2 = thermo["Step"], thermo["n1"], thermo["n2"]
        checks = steps % 2000 == 0  # 0.1 us of 50 ps steps
        e_break = run_spec_material(run_dir).e_break
        k = stop_index(steps[checks] * 50e-12, n1[checks], n2[checks], 200, outcome_tolerance=0.01,
                       settle_time=0.5e-6, min_time=1e-6, e_int1=thermo["e_int1"][checks],
                       e_int2=thermo["e_int2"][checks], e_break=e_break, internal_energy_limit=2.0)
        # stopped early exactly where the replay stops, or (a collision that has not settled within the
        # 4 us: which one is chaos, a change of rounding moves it) ran its whole duration as the replay says
        if k is None:
            assert steps[-1] == 80000
        else:
            assert steps[-1] == steps[checks][k] < 80000
            stopped_early += 1
        # the engine's fragments are the analysis' fragments (the same contact criterion), frame by frame
        with RunFile(run_dir / "run.h5") as rf:
            for i in range(0, rf.n_frames, 5):
                frame = rf.frame(i, extra=[])
                labels = fragment_labels(frame.positions[frame.present], radius)
                row = np.flatnonzero(steps == frame.step)[0]
                got = fragment_summary(labels)
                assert (got["n_fragments"], got["N1"], got["N2"]) == (thermo["n_fragme"][row], n1[row], n2[row])
                if got["N1"] != got["N2"]:  # (equal sizes: either may come first)
                    ok = frame.present
                    energy = internal_energy(labels, frame.positions[ok], frame.velocities[ok], frame.omegas[ok],
                                             radius, resolve_material("silica").grain_mass)
                    assert thermo["e_int1"][row] == pytest.approx(energy[0], rel=1e-6, abs=1e-24)
                    assert thermo["e_int2"][row] == pytest.approx(energy[1], rel=1e-6, abs=1e-24)
        assert summary["final_time"] == pytest.approx(steps[-1] * 50e-12)
    assert stopped_early >= 1  # the stop itself was exercised
