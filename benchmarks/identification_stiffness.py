"""Reading 4: the static springs' stiffness factors, identified on the statements that identify (Table 1,
Fig. 9, Fig. 10), with an uncertainty.

Two stages on Table 1's scene (N = 1250, 20 m/s, both dampings), each point at its own timestep
(identification_plan.candidate_timestep):
1. the coarse grid, sliding factor in COARSE_SLIDING x twisting factor in COARSE_TWISTING, 2 orientations;
2. the 3 x 3 points around its best, each factor x 2/3, 1, 3/2, at 4 orientations (the orientations of a
   candidate's Table 1, so the identified point's runs are its Table 1 runs).
A point is better when more of its identifying cells are met, ties by the rms of log(ours/paper) over them
(identification_score.identification_key). The identified pair is the best refined point; its
uncertainty is the spread of the pairs chosen with one orientation left out in turn (the jackknife
choices), beside the grid's own step (x 1.5).
"""

from __future__ import annotations

from identification_plan import coarse_grid, refined_grid
from identification_score import identification_key
from identification_statements import fig9_cells, fig10_cells, seeds_of, select, table1_cells


def identifying_cells(runs: list[dict]) -> list:
    return table1_cells(runs) + fig9_cells(runs) + fig10_cells(runs)


def best_point(points: dict[tuple[float, float], list[dict]]) -> tuple[float, float] | None:
    """The grid point whose runs meet the identifying statements best (None if none has runs)."""
    measured = {p: runs for p, runs in points.items() if runs}
    if not measured:
        return None
    return min(measured, key=lambda p: (*identification_key(identifying_cells(measured[p])), p))


def jackknife_choices(points: dict[tuple[float, float], list[dict]]) -> list[tuple[float, float]]:
    """The best point chosen with each orientation left out in turn."""
    seeds = sorted({s for runs in points.values() for s in seeds_of(runs)})
    choices = []
    for left_out in seeds:
        kept = set(seeds) - {left_out}
        choice = best_point({p: select(runs, seeds=kept) for p, runs in points.items()})
        if choice is not None:
            choices.append(choice)
    return choices


TORQUES = ("t_s", "t_t")  # the Table 1 channels the springs' stiffness moves most


def point_summary(runs: list[dict]) -> dict:
    """A grid point's runs, identifying cells met, their rms log ratio, and ours over the paper's for the
    torque channels of Table 1 (key "t_s, A_orig [pJ]" and so on; None where not run)."""
    key = identification_key(identifying_cells(runs))
    torques = {cell.name: (cell.value / cell.paper if cell.value is not None else None)
               for cell in table1_cells(runs) if cell.name.split(",")[0] in TORQUES}
    return {"runs": len(runs), "identify_met": -key[0], "identify_rms_log_ratio": key[1], "torques_over_paper": torques}


def identify(coarse: dict[tuple[float, float], list[dict]],
             refined_runs_of) -> dict:
    """The two stages' results: `coarse` maps each coarse point to its runs; `refined_runs_of(points)`
    gives the runs of the refined points (run or read from the store by the caller)."""
    out = {"coarse": {f"{s:g}/{t:g}": point_summary(runs) for (s, t), runs in coarse.items()}}
    centre = best_point(coarse) if all(coarse.get(p) for p in coarse_grid()) else None
    out["coarse_best"] = centre
    if centre is None:
        return out
    refined = refined_runs_of(refined_grid(centre))
    out["refined"] = {f"{s:g}/{t:g}": point_summary(runs) for (s, t), runs in refined.items()}
    if not all(refined.values()):
        return out
    out["identified"] = best_point(refined)
    out["jackknife_choices"] = jackknife_choices(refined)
    return out
