"""The early stop (dustcampaign.settle): the replay of the rule, and the deck that applies it in the engine."""

import numpy as np
import pytest

from conftest import run_sweep
from dustcampaign.settle import stop_index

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
  early_stop: {enabled: true, settle_time: 0.5e-6, check_interval: 0.1e-6, outcome_tolerance: 0.01, min_time: 1.0e-6}
"""


@pytest.mark.engine
def test_the_deck_stops_where_the_replay_of_its_own_fragments_says(tmp_path):
    from dustcampaign.dumps import read_thermo
    from dustcampaign.fragments import fragment_labels, fragment_summary
    from dustcampaign.materials import resolve_material
    from dustcampaign.runfile import RunFile

    radius = resolve_material("silica").grain_radius
    for run_dir, summary in run_sweep(tmp_path, SWEEP):
        thermo = read_thermo(run_dir / "log.liggghts")
        steps, n1, n2 = thermo["Step"], thermo["n1"], thermo["n2"]
        checks = steps % 2000 == 0  # 0.1 us of 50 ps steps
        k = stop_index(steps[checks] * 50e-12, n1[checks], n2[checks], 200, outcome_tolerance=0.01,
                       settle_time=0.5e-6, min_time=1e-6)
        assert k is not None
        assert steps[-1] == steps[checks][k] < 80000  # stopped early, exactly where the replay stops
        # the engine's fragments are the analysis' fragments (the same contact criterion), frame by frame
        with RunFile(run_dir / "run.h5") as rf:
            for i in range(0, rf.n_frames, 5):
                frame = rf.frame(i, extra=[])
                labels = fragment_labels(frame.positions[frame.present], radius)
                row = np.flatnonzero(steps == frame.step)[0]
                got = fragment_summary(labels)
                assert (got["n_fragments"], got["N1"], got["N2"]) == (thermo["n_fragme"][row], n1[row], n2[row])
        assert summary["final_time"] == pytest.approx(steps[-1] * 50e-12)
