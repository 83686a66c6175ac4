"""What the identification of the paper's model runs: the candidate readings, the timestep each uses, and
the run sets (sweeps) that each statement of the paper is measured on.

A candidate is a reading of the model: a set of sweep `numerics` keys (README "Model", native/README.md).
Every run uses the default protocol of campaigns/paper.yaml (its stop settings, departed grains removed,
at most 60 us) at the candidate's timestep, so that the end of a run is the end of the campaign's runs;
only the timestep study uses its own protocol (benchmarks/timestep_convergence.py: N = 300, 10 us, no
early stop).

The timestep of a candidate (`candidate_timestep`) is the largest of 50 ps (the paper's), 25 ps, 12.5 ps,
... at which the sweep's check of the static springs (model/timestep_limits.py) raises neither an error
nor a warning at A_orig, the strongest damping of the study (the shortest relaxation time of the
springs' dashpots): a stiffer spring runs at a smaller step, so every candidate is resolved alike.

Run sets are shared between statements: Table 1, Fig. 9 and Fig. 10 are read from the same runs, which
are also 8 of the 60 runs of beta (N = 1250, 15 sets x 4 orientations), and those 60 are Fig. 6's runs of
N = 1250. A run is identified by its spec, not by the sweep that asked for it, so a run two statements
need is made once, and a killed identification continues where it stopped (the store keeps what is done).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import yaml

from dustcampaign.model.materials import resolve_material
from dustcampaign.model.timestep_limits import spring_timestep_problems
from dustcampaign.workflow.runner import deck_parameters
from dustcampaign.workflow.sweep import Sweep, expand

REPO = Path(__file__).resolve().parent.parent
PAPER_SWEEP = yaml.safe_load((REPO / "campaigns" / "paper.yaml").read_text())
PAPER_VELOCITIES = tuple(PAPER_SWEEP["axes"]["velocity"])  # 10 ... 30 m/s
PAPER_DAMPINGS = tuple(PAPER_SWEEP["axes"]["damping_ratio"])  # 0.5, 0.75, 1.0
BASE_TIMESTEP = 50e-12  # the paper's
SMALLEST_TIMESTEP = 50e-12 / 64

# ---------------------------------------------------------------------------
# the candidates
# ---------------------------------------------------------------------------
CDT = {"rolling_twisting_friction": "cdt"}
CRITICAL = {"sliding_stiffness": "critical", "twisting_stiffness": "critical"}
FIXED_CANDIDATES: dict[str, dict] = {
    "default": {},  # static springs, elastic reset, spring damping A, Y x 0.5 everywhere
    "kinetic": {"friction": "kinetic"},  # the paper's equations as written, regularised
    "cdt-static": CDT,  # reading 1: one kinetic torque along the relative spin, static sliding spring
    "cdt-kinetic": {**CDT, "friction": "kinetic"},  # reading 1 with the kinetic sliding law
    "static-sliding-kinetic-torques": {"rolling_twisting_friction": "kinetic"},  # the torques' two laws, split
    "history": {"spring_reset": "history"},  # reading 2: LIGGGHTS' tangential_model_history
    "critical": CRITICAL,  # reading 3: Wada et al.'s critical displacements
}
# reading 4: the static springs' stiffness factors, identified on Table 1, Fig. 9 and Fig. 10 (stiffness.py);
# each of these is that pair of factors on top of its other keys ("twisting": False drops the twisting
# factor, which a reading without a twisting spring does not use)
IDENTIFIED_CANDIDATES: dict[str, tuple[dict, bool]] = {
    "stiffness-identified": ({}, True),
    "history-stiffness-identified": ({"spring_reset": "history"}, True),
    "cdt-static-sliding-identified": (CDT, False),
}
# reading 4's coarse grid (Table 1's scene, 2 orientations), refined around its best point by these ratios
COARSE_SLIDING = (1.0, 3.0, 5.0, 8.0)
COARSE_TWISTING = (1.0, 3.0, 5.0)
REFINE_RATIOS = (2.0 / 3.0, 1.0, 1.5)
GRID_ORIENTATIONS = (0, 1)
# the refinement's centre assumed by a dry run before the coarse grid has run: the quick scan of issue 25
ASSUMED_BEST = (5.0, 3.0)


def stiffness_keys(sliding: float, twisting: float | None) -> dict:
    keys = {"sliding_stiffness_factor": float(sliding)}
    if twisting is not None:
        keys["twisting_stiffness_factor"] = float(twisting)
    return keys


def grid_name(sliding: float, twisting: float) -> str:
    return f"stiffness-s{sliding:g}-t{twisting:g}"


def coarse_grid() -> list[tuple[float, float]]:
    return [(s, t) for s in COARSE_SLIDING for t in COARSE_TWISTING]


def refined_grid(best: tuple[float, float]) -> list[tuple[float, float]]:
    """The 3 x 3 points around `best`, each factor times REFINE_RATIOS, to two significant digits."""
    return [(float(f"{best[0] * a:.2g}"), float(f"{best[1] * b:.2g}")) for a in REFINE_RATIOS for b in REFINE_RATIOS]


def candidate_numerics(name: str, identified: tuple[float, float] | None) -> dict:
    """The numerics keys of a candidate; an identified one needs the identified factors (`identified`)."""
    if name in FIXED_CANDIDATES:
        return dict(FIXED_CANDIDATES[name])
    if name in IDENTIFIED_CANDIDATES:
        keys, with_twisting = IDENTIFIED_CANDIDATES[name]
        if identified is None:
            raise ValueError(f"{name}: the stiffness factors are not identified yet (run the stiffness grid first)")
        return {**keys, **stiffness_keys(identified[0], identified[1] if with_twisting else None)}
    raise KeyError(name)


ALL_CANDIDATES = (*FIXED_CANDIDATES, *IDENTIFIED_CANDIDATES)


# ---------------------------------------------------------------------------
# the timestep of a candidate
# ---------------------------------------------------------------------------
def _spec(numerics: dict, n_grains: int = 1250, velocity: float = 20.0, damping: float = 1.0):
    sweep = Sweep.model_validate({"name": "timestep-check", "axes": {"n_grains": [n_grains], "velocity": [velocity],
                                                                     "damping_ratio": [damping]},
                                  "numerics": numerics})
    return expand(sweep, resolve_material(sweep.material))[0]


def candidate_timestep(numerics: dict) -> float:
    """The largest BASE_TIMESTEP / 2^k at which the static springs of the reading pass the sweep's check
    without error or warning at A_orig (see the module docstring)."""
    dt = BASE_TIMESTEP
    while dt >= SMALLEST_TIMESTEP:
        spec = _spec({**numerics, "timestep": dt})
        problem, warned = spring_timestep_problems(spec.material_obj(), dt, deck_parameters(spec, 2)["contact"])
        if problem is None and not warned:
            return dt
        dt /= 2.0
    raise ValueError(f"no timestep down to {SMALLEST_TIMESTEP:g} s resolves the springs of {numerics}")


# ---------------------------------------------------------------------------
# the run sets
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class RunSet:
    """One sweep of a candidate: its axes and numerics (the candidate's keys on the protocol's)."""

    scene: str  # what it is for: "table1", "section31", "beta", "fig6-2500", "timestep-50ps", ...
    axes: dict
    numerics: dict

    def sweep_text(self, candidate: str) -> str:
        return yaml.safe_dump({"name": self.sweep_name(candidate), "axes": self.axes, "numerics": self.numerics},
                              sort_keys=False)

    def sweep_name(self, candidate: str) -> str:
        """Unique per content, so that a changed protocol never meets the store's file of an earlier one."""
        digest = hashlib.sha256(json.dumps([self.axes, self.numerics], sort_keys=True).encode()).hexdigest()[:8]
        return f"id-{candidate}-{self.scene}-{digest}"

    def sweep(self, candidate: str) -> Sweep:
        return Sweep.model_validate(yaml.safe_load(self.sweep_text(candidate)))


