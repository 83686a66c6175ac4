"""One score per reading of the paper's model, from its cells (one measured number per statement of the
paper), and the rule that ranks the readings. Pure: numbers in, numbers out.

A cell holds our value with its standard error, the paper's value where the paper gives a number, and a
bound: the cell is met when our value lies within [low, high] (the value itself, not a band of errors;
the errors are shown beside it; a bound "> 0" is met above 0 only). A cell without a bound is shown and
not scored.

Ranking rule (fixed before any run; printed above the table of benchmarks/results/model_identification.md):
1. A reading whose timestep cell (N_s at its dt against dt/2, N = 300) is met ranks before every reading
   whose is not met or not run (the default changes only to a reading converged in dt).
2. Then more scored cells met within their bounds ranks first (a cell not run counts as not met).
3. Ties: the smaller root mean square of log(ours / paper) over the scored cells that have a paper value
   (a cell of the other sign than the paper's counts as |log| = 6.91, that of a ratio of 1e-3).
Every cell counts once, whatever its statement; the identifying and the validating cells met are also
counted apart.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

ROLES = {"identify": "identifies (chose the stiffness factors of reading 4)",
         "validate": "validates only (not used to choose anything)",
         "numerics": "numerics (the timestep convergence every reading must pass)"}
SIGN_MISMATCH_LOG = math.log(1e-3)  # |log(ours/paper)| of a cell whose sign is not the paper's

RANKING_RULE = __doc__.split("Ranking rule ", 1)[1].split(":\n", 1)[1].strip()


@dataclass(frozen=True)
class Cell:
    statement: str  # "Table 1", "Fig. 9", "Fig. 10", "§3.1", "Fig. 6", "beta", "timestep"
    name: str  # e.g. "f_n, A_orig [pJ]"
    role: str  # a key of ROLES
    value: float | None  # ours; None when not run
    se: float | None = None  # its standard error
    paper: float | None = None  # the paper's number, where it gives one
    low: float | None = None  # the bound; both None: not scored
    high: float | None = None
    bound_text: str = ""  # the bound in words, for the table
    low_open: bool = False  # met only above `low` ("> 0"), not at it

    @property
    def scored(self) -> bool:
        return self.low is not None or self.high is not None

    @property
    def met(self) -> bool:
        if not self.scored or self.value is None or not math.isfinite(self.value):
            return False
        above = self.low is None or self.value > self.low or (self.value == self.low and not self.low_open)
        return above and (self.high is None or self.value <= self.high)

    @property
    def ratio(self) -> float | None:
        if self.value is None or not self.paper:
            return None
        return self.value / self.paper

    @property
    def log_ratio(self) -> float | None:
        ratio = self.ratio
        if ratio is None or not math.isfinite(ratio):
            return None
        return math.log(ratio) if ratio > 0 else SIGN_MISMATCH_LOG

    def to_dict(self) -> dict:
        return {**asdict(self), "met": self.met, "scored": self.scored, "ratio": self.ratio}


def relative(paper: float, fraction: float) -> tuple[float, float, str]:
    """(low, high, text) of 'within `fraction` of the paper's value' (either sign)."""
    ends = sorted((paper * (1.0 - fraction), paper * (1.0 + fraction)))
    return ends[0], ends[1], f"within {100 * fraction:g} %"


def reading_score(cells: list[Cell]) -> dict:
    """The score of one reading: cells met of those scored (all, identifying, validating), the rms of
    log(ours/paper) over the scored cells with a paper value that were run, and whether its timestep cell
    is met."""
    scored = [c for c in cells if c.scored]
    logs = [c.log_ratio for c in scored if c.log_ratio is not None]
    timestep = [c for c in scored if c.role == "numerics"]
    return {"met": sum(c.met for c in scored), "scored": len(scored),
            "not_run": sum(c.value is None for c in scored),
            "met_identify": sum(c.met for c in scored if c.role == "identify"),
            "scored_identify": sum(c.role == "identify" for c in scored),
            "met_validate": sum(c.met for c in scored if c.role == "validate"),
            "scored_validate": sum(c.role == "validate" for c in scored),
            "rms_log_ratio": math.sqrt(sum(x * x for x in logs) / len(logs)) if logs else math.inf,
            "converged_in_dt": bool(timestep) and all(c.met for c in timestep)}


def rank_key(score: dict) -> tuple:
    return (not score["converged_in_dt"], -score["met"], score["rms_log_ratio"])


def rank(scores: dict[str, dict]) -> list[str]:
    """The readings' names, best first, by RANKING_RULE (names in order break exact ties)."""
    return sorted(scores, key=lambda name: (*rank_key(scores[name]), name))


def identification_key(cells: list[Cell]) -> tuple:
    """How reading 4's grid points are compared: RANKING_RULE's steps 2 and 3 on the identifying cells only."""
    score = reading_score([c for c in cells if c.role == "identify"])
    return (-score["met"], score["rms_log_ratio"])
