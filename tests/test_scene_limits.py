"""A scene the engine cannot run, or whose aggregates would never meet, is refused before anything runs:
the neighbour skin and the gap against the smallest aggregate, the gap against the duration."""

from __future__ import annotations

import pytest

from dustcampaign.errors import DustError
from dustcampaign.model.materials import SILICA
from dustcampaign.model.scene_limits import aggregate_diameter, scene_problem
from dustcampaign.workflow.campaign import plan_campaign


def problem(skin=0.3, gap=0.2, duration=0.3e-6, velocities=(5.0, 10.0), n_grains=(30,)):
    return scene_problem(SILICA, list(n_grains), [0.28], list(velocities), skin, gap, duration)


def test_the_studys_scenes_pass():
    assert problem() is None
    assert problem(duration=60e-6, velocities=(10.0, 30.0), n_grains=(1250, 3750)) is None


def test_a_skin_beyond_the_smallest_aggregate_is_refused():
    assert aggregate_diameter(30, 0.28) == pytest.approx(9.50, abs=0.01)
    assert problem(skin=9.4) is None
    assert problem(skin=1e6, n_grains=(30, 3750)).startswith(
        "key 'numerics.neighbor_skin': 1e+06 grain radii is more than the smallest aggregate's diameter (9.5 grain "
        "radii)")


def test_a_gap_beyond_the_smallest_aggregate_is_refused():
    assert problem(gap=1e9).startswith("key 'numerics.gap': 1e+09 grain radii is more than the smallest aggregate's "
                                       "diameter (9.5 grain radii); use a gap of at most 9.5")


def test_a_gap_the_aggregates_cannot_close_within_the_duration_is_refused():
    """At 5 m/s, 3.95 grain radii (3.0 um) take 0.6 us: a 0.3 us run would end before they met."""
    assert problem(gap=1.9) is None
    assert problem(gap=2.0) == ("key 'numerics.gap': at 5 m/s the aggregates close the gap of 2 grain radii in "
                                "3.04e-07 s, not within the duration (3e-07 s): they would never meet; use a gap "
                                "below 1.97 grain radii or a longer duration")


def test_campaign_run_refuses_the_scene_before_anything_runs(tmp_path):
    sweep = tmp_path / "far.yaml"
    sweep.write_text("name: far\naxes: {n_grains: [30], velocity: [10.0]}\nnumerics: {gap: 1.0e9}\n")
    with pytest.raises(DustError, match=r"far.yaml: key 'numerics.gap': 1e\+09 grain radii"):
        plan_campaign(sweep, need_engine=False)
    assert not (tmp_path / "store").exists()