def protocol(numerics: dict, timestep: float) -> dict:
    """campaigns/paper.yaml's numerics at `timestep`, with the candidate's keys."""
    return {**PAPER_SWEEP["numerics"], "timestep": timestep, **numerics}


TABLE1_AXES = {"n_grains": [1250], "velocity": [20.0], "damping_ratio": [0.5, 1.0]}
SECTION31_AXES = {"n_grains": [3750], "velocity": [10.0, 30.0], "damping_ratio": [1.0], "repeats": [0, 1]}
BETA_AXES = {"n_grains": [1250], "velocity": list(PAPER_VELOCITIES), "damping_ratio": list(PAPER_DAMPINGS),
             "repeats": [0, 1, 2, 3]}
# Fig. 6 on a reduced grid: N = 1250 (beta's runs: every velocity and damping of the paper, 4 orientations).
# FIG6_EXTRA_AXES (N = 2500 at 2 orientations) would add 90 runs, 60 % of a reading's cost: not in this
# round; N = 3750 (the size that fragments least) is left out.
FIG6_EXTRA_AXES = {"n_grains": [2500], "velocity": list(PAPER_VELOCITIES), "damping_ratio": list(PAPER_DAMPINGS),
                   "repeats": [0, 1]}
TIMESTEP_STUDY = {"n": 300, "velocity": 7.0, "damping": 1.0, "repeats": 16, "duration": 10e-6}


