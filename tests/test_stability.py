"""Hard cases for the integrator: the paper's fastest, least damped collision, head-on and grazing.

At 30 m/s with A = 0.5 A_orig grains meet at the highest speeds of the study; a grazing collision
(b = 0.5 (R_1 + R_2)) adds shear and spin. Energy must still close to 1e-3 at every frame.
"""

import pytest

from conftest import run_sweep

pytestmark = pytest.mark.engine

SWEEP = """\
name: hard
store: store
axes:
  n_grains: [100]
  velocity: [30.0]
  damping_ratio: [0.5]
  repeats: 1
  impact_parameter: [0.0, 0.5]
numerics:
  timestep: 50.0e-12
  duration: 1.5e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
  friction: {mode}
"""


@pytest.mark.parametrize("mode", ["static", "kinetic"])
def test_fastest_collision_closes_energy(tmp_path, mode):
    runs = run_sweep(tmp_path, SWEEP.format(mode=mode), "hard", timeout=300)
    assert len(runs) == 2
    for _, summary in runs:
        assert summary["n_atoms"] == 200
        assert abs(summary["closure_error"]) <= 1e-3
        assert abs(summary["closure_error_max"]) <= 1e-3
        # the study's strongest collision shatters these small aggregates (paper Fig. 6: N_s -> 1)
        assert summary["final_Ns"] > 0.8
