"""The early stop: a run ends once its outcome, N1 and N2, has settled.

The collision deck (liggghts_templates/collision.lmp.j2) checks every `check_interval` the two
largest fragments N1, N2 (compute dust/fragments, the analysis' contact criterion). It keeps a
reference: the N1 + N2 and N1 - N2 of the last check at which either had moved by more than
`outcome_tolerance` x (all grains) from the reference before it. The run ends at the first check,
at least `min_time` in, that lies `settle_time` or more after the reference was taken: N_s
(Eq. 17) and X (Eq. 16), which are 1 - (N1 + N2)/2N and (N1 - N2)/2N, have both stayed within
`outcome_tolerance` of their value at that time over the whole window. Everything is in whole grains,
so the deck and this module decide alike to the last grain.

`stop_index` replays the rule on a series of checks; benchmarks/paper_cost.py uses it to ask what a rule
would have given on runs that ran the paper's full 60 us, and tests/test_settle.py checks that the
deck stops where the replay says.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["tolerance_grains", "stop_index"]


def tolerance_grains(outcome_tolerance: float, n_grains_total: int) -> float:
    """The rule's tolerance in grains: a change of N1 + N2 or N1 - N2 larger than this resets the window."""
    return outcome_tolerance * n_grains_total


def stop_index(times: ArrayLike, n1: ArrayLike, n2: ArrayLike, n_grains_total: int, *, outcome_tolerance: float,
               settle_time: float, min_time: float) -> int | None:
    """Index of the check at which the rule ends the run, or None if it never does within the series.

    `times` [s] are the checks (the first is the run's start, the reference's first value), `n1`, `n2` the
    two largest fragments there; `n_grains_total` = 2N."""
    t = np.asarray(times, dtype=np.float64)
    total = np.asarray(n1, dtype=np.int64) + np.asarray(n2, dtype=np.int64)
    diff = np.asarray(n1, dtype=np.int64) - np.asarray(n2, dtype=np.int64)
    tol = tolerance_grains(outcome_tolerance, n_grains_total)
    ref_total, ref_diff, ref_time = total[0], diff[0], t[0]
    for k in range(1, len(t)):
        if abs(total[k] - ref_total) > tol or abs(diff[k] - ref_diff) > tol:
            ref_total, ref_diff, ref_time = total[k], diff[k], t[k]
        if t[k] - ref_time >= settle_time * (1.0 - 1e-9) and t[k] >= min_time * (1.0 - 1e-9):
            return k
    return None