def timestep_numerics(numerics: dict, dt: float) -> dict:
    """The numerics of benchmarks/timestep_convergence.py's sweeps, key for key (so their runs are shared)."""
    return {"timestep": dt, "duration": TIMESTEP_STUDY["duration"], "thermo_interval": 10e-9,
            "dump_interval": 0.25e-6, "early_stop": {"enabled": False}, **numerics}


TABLE1_ORIENTATIONS = (0, 1, 2, 3)
# --tiny: every run set at N = 40 and a few microseconds, to show end to end that the scoring reads real runs
TINY_GRAINS, TINY_DURATION, TINY_VELOCITIES, TINY_SEEDS = 40, 3.6e-6, (10.0, 20.0, 30.0), [0, 1]


def tiny(run_set: RunSet) -> RunSet:
    axes = {**run_set.axes, "n_grains": [TINY_GRAINS], "repeats": TINY_SEEDS}
    if len(axes["velocity"]) > len(TINY_VELOCITIES):
        axes["velocity"] = list(TINY_VELOCITIES)
    duration = TINY_DURATION if run_set.numerics["duration"] > TINY_DURATION else run_set.numerics["duration"] / 5
    return RunSet(run_set.scene, axes, {**run_set.numerics, "duration": duration})


def table1_set(numerics: dict, timestep: float, orientations=TABLE1_ORIENTATIONS, scale: str = "paper") -> RunSet:
    """Table 1's scene (also Fig. 9's and Fig. 10's, and reading 4's grid)."""
    run_set = RunSet("table1", {**TABLE1_AXES, "repeats": list(orientations)}, protocol(numerics, timestep))
    return tiny(run_set) if scale == "tiny" else run_set


def run_sets(numerics: dict, timestep: float, scale: str = "paper") -> dict[str, list[RunSet]]:
    """Statement -> the run sets it is read from, for a candidate with `numerics` at `timestep`; `scale`
    "tiny" makes every set tiny (and Fig. 6 beta's runs alone)."""
    num = protocol(numerics, timestep)
    table1 = table1_set(numerics, timestep)
    beta = RunSet("beta", BETA_AXES, num)
    study = TIMESTEP_STUDY
    steps = [RunSet(f"timestep-{dt * 1e12:g}ps".replace(".", "p"),
                    {"n_grains": [study["n"]], "velocity": [study["velocity"]], "damping_ratio": [study["damping"]],
                     "repeats": study["repeats"]}, timestep_numerics(numerics, dt))
             for dt in (timestep, timestep / 2.0)]
    sets = {"table1": [table1], "fig9": [table1], "fig10": [table1],
            "section31": [RunSet("section31", SECTION31_AXES, num)],
            "fig6": [beta],
            "beta": [beta], "timestep": steps}
    if scale == "tiny":
        sets = {name: [tiny(s) for s in found] for name, found in sets.items()}
        sets["fig6"] = sets["beta"]
    return sets


STATEMENTS = ("table1", "fig9", "fig10", "beta", "fig6", "section31", "timestep")  # shared runs first
