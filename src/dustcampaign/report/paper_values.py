"""The paper's numbers, in one place: what Umstätter & Urbassek (2021) state and the report compares with.

Each value carries the section, figure or table it is from. The paper's design (its sizes, velocities,
dampings and orientations) is not restated here: it is campaigns/paper.yaml's, read through the sweep
reader (`paper_design`), so the campaign that is run and the design the report holds it against are one.
It holds values only; it computes and draws nothing.
"""

from __future__ import annotations

import functools

from ..paths import CAMPAIGNS_DIR
from ..workflow.sweep import load_sweep

__all__ = ["PAPER_CAMPAIGN", "PAPER_SWEEP_FILE", "paper_design", "PAPER_ALPHA", "PAPER_ALPHA_RANGE", "PAPER_BETA",
           "PAPER_RUNS", "PAPER_TABLE1_SET", "PAPER_TABLE1", "FIG9_SETS", "FIG10_SETS", "FIG11_PANELS",
           "FIG11_TIME_SCALE", "PAPER_PASSAGE_20", "PAPER_SECTION31", "PAPER_INPUTS", "PAPER_E_PER_GRAIN_10",
           "PAPER_CONTACTS", "PAPER_TIMES", "PAPER_DENSITY_TIMES"]

PAPER_CAMPAIGN = "paper"  # the campaign of the paper's own design
PAPER_SWEEP_FILE = CAMPAIGNS_DIR / "paper.yaml"


@functools.cache
def paper_design() -> dict:
    """The paper's design (Sect. 2.3) as campaigns/paper.yaml gives it: {"n_grains", "velocity",
    "damping_ratio": the axes' values, "orientations": how many orientations each set has}."""
    axes = load_sweep(PAPER_SWEEP_FILE).axes
    return {"n_grains": list(axes.n_grains), "velocity": list(axes.velocity),
            "damping_ratio": list(axes.damping_ratio), "orientations": len(axes.repeats)}


# Sect. 3.2, Figs. 7-8: the exponents of the collapse
PAPER_ALPHA = 2.0 / 3.0  # Sect. 3.2: "the best results were achieved with alpha in the range 0.6-0.7"
PAPER_ALPHA_RANGE = (0.6, 0.7)  # Sect. 3.2
PAPER_BETA = 0.8  # Fig. 8
# Sect. 2.3: "The results presented below are all averages over these 10 simulations"; a value of the
# paper is then a mean of 10 runs, whose standard error we estimate from our own scatter per run
PAPER_RUNS = 10
# Table 1 of the paper [pJ]: N = 1250, v = 20 m/s, at 2 us, per A / A_orig (mean of its collisions)
PAPER_TABLE1_SET = {"n_grains": 1250, "velocity": 20.0}
PAPER_TABLE1 = {
    1.0: {"W_f_n_pJ": -192.83, "W_f_s_pJ": -190.28, "W_t_r_pJ": -4.03, "W_t_s_pJ": 28.63, "W_t_t_pJ": -20.48,
          "collision_energy_pJ": 459.69, "E_kin_pJ": 78.67, "E_rot_pJ": 3.20, "E_diss_pJ": 378.99, "E_fin_pJ": 460.86},
    0.5: {"W_f_n_pJ": -147.11, "W_f_s_pJ": -215.04, "W_t_r_pJ": -2.22, "W_t_s_pJ": 25.60, "W_t_t_pJ": -18.64,
          "collision_energy_pJ": 459.69, "E_kin_pJ": 98.76, "E_rot_pJ": 4.04, "E_diss_pJ": 357.40, "E_fin_pJ": 460.20},
}
# Figs. 9 and 10: (panel, N, v, A) of each panel
FIG9_SETS = (("a", 1250, 20.0, 0.5), ("b", 1250, 20.0, 1.0), ("c", 3750, 10.0, 1.0))
FIG10_SETS = (("a", 1250, 20.0, 0.5), ("b", 1250, 20.0, 1.0))
# Fig. 11: (panel, what varies, the fixed N, v, A)
FIG11_PANELS = (("a", "velocity", {"n_grains": 2500, "damping_ratio": 0.75}),
                ("b", "n_grains", {"velocity": 20.0, "damping_ratio": 1.0}),
                ("c", "damping_ratio", {"n_grains": 2500, "velocity": 20.0}))
FIG11_TIME_SCALE = 0.2  # (c): "negligibly affected" read as times to E_kin = E/2 within 20 % of each other
PAPER_PASSAGE_20 = {1250: 0.63e-6, 2500: 0.79e-6, 3750: 0.9e-6}  # Sect. 3.4, at 20 m/s
# Sect. 3.1: (N, v, A) of the collision, the paper's N_1 / 2N, its words
PAPER_SECTION31 = ((3750, 10.0, 1.0, 0.48, "\"around 52 % of the grains were ejected from the merged cluster\""),
                   (3750, 30.0, 1.0, 0.034,
                    "\"At 30 m/s, only 3.4 % of the grains are retained in the largest fragment\""))
# Sect. 2.2-2.3: the paper's inputs, from the campaign's material: N -> (R [um], E_sep [fJ]); E per grain at 10 m/s
PAPER_INPUTS = {1250: (12.51, 85.6), 2500: (15.77, 171.6), 3750: (18.05, 257.0)}
PAPER_E_PER_GRAIN_10 = 92.0  # fJ: "For a velocity of v = 10 m/s, it is E = 92.0 N fJ"
PAPER_CONTACTS = {1250: 1251, 2500: 2506, 3750: 3754}
# the times of the paper's snapshots [s]
PAPER_TIMES = (0.0, 2e-6, 4e-6, 10e-6, 50e-6)  # Fig. 2 a-e
PAPER_DENSITY_TIMES = (0.0, 1e-6, 2e-6, 3e-6, 10e-6)  # Figs. 3 and 4 a-e (Fig. 5: 1, 2, 3 us)
