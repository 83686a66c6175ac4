"""The paper's Table 1 collision (N = 1250, v = 20 m/s, at 2 us) with the default model, two orientations per
damping: every channel against the paper's means over its collisions.

The default reading (README "Model") puts the normal force channel and the kinetic energy left within 10 % of
the paper's at both dampings, the sliding force channel within 10 % at A_orig and 12 % at 0.5 A_orig, and the
rolling torque within 25 %; the sliding and twisting
torques stay below the paper's (ours 0.50-0.66 and 0.36-0.54 of them over four orientations,
benchmarks/results/model_identification_round1.md): the paper's torques lie between our static springs and the
kinetic law, which no reading reaches. Those two are pinned to the band they have, so that a change of the
model that moves them shows here.
"""

import json

import numpy as np
import pytest

from conftest import run_sweep
from dustcampaign.report.paper_values import PAPER_TABLE1

pytestmark = pytest.mark.engine

SWEEP = """\
name: table1
store: store
axes:
  n_grains: [1250]
  velocity: [20.0]
  damping_ratio: [0.5, 1.0]
  repeats: 2
numerics:
  timestep: 50.0e-12
  duration: 2.05e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.05e-6
"""
# Table 1 entry -> (our summary key, relative bound against the paper's value); f_s at 0.5 A_orig is 0.90 of
# the paper's over four orientations (0.98 at A_orig), so its bound is 12 %
WITHIN = {"W_f_n_pJ": ("f_n", 0.10), "W_f_s_pJ": ("f_s", 0.12), "E_kin_pJ": ("E_kin", 0.10),
          "W_t_r_pJ": ("t_r", 0.25), "E_diss_pJ": ("E_diss", 0.03), "E_fin_pJ": ("E_fin", 0.01)}
BELOW = {"W_t_s_pJ": ("t_s", 0.35, 0.85), "W_t_t_pJ": ("t_t", 0.25, 0.75)}  # (key, lowest, highest ratio)


@pytest.fixture(scope="module")
def table1_runs(tmp_path_factory):
    runs = run_sweep(tmp_path_factory.mktemp("table1"), SWEEP, "table1")
    assert len(runs) == 4
    by_damping: dict[float, list[dict]] = {}
    for run_dir, summary in runs:
        spec = json.loads((run_dir / "spec.json").read_text())["spec"]
        assert summary["table1"]["time"] == pytest.approx(2e-6, rel=1e-6)
        by_damping.setdefault(spec["damping_ratio"], []).append(summary["table1"])
    return by_damping


@pytest.mark.parametrize("damping", [1.0, 0.5])
def test_force_channels_and_kinetic_energy_match_table1(table1_runs, damping):
    paper = PAPER_TABLE1[damping]
    runs = table1_runs[damping]
    assert np.mean([r["E"] for r in runs]) * 1e12 == pytest.approx(paper["collision_energy_pJ"], rel=1e-3)
    for entry, (key, bound) in WITHIN.items():
        ours = np.mean([r[key] for r in runs]) * 1e12
        assert ours == pytest.approx(paper[entry], rel=bound), entry


@pytest.mark.parametrize("damping", [1.0, 0.5])
def test_sliding_and_twisting_torques_stay_below_table1(table1_runs, damping):
    paper = PAPER_TABLE1[damping]
    runs = table1_runs[damping]
    for entry, (key, lowest, highest) in BELOW.items():
        ratio = np.mean([r[key] for r in runs]) * 1e12 / paper[entry]
        assert lowest < ratio < highest, (entry, ratio)
