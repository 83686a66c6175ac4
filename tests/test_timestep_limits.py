"""An impossible timestep or velocity is refused before anything runs, with the limit it breaks:
the Rayleigh time, the Hertz contact time at the fastest impact, and the neighbour skin."""

from __future__ import annotations

import pytest

from dustcampaign.errors import DustError
from dustcampaign.model.materials import SILICA
from dustcampaign.model.timestep_limits import MAX_TIME_FRACTION, hertz_time, timestep_problem
from dustcampaign.workflow.campaign import plan_campaign

SKIN = 0.3 * SILICA.grain_radius
SWEEP = """\
name: fast
axes:
  n_grains: [12]
  velocity: [{velocity}]
numerics:
  timestep: {timestep}
"""


def test_hertz_time_of_silica_grains():
    """2.87 (m*^2 / (r* Y*^2 v))^(1/5): 2.37 ns at 30 m/s, falling as v^(-1/5)."""
    assert hertz_time(SILICA, 30.0) == pytest.approx(2.3696e-9, rel=1e-4)
    assert hertz_time(SILICA, 30.0 * 32) == pytest.approx(hertz_time(SILICA, 30.0) / 2, rel=1e-12)


@pytest.mark.parametrize("timestep, velocity", [(50e-12, 30.0), (25e-12, 30.0), (150e-12, 30.0), (50e-12, 2.0)])
def test_the_studys_settings_pass(timestep, velocity):
    """The paper's 50 ps at its fastest 30 m/s, and every timestep benchmarks/speed_vs_error.py tries."""
    assert timestep_problem(SILICA, timestep, velocity, SKIN) is None


def test_a_timestep_beyond_the_rayleigh_limit_is_refused():
    timestep = 1.01 * MAX_TIME_FRACTION * SILICA.rayleigh_time
    problem = timestep_problem(SILICA, timestep, 10.0, SKIN)
    assert problem.startswith("key 'numerics.timestep'") and "Rayleigh time" in problem
    assert f"<= {MAX_TIME_FRACTION * SILICA.rayleigh_time:.3g} s" in problem


def test_a_billion_metres_per_second_is_refused_by_the_hertz_limit():
    problem = timestep_problem(SILICA, 50e-12, 1e9, SKIN)
    assert "Hertz contact time at 1e+09 m/s" in problem and "67%" in problem


def test_a_velocity_that_jumps_the_skin_in_one_step_is_refused():
    problem = timestep_problem(SILICA, 50e-12, 1e4, SKIN)
    assert problem.startswith("key 'axes.velocity'") and "neighbour skin" in problem


def test_campaign_run_refuses_before_anything_runs(tmp_path):
    sweep = tmp_path / "fast.yaml"
    sweep.write_text(SWEEP.format(velocity="1.0e9", timestep="50.0e-12"))
    with pytest.raises(DustError, match=r"fast.yaml: key 'numerics.timestep': .* Hertz"):
        plan_campaign(sweep, need_engine=False)
    assert not (tmp_path / "store").exists()


def test_a_timestep_many_times_the_limit_is_said_in_times_not_in_a_long_percentage():
    problem = timestep_problem(SILICA, 3.8e6, 10.0, SKIN)
    assert problem.startswith("key 'numerics.timestep': 3.8e+06 s is 4.9e+15 times the Rayleigh time of a grain")
    assert "%" not in problem.split(";")[0].split("more than")[0]


# ---- the static friction springs ----
SPRING_SWEEP = SWEEP.format(velocity=10.0, timestep=50e-12)


def test_default_springs_pass_silently(tmp_path, recwarn):
    path = tmp_path / "s.yaml"
    path.write_text(SPRING_SWEEP)
    plan_campaign(path, need_engine=False)
    assert not [w for w in recwarn.list if "spring" in str(w.message)]


def test_critical_sliding_spring_is_warned_about_at_50_ps(tmp_path):
    """k = F_yield / xi_crit is 2 pi^2 Mindlin's: its dashpot (c = k A) relaxes in m*/c = 124 ps at Y/2,
    2.5 steps of 50 ps."""
    path = tmp_path / "s.yaml"
    path.write_text(SPRING_SWEEP + "  sliding_stiffness: critical\n")
    with pytest.warns(UserWarning, match=r"sliding spring's damping \(m\*/c = 1.24e-10 s\).*2.5 steps"):
        plan_campaign(path, need_engine=False)


@pytest.mark.parametrize(("factor", "limit"), [(100, "relaxation time"), (1000, "period")])
def test_a_much_stiffer_sliding_spring_is_refused(tmp_path, factor, limit):
    path = tmp_path / "s.yaml"
    path.write_text(SPRING_SWEEP + f"  sliding_stiffness_factor: {factor}\n")
    with pytest.raises(DustError, match=f"numerics.timestep.*the {limit} .*static sliding spring"):
        plan_campaign(path, need_engine=False)
    path.write_text(SPRING_SWEEP + f"  sliding_stiffness_factor: {factor}\n  friction: kinetic\n")
    plan_campaign(path, need_engine=False)  # the kinetic law keeps no spring
