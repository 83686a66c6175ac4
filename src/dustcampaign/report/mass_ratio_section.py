"""The report's section on a campaign of two sizes (paper_report.campaign_section calls it): the outcome map,
the target's mass gain or loss against velocity per mass ratio, and whether a scaling variable collapses the
unequal runs onto the equal ones.

The collapse (report.mass_ratio.collapse_onto_equal) is fitted for both choices of the N in N^alpha
(model.pair.scaling_grains: N_t + N_p, and 2 min(N_t, N_p)) on the campaign's runs and, where the records folder
has them, the equal-size runs of another campaign (the paper's) made with the same sweep settings, at the
campaign's dampings and orientation seeds: with one target size alone the two choices are nearly degenerate, and
other equal sizes, whose N is 2N under both, tell them apart. The verdict rule is COLLAPSE_RULE, in one place.

It reads run records and the campaign table and writes Markdown through the campaign's section; it computes no
physics of its own beyond what report.mass_ratio and report.scaling compute.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pandas as pd

from ..analysis.mass_transfer import CLASSES, FRAGMENTED_SHARE, INTACT_SHARE, TOLERANCE
from ..errors import DustError
from ..model.contact_model import OPTIONAL_DEFAULTS
from ..model.pair import SCALING_SIZES
from ..store.records import campaign_records
from ..store.settings import settings_difference
from .figures import collapse_figure
from .mass_ratio import CollapseFit, collapse_onto_equal, mass_change, outcome_map
from .results import records_table
from .scaling import alpha_only, fit_alpha, jackknife_scaling
from .text import fmt, md_table, plus_minus

__all__ = ["COLLAPSE_FACTOR", "COLLAPSE_RULE", "collapses", "equal_size_companions", "mass_ratio_section",
           "projectile_of"]

# a choice of N collapses the unequal runs onto the equal ones when S (report.scaling) of every curve at its
# fitted alpha, and S of the equal curves with each mass ratio's curve alone, are at most this many times the
# reference: S of the equal-size curves alone at their own fitted alpha, or 1 (agreement within the scatter)
# where there is one equal size only, or where the equal sizes collapse better than that
COLLAPSE_FACTOR = 2.0
SIZE_LABEL = {"total": "N = N_t + N_p", "smaller": "N = 2 min(N_t, N_p)"}
COLLAPSE_RULE = (f"A choice of N **collapses** the unequal runs onto the equal ones when the collapse quality S "
                 f"(as for Fig. 7: the mean squared difference of two curves over their summed variance, about 1 for "
                 f"curves within their scatter) of all curves at its fitted alpha, and that of the equal-size curves "
                 f"with each mass ratio's curve alone, are at most {COLLAPSE_FACTOR:g} times the reference S: that of "
                 "the equal-size curves alone at their own fitted alpha, or 1 where that is smaller or there is one "
                 "equal size only. Otherwise it **does not collapse** them.")


def projectile_of(spec: dict) -> int:
    """N_p of a run spec; an equal-size spec has no projectile_grains (its projectile is N)."""
    return spec.get("projectile_grains") or spec["n_grains"]


def _with_defaults(spec: dict) -> dict:
    """The spec with the model keys a record from before them lacks set to the default the engine ran them with
    (contact_model.OPTIONAL_DEFAULTS), so that two specs of one reading compare equal."""
    return {**spec, "numerics": {**OPTIONAL_DEFAULTS, **spec["numerics"]}}


def _collision(row) -> tuple:
    """One collision: target, projectile, v, A and orientation."""
    return (int(row.n_grains), int(row.projectile_grains), float(row.velocity), float(row.damping_ratio),
            int(row.orientation_seed))


def equal_size_companions(records_dir: Path, name: str, table: pd.DataFrame, specs: list[dict],
                          campaign: str) -> tuple[pd.DataFrame, str, dict]:
    """The equal-size runs of `campaign` in the records folder that may join `name`'s in the collapse fit: of
    the same sweep settings as `name`'s runs (material, protocol, model reading: store.settings, a key a record
    predates counted at its default), at a damping and an orientation seed `name` has, with a final N_s, and not
    a collision `name` has run itself (the same N, v, A and orientation: `name`'s own run counts, once).
    (their campaign table, a sentence saying which entered, {"shared": how many collisions both ran,
    "max_Ns_difference": the largest |N_s| difference between the two runs of one of them})."""
    none = table.iloc[:0]
    if name == campaign:
        return none, "none (this is that campaign)", {}
    records, _damaged = campaign_records(records_dir, campaign)
    if not records:
        return none, f"none: the records folder has no `{campaign}` campaign", {}
    seeds = set(table["orientation_seed"].tolist())
    dampings = set(table["damping_ratio"].tolist())
    reference = _with_defaults(specs[0])
    candidates = [r for r in records
                  if projectile_of(r["spec"]) == r["spec"]["n_grains"] and r["spec"]["orientation_seed"] in seeds
                  and r["spec"]["damping_ratio"] in dampings and r["run_id"] not in set(table["run_id"])
                  and isinstance(r["summary"].get("final_Ns"), (int, float)) and math.isfinite(r["summary"]["final_Ns"])
                  and settings_difference(_with_defaults(r["spec"]), reference) is None]
    where = (f"A = {', '.join(f'{a:g}' for a in sorted(dampings))} A_orig, orientation seeds "
             f"{', '.join(str(s) for s in sorted(seeds))} (the campaign's)")
    if not candidates:
        return none, f"none: `{campaign}` has no equal-size run of these sweep settings at {where}", {}
    found = records_table(candidates)
    ours = {_collision(r): r.final_Ns for r in table.itertuples()}
    twice = found.apply(lambda r: _collision(r) in ours, axis=1).to_numpy(dtype=bool)
    differences = [abs(r.final_Ns - ours[_collision(r)]) for r in found[twice].itertuples()]
    found = found[~twice].reset_index(drop=True)
    shared = {"shared": len(differences), "max_Ns_difference": max(differences, default=None)}
    if found.empty:
        return none, f"none: every equal-size run of `{campaign}` at {where} is a collision this campaign ran", shared
    sizes = "; ".join(f"N = {int(n)} at v = {', '.join(f'{v:g}' for v in sorted(g['velocity'].unique()))} m/s "
                      f"({len(g)} runs)" for n, g in found.groupby("n_grains"))
    return found, (f"{len(found)} runs of `{campaign}`, {sizes}, at {where}"
                   + (f"; {len(differences)} more of its runs are collisions this campaign ran itself (the same N, v, "
                      "A and orientation, under other code versions, so other run ids), which count once, as this "
                      f"campaign's: their final N_s differ by at most {max(differences):.3g}" if differences else "")), shared


def _equal(table: pd.DataFrame) -> pd.DataFrame:
    return table[table["projectile_grains"] == table["n_grains"]]


def _equal_reference(equal: pd.DataFrame, samples: int) -> dict:
    """alpha and S of the equal-size curves alone (N = 2N under either choice), with bootstrap and jackknife
    errors over the orientations; {"problem"} where they cannot be fitted (one equal size)."""
    if equal["n_grains"].nunique() < 2:
        return {"problem": f"one equal size only (N = {', '.join(str(int(n)) for n in sorted(equal['n_grains'].unique()))})"}
    try:
        fit = fit_alpha(equal, samples=samples)
    except DustError as exc:
        return {"problem": str(exc)}
    jack = jackknife_scaling(equal, fits=alpha_only)
    return {"alpha": fit.value, "stderr": fit.stderr, "jackknife_stderr": jack.get("alpha", {}).get("stderr"),
            "quality": fit.quality, "curves": fit.n_curves}


def collapses(fit: CollapseFit, reference_quality: float | None) -> tuple[bool, float]:
    """(whether `fit` collapses the unequal runs by COLLAPSE_RULE, the largest S it may have): S of all curves
    at the fit and the worst mass ratio's S, each at most COLLAPSE_FACTOR times max(reference S, 1)."""
    limit = COLLAPSE_FACTOR * max(reference_quality if reference_quality is not None else 1.0, 1.0)
    if fit.fit is None:
        return False, limit
    worst = max(fit.quality_per_ratio.values(), default=fit.fit.quality)
    return bool(fit.fit.quality <= limit and worst <= limit), limit


def _outcome_map_table(cells: pd.DataFrame) -> str:
    """The map as a table: a row per velocity, a column per mass ratio, each cell its majority class, share and
    runs (one table per target N and damping)."""
    ratios = sorted(cells["mass_ratio"].unique())
    out = []
    for (n, a), part in cells.groupby(["n_grains", "damping_ratio"], sort=True):
        rows = []
        for v, line in part.groupby("velocity", sort=True):
            by_ratio = {r.mass_ratio: r for r in line.itertuples()}
            rows.append([f"{v:g}"] + [f"{by_ratio[r].majority} {100 * by_ratio[r].share:.0f} % "
                                      f"({int(round(by_ratio[r].share * by_ratio[r].runs))}/{by_ratio[r].runs})"
                                      if r in by_ratio else "" for r in ratios])
        out.append(f"Target N = {int(n)}, A = {a:g} A_orig; columns: the mass ratio N_p/N_t (N_p = "
                   f"{', '.join(str(round(r * n)) for r in ratios)}):\n\n"
                   + md_table(["v [m/s]", *(f"{r:.3g}" for r in ratios)], rows))
    return "\n".join(out)


def _mass_change_table(change: pd.DataFrame) -> str:
    rows = [[f"{r.mass_ratio:.3g}", int(round(r.mass_ratio * r.n_grains)), f"{r.velocity:g}", int(r.runs),
             f"{r.mass_change:+.4f}" + (f" ± {r.mass_change_se:.4f}" if math.isfinite(r.mass_change_se) else ""),
             f"{r.transferred_share:.3f}", f"{r.lost_share:.4f}"]
            for r in change.sort_values(["n_grains", "damping_ratio", "mass_ratio", "velocity"]).itertuples()]
    return md_table(["N_p/N_t", "N_p", "v [m/s]", "runs", "G / M_t", "transferred / M_p", "lost / M_t"], rows)


def _fit_row(fit: CollapseFit, verdict: str) -> list:
    if fit.fit is None:
        return [SIZE_LABEL[fit.size], f"not determined: {fit.problem}", "", "", fmt(fit.quality_at_paper_alpha), "",
                verdict]
    worst = max(fit.quality_per_ratio.items(), key=lambda kv: kv[1], default=(math.nan, math.nan))
    return [SIZE_LABEL[fit.size], plus_minus(fit.fit.value, fit.fit.stderr),
            f"± {fit.jackknife_stderr:.3f}" if math.isfinite(fit.jackknife_stderr) else "n/a",
            fmt(fit.fit.quality), fmt(fit.quality_at_paper_alpha),
            f"{fmt(worst[1])} (N_p/N_t = {worst[0]:.3g})" if math.isfinite(worst[1]) else "n/a", verdict]


def _alone(sec, files: dict) -> str:
    """What `campaign figures` found fitting the campaign's runs alone (its collapse_onto_equal.json), where it did."""
    if "collapse_json" not in files:
        return ""
    fits = {f["size"]: f for f in json.loads(Path(files["collapse_json"]).read_text()) if "alpha" in f}
    if not fits:
        return ""
    return ("On this campaign's runs alone (`campaign figures`, "
            f"[{Path(files['collapse_json']).name}]({os.path.relpath(files['collapse_json'], sec.md_root)})): "
            + "; ".join(f"{SIZE_LABEL[size]}: alpha = {plus_minus(f['alpha']['value'], f['alpha']['stderr'])}, "
                        f"S = {fmt(f['alpha']['quality'])}" for size, f in fits.items())
            + "; with one target size the two choices are nearly degenerate (each finds its own alpha), which the "
            "equal-size runs of other sizes, 2N under both, resolve.")


def _collapse(sec, table: pd.DataFrame, companions: pd.DataFrame, entered: str, samples: int, files: dict) -> None:
    sec.add("#### Does a scaling variable collapse the unequal runs onto the equal ones?", "",
            "N_s at the end of the runs against s = E / (E_sep N^alpha) (E in the centre-of-mass frame, E_sep of the "
            "pair's mean size: model.pair), alpha fitted to collapse every (N_t, N_p) curve at each A as alpha is for "
            "Fig. 7, for two choices of N: N_t + N_p (the merged body's grains) and 2 min(N_t, N_p) (the smaller "
            "aggregate's collision zone); both are the paper's 2N for equal sizes. Errors: the bootstrap over the "
            f"orientations ({samples} resamples) and the jackknife, each orientation left out in turn, as for the "
            "paper's alpha.", "",
            f"Runs in the fit: this campaign's {len(table)} ({table['projectile_grains'].nunique()} projectile sizes, "
            f"of which {len(_equal(table))} runs of equal sizes); equal-size runs "
            f"of another campaign: {entered}.", "")
    combined = pd.concat([table, companions], ignore_index=True) if len(companions) else table
    equal = _equal(combined)
    reference = _equal_reference(equal, samples)
    fits = [collapse_onto_equal(combined, size=size, samples=samples) for size in SCALING_SIZES]
    ref_quality = reference.get("quality")
    rows, data, verdicts = [], {}, []
    for fit in fits:
        ok, limit = collapses(fit, ref_quality)
        word = "**collapses**" if ok else "**does not collapse**"
        rows.append(_fit_row(fit, word))
        data[fit.size] = {**fit.as_dict(), "collapses": ok, "limit": limit}
        if fit.fit is None:
            verdicts.append(f"{SIZE_LABEL[fit.size]}: alpha not determined ({fit.problem}): {word} the unequal runs "
                            "onto the equal ones.")
            continue
        worst = max(fit.quality_per_ratio.items(), key=lambda kv: kv[1], default=(math.nan, fit.fit.quality))
        jack = f"; jackknife ± {fit.jackknife_stderr:.3f}" if math.isfinite(fit.jackknife_stderr) else ""
        line = (f"{SIZE_LABEL[fit.size]}: alpha = {plus_minus(fit.fit.value, fit.fit.stderr)} (bootstrap{jack}), S = {fmt(fit.fit.quality)} over all curves, worst mass ratio "
                f"{worst[0]:.3g} with S = {fmt(worst[1])}, against the limit {fmt(limit)} (the larger "
                f"{max(fit.fit.quality, worst[1]) / limit:.2f} times it): {word} the unequal runs onto the equal ones")
        if "alpha" in reference:
            gap = fit.fit.value - reference["alpha"]
            err = math.hypot(fit.fit.stderr, reference["stderr"])
            line += (f"; alpha {gap:+.3f} from the equal sizes' alone"
                     + (f" ({abs(gap) / err:.1f} combined bootstrap errors)" if err > 0 and math.isfinite(err) else ""))
        verdicts.append(line + ".")
    found = {f.size: f for f in fits if f.fit is not None}
    if len(found) == 2:
        better, other = sorted(found.values(), key=lambda f: f.fit.quality)
        factor = other.fit.quality / better.fit.quality if better.fit.quality > 0 else math.inf
        told = factor > COLLAPSE_FACTOR
        verdicts.append(f"Between the two: {SIZE_LABEL[better.size]} collapses better, S = {fmt(better.fit.quality)} "
                        f"against {fmt(other.fit.quality)} ({factor:.2f} times); "
                        + ("told apart (more than " if told else "not told apart (at most ")
                        + f"{COLLAPSE_FACTOR:g} times).")
        data["better"], data["told_apart"] = better.size, told
    if "alpha" in reference:
        ref_text = (f"The equal-size curves alone ({reference['curves']} sizes): alpha = "
                    f"{plus_minus(reference['alpha'], reference['stderr'])} (jackknife "
                    + (f"± {reference['jackknife_stderr']:.3f}" if reference.get("jackknife_stderr") else "n/a")
                    + f"), S = {fmt(reference['quality'])} there: the reference S.")
    else:
        ref_text = f"The equal-size curves alone are not fitted ({reference['problem']}): the reference S is 1."
    sec.add(ref_text, "",
            *([_alone(sec, files), ""] if _alone(sec, files) else []),
            md_table(["N in N^alpha", "alpha ± bootstrap", "jackknife", "S at the fit", "S at alpha = 2/3",
                      "worst mass ratio's S", "verdict"], rows),
            COLLAPSE_RULE, "", "The verdict lines:", "", *(f"- {v}" for v in verdicts), "")
    data["reference"] = reference
    data["verdicts"] = verdicts
    data["companion_runs"] = companions["run_id"].tolist() if len(companions) else []
    data["runs"] = int(len(combined))
    sec.data["mass_ratio"]["collapse"] = data
    path = collapse_figure(combined, {f.size: f.fit.value for f in fits if f.fit is not None},
                           f"{sec.name}: N_s against E / (E_sep N^alpha), each choice of N at its fitted alpha",
                           sec.fig_dir / "collapse_with_equal_sizes.png")
    sec.figure(path, f"{sec.name}: the collapse onto the equal sizes")


def mass_ratio_section(sec, table: pd.DataFrame, specs: list[dict], files: dict, records_dir: Path,
                       samples: int, equal_campaign: str) -> None:
    """The mass-ratio section of a campaign of two sizes into `sec` (section.Section: add, figure,
    data): the outcome map (figure and table), the target's mass change (figure and table) and the collapse."""
    cells = outcome_map(table)
    change = mass_change(table)
    sec.data["mass_ratio"] = {"outcome_map": cells.to_dict(orient="records"),
                              "mass_change": change.to_dict(orient="records")}
    sec.add("### Mass ratio: what a projectile of another size does to the target", "",
            "Each run is classified by the target's fate at its end (analysis/mass_transfer.py; Güttler et al. 2010): "
            f"**fragmentation** when the target's largest remnant L keeps less than {FRAGMENTED_SHARE:g} of the "
            f"target's mass M_t; **sticking** when L holds at least {1 - TOLERANCE:g} of the projectile's mass M_p and "
            f"the target lost at most {TOLERANCE:g} M_p; **bouncing** when a piece of at least {INTACT_SHARE:g} M_p of "
            f"projectile mass leaves and the target's mass changed by at most {TOLERANCE:g} M_p; otherwise **mass "
            "transfer** when the target gained, **erosion** when it lost. The classes, in this order of ties: "
            + ", ".join(CLASSES) + ".", "")
    sec.add("#### The outcome map", "",
            "Velocity against the mass ratio N_p/N_t; each cell its majority class over the orientations, its share "
            "and its runs:", "", _outcome_map_table(cells))
    if "outcome_map" in files:
        sec.figure(files["outcome_map"], f"{sec.name}: outcome map")
    sec.add("#### The target's mass gain or loss", "",
            "G / M_t = (M_L - M_t) / M_t, the target's largest remnant against the target (> 0: a gain), mean ± "
            "standard error over the orientations; the projectile mass on the remnant over M_p, and the target mass "
            "not in it over M_t, means:", "", _mass_change_table(change))
    if "mass_change" in files:
        sec.figure(files["mass_change"], f"{sec.name}: the target's mass change")
    companions, entered, shared = equal_size_companions(records_dir, sec.name, table, specs, equal_campaign)
    sec.data["mass_ratio"]["shared_with_" + equal_campaign] = shared
    _collapse(sec, table, companions, entered, samples, files)
