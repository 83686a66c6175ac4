"""The paper's Table 1 collision (N = 1250, v = 20 m/s, 2 us), one orientation per damping: the energy
dissipated by 2 us and the kinetic energy left then, against the paper's means over its collisions.

Over ten orientations (campaigns/table1.yaml) E_diss(2 us) scatters by 0.2 %, so one orientation
stands for the mean. The split between the channels is not pinned: ours puts 14-21 % more into the
normal force and 13 % less into sliding than the paper (figures/table1/table1_vs_paper.md).
"""

import json

import pytest

from conftest import run_sweep
from dustcampaign.figures import PAPER_TABLE1

pytestmark = pytest.mark.engine

SWEEP = """\
name: table1
store: store
axes:
  n_grains: [1250]
  velocity: [20.0]
  damping_ratio: [0.5, 1.0]
  repeats: 1
numerics:
  timestep: 50.0e-12
  duration: 2.05e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.05e-6
"""


def test_dissipated_and_kinetic_energy_at_2_us_match_table1(tmp_path):
    runs = run_sweep(tmp_path, SWEEP, "table1")
    assert len(runs) == 2
    for run_dir, summary in runs:
        spec = json.loads((run_dir / "spec.json").read_text())["spec"]
        paper = PAPER_TABLE1[spec["damping_ratio"]]
        table1 = summary["table1"]
        assert table1["time"] == pytest.approx(2e-6, rel=1e-6)
        assert table1["E"] * 1e12 == pytest.approx(paper["collision_energy_pJ"], rel=1e-3)
        assert table1["E_diss"] * 1e12 == pytest.approx(paper["E_diss_pJ"], rel=0.02)
        assert table1["E_kin"] * 1e12 == pytest.approx(paper["E_kin_pJ"], rel=0.10)
        assert table1["E_fin"] * 1e12 == pytest.approx(paper["E_fin_pJ"], rel=0.01)
