"""The paper's exponents (Sect. 3.2, Figs. 7-8): alpha and beta of the collapse fitted by campaign figures
(scaling.fit_scaling), with the bootstrap and the jackknife over the orientations, against the paper's; the same
fit of X (Fig. 8a), beta at each size alone, and the exponents against the time N_s is read. Computes through
scaling; writes the tables and verdict lines into the campaign's Section."""

from __future__ import annotations

import json
import math

import pandas as pd

from ..errors import DustError
from .mass_ratio import has_two_sizes
from .paper_values import PAPER_ALPHA, PAPER_ALPHA_RANGE, PAPER_BETA
from .scaling import alpha_only, fit_beta, fits_at_paper_alpha, jackknife_scaling
from .section import Section, series_at, set_keys
from .statements import AGREES, DETECTABLE, DIFFERS, MATERIAL_FRACTION, SIGMAS
from .text import fmt as _fmt
from .text import md_table as _md_table
from .text import plus_minus as _pm

__all__ = ["add_fit", "add_x_and_size_fits", "add_exponents_by_time"]

READOUT_TIMES_US = (5.0, 10.0, 20.0, 40.0)  # when N_s is read for the exponents-by-time table
_US = 1e6


_PAPER_VALUE = {"alpha": f"{PAPER_ALPHA_RANGE[0]}-{PAPER_ALPHA_RANGE[1]} (2/3 used)", "beta": f"{PAPER_BETA}",
                "beta_at_paper_alpha": f"{PAPER_BETA}"}
_EXPONENT_WHERE = {"alpha": "Sect. 3.2, Fig. 7", "beta": "Fig. 8", "beta_at_paper_alpha": "Fig. 8"}
_EXPONENT_HEADER = ["exponent", "ours ± bootstrap", "16-84 %", "jackknife", "collapse quality S", "overlap", "paper",
                    "verdict"]


def _same_seeds_in_every_set(table: pd.DataFrame) -> bool:
    seeds = table.groupby(set_keys(table))["orientation_seed"].agg(lambda s: tuple(sorted(s)))
    return seeds.nunique() == 1


def _without_error_if_single_orientations(fits: dict, table: pd.DataFrame) -> None:
    """A set with one orientation leaves the bootstrap nothing to resample there: its spread would count only
    the sets with more, so without at least two orientations in every set there is no error, and no verdict."""
    if int(table.groupby(set_keys(table)).size().min()) < 2:
        for fit in fits.values():
            fit["stderr"], fit["interval"] = None, None


def _interval(fit: dict) -> str:
    """The 16-84 % interval of a fit's bootstrap, as the tables write it."""
    return f"{fit['interval'][0]:.3f} to {fit['interval'][1]:.3f}" if fit["interval"] else "n/a"


def _exponent_row(sec: Section, label: str, key: str, fit: dict) -> list:
    """The table row of one fitted exponent (fit: ExponentFit.as_dict() with "jackknife") against the paper's
    value of `key` (alpha, beta, beta_at_paper_alpha): **differs** when more than SIGMAS errors away by both
    the bootstrap and the jackknife, **at the edge** when by one. Its verdict line: beyond (or at the edge of)
    our error and more than MATERIAL_FRACTION from the paper's value (its range's nearer edge) differs, within
    it detectable only."""
    lo, hi = PAPER_ALPHA_RANGE if key == "alpha" else (PAPER_BETA, PAPER_BETA)
    gap = max(lo - fit["value"], fit["value"] - hi, 0.0)
    has_error = (fit["stderr"] is not None and math.isfinite(fit["stderr"])
                 and fit["stderr"] > 1e-9 * max(1.0, abs(fit["value"])))
    beyond = has_error and gap > SIGMAS * fit["stderr"]
    jack = fit["jackknife"]["stderr"] if has_error and fit.get("jackknife") else None
    jack_beyond = beyond if jack is None else gap > SIGMAS * jack
    apart = (f"{gap / fit['stderr']:.1f} sigma by the bootstrap" + (f", {gap / jack:.1f} by the jackknife"
                                                                     if jack else "")) if has_error else ""
    if beyond and jack_beyond:
        verdict = f"**differs**: {apart}"
    elif beyond or jack_beyond:  # the two errors disagree on it
        verdict = f"**at the edge of our error**: {apart}"
    elif has_error:
        verdict = "agrees within our error"
    else:
        verdict = "no error estimate (a set with one orientation)" + (f"; {gap:.3f} outside the paper's"
                                                                       if gap else "")
    # beyond our error but within MATERIAL_FRACTION of the paper's value (its range's nearer edge): detectable only
    edge = lo if fit["value"] < lo else hi
    line = "beyond our error" if beyond and jack_beyond else "at the edge of our error"
    if not (beyond or jack_beyond):
        judged = AGREES if has_error else "no error estimate"
    else:
        judged = DETECTABLE if gap <= MATERIAL_FRACTION * abs(edge) else DIFFERS
    of_x = label.endswith("from X")
    sec.statements.add(_EXPONENT_WHERE[key] + (", X" if of_x else ", N_s"), label,
                       _pm(fit["value"], fit["stderr"]) + (f" (jackknife ± {jack:.3f})" if jack else ""),
                       _PAPER_VALUE[key], judged,
                       f"{label} = {_pm(fit['value'], fit['stderr'])} (bootstrap"
                       + (f"; jackknife ± {jack:.3f}" if jack else "")
                       + f"), the paper's {_PAPER_VALUE[key]}: {line}, {apart}.")
    return [label, _pm(fit["value"], fit["stderr"]), _interval(fit),
            f"± {fit['jackknife']['stderr']:.3f}" if fit.get("jackknife") else "n/a",
            _fmt(fit["quality"]), f"{100 * fit['overlap_fraction']:.0f} %", _PAPER_VALUE[key], verdict]


def add_fit(sec: Section, table: pd.DataFrame, files: dict, samples: int) -> None:
    sec.add("### Scaling fit: alpha and beta (Figs. 7, 8)", "")
    fit_json = files.get("fit_json")
    fits = json.loads(fit_json.read_text()) if fit_json else {}
    sec.data["fit"] = {k: fits[k] for k in ("alpha", "beta", "beta_at_paper_alpha") if k in fits}
    if not sec.data["fit"]:
        note = files["fit_md"].read_text().splitlines()[-1] if files.get("fit_md") else "no fit"
        sec.add(f"Not determined: {note.removeprefix('not determined: ')}", "")
        sec.statements.not_compared("Sect. 3.2, Figs. 7-8", "alpha and beta of the collapse",
                                    f"alpha {_PAPER_VALUE['alpha']}, beta {PAPER_BETA}",
                                    "not fitted: " + note.removeprefix("not determined: "))
        return
    _without_error_if_single_orientations(sec.data["fit"], table)
    if has_two_sizes(table):
        _two_size_fit(sec, table)
        return
    # the second error: leave each orientation out in turn (only where every set has the same orientations)
    jackknife = jackknife_scaling(table) if _same_seeds_in_every_set(table) else {}
    rows = []
    for key, fit in sec.data["fit"].items():
        fit["jackknife"] = jackknife.get(key)
        rows.append(_exponent_row(sec, key.replace("_", " "), key, fit))
    sec.add(f"N_s at the end of the runs; uncertainty: standard deviation over {samples} bootstrap resamples "
            "of the orientations (each draws orientations with replacement and takes their runs in every set, as "
            "an orientation is one collision geometry in all sets; scaling.fit_scaling); a second error by "
            "another route: the jackknife over the orientations, each left out in turn "
            "(scaling.jackknife_scaling; with at least three orientations, the same in every set). **differs** "
            f"where the paper's value is more than {SIGMAS:g} errors away by both, **at the edge** where by one.", "",
            _md_table(_EXPONENT_HEADER, rows))
    if "quality" in files:
        sec.figure(files["quality"], f"{sec.name}: collapse quality S(alpha), S(beta)")
        sec.add("The collapse-quality curves S(alpha) at beta = 0 (sizes collapsed at each A) and S(beta) at "
                "the fitted alpha (all curves into one); S about 1 means curves agree within their scatter.", "")


def _two_size_fit(sec: Section, table: pd.DataFrame) -> None:
    """A campaign of two sizes: `campaign figures`' alpha collapses every (N_t, N_p) curve with N = N_t + N_p;
    it is not the paper's alpha (of equal sizes N, which a campaign with one equal size cannot fit), so it is
    given, and the paper's statement is not compared on it; the mass-ratio section tests the collapse."""
    fit = sec.data["fit"]["alpha"]
    fit["jackknife"] = jackknife_scaling(table, fits=alpha_only).get("alpha") if _same_seeds_in_every_set(table) else None
    jack = fit["jackknife"]["stderr"] if fit["jackknife"] else None
    sec.add("alpha fitted to collapse this campaign's (N_t, N_p) curves at each A with N = N_t + N_p in N^alpha "
            f"(N_s at the end of the runs): {_pm(fit['value'], fit['stderr'])} (bootstrap over the orientations"
            + (f"; jackknife ± {jack:.3f}" if jack else "") + f"), S = {_fmt(fit['quality'])}, 16-84 % "
            f"{_interval(fit)}. This is not the paper's alpha, which is of equal sizes; the mass-ratio section above "
            "fits it with the equal-size runs for both choices of N.", "")
    sec.statements.not_compared(_EXPONENT_WHERE["alpha"] + ", N_s", "alpha", _PAPER_VALUE["alpha"],
                                "a campaign of two sizes: its alpha is of the (N_t, N_p) curves, not the paper's of "
                                "equal sizes N (see the mass-ratio section)")


def add_x_and_size_fits(sec: Section, table: pd.DataFrame, samples: int) -> None:
    """Fig. 8 plots X (a) and N_s (b) and says the collapse "works well with beta = 0.8" of both: alpha and
    beta (at 2/3, as Fig. 8) fitted to X the same way as to N_s; and beta at each size alone (the damping
    curves of one N collapsed; alpha shifts them all alike there, so it drops out)."""
    several = table["damping_ratio"].nunique() > 1 and table["n_grains"].nunique() > 1
    if not several or "alpha" not in sec.data.get("fit", {}):
        return
    fits = {key: fit.as_dict() for key, fit in fits_at_paper_alpha(table, "final_X", samples=samples).items()}
    _without_error_if_single_orientations(fits, table)
    jackknife = (jackknife_scaling(table, "final_X", fits=fits_at_paper_alpha)
                 if _same_seeds_in_every_set(table) else {})
    rows = []
    for key, fit in fits.items():
        fit["jackknife"] = jackknife.get(key)
        rows.append(_exponent_row(sec, f"{key.replace('_', ' ')} from X", key, fit))
    sec.data["fit_X"] = fits
    sec.add("#### The same fit of X (Fig. 8a)", "",
            "Fig. 8 plots X (a) beside N_s (b), and the paper's beta = 0.8 is said of both; the paper prefers N_s "
            "for the collapse in N (Fig. 7). X fitted as N_s above (X falls where N_s rises; the measure does not "
            "care):", "", _md_table(_EXPONENT_HEADER, rows))
    per_size = {}
    for n, part in table.groupby("n_grains"):
        fit = fit_beta(part, PAPER_ALPHA, samples=samples).as_dict()
        _without_error_if_single_orientations({"beta": fit}, part)
        per_size[int(n)] = fit
    sec.data["beta_per_size"] = per_size
    ends = [per_size[min(per_size)], per_size[max(per_size)]]
    trend = ""
    if all(f["stderr"] for f in ends):
        z = (ends[0]["value"] - ends[1]["value"]) / math.hypot(ends[0]["stderr"], ends[1]["stderr"])
        trend = (f" From N = {min(per_size)} to {max(per_size)} beta changes by "
                 f"{ends[1]['value'] - ends[0]['value']:+.3f}, {abs(z):.1f} combined errors.")
    sec.add("#### beta at each size", "",
            "The damping curves of one N alone collapsed (N_s, bootstrap over the orientations as above):", "",
            _md_table(["N", "beta ± bootstrap", "16-84 %", "collapse quality S", "overlap"],
                      [[n, _pm(f["value"], f["stderr"]), _interval(f), _fmt(f["quality"]), f"{100 * f['overlap_fraction']:.0f} %"] for n, f in per_size.items()]),
            f"The paper gives one beta = {PAPER_BETA} for all its sizes.{trend}", "")


def add_exponents_by_time(sec: Section, table: pd.DataFrame, series: dict) -> None:
    """alpha and beta (at 2/3) of N_s read at fixed times instead of at the end: the paper reads them at the
    end of its 60 us runs, after the re-assembly of Fig. 9; a study whose runs end sooner sees other ones.
    Errors: the jackknife over the orientations (point fits only; the bootstrap would cost minutes)."""
    seeds = sorted(table["orientation_seed"].unique())
    if "beta" not in sec.data.get("fit", {}) or len(seeds) < 3 or not _same_seeds_in_every_set(table):
        return
    rows, data = [], {}
    longest_us = float(table["final_time_s"].max()) * _US
    for t_us in (*(t for t in READOUT_TIMES_US if t < longest_us), None):
        at_t = table if t_us is None else table.assign(
            final_Ns=[series_at(series[run_id], "Ns", t_us) for run_id in table["run_id"]])
        label = "end of the run" if t_us is None else f"{t_us:g}"
        try:
            value = fits_at_paper_alpha(at_t, samples=0)
            err = jackknife_scaling(at_t, fits=fits_at_paper_alpha)
        except DustError as error:  # the curves do not overlap enough at this time
            rows.append([label, f"not determined: {error}", "", ""])
            continue
        alpha, beta = value["alpha"].value, value["beta_at_paper_alpha"].value
        alpha_err, beta_err = err["alpha"]["stderr"], err["beta_at_paper_alpha"]["stderr"]
        data[label] = {"alpha": alpha, "beta_at_paper_alpha": beta, "alpha_jackknife": alpha_err,
                       "beta_jackknife": beta_err, "mean_Ns": float(at_t["final_Ns"].mean())}
        rows.append([label, _pm(alpha, alpha_err), _pm(beta, beta_err), _fmt(data[label]["mean_Ns"])])
    sec.data["exponents_by_time"] = data
    sec.add("#### The exponents against the time N_s is read", "",
            "N_s read at a fixed time after the start of the run instead of at its end (a run that ended sooner, "
            "stopped early or at its duration, keeps its last value); alpha and beta at alpha = 2/3 fitted as above, ± the jackknife over "
            "the orientations:", "",
            _md_table(["N_s read at t [us]", "alpha", "beta at alpha = 2/3", "mean N_s"], rows),
            "The paper reads its runs at their end (60 us), after the re-assembly of Fig. 9.", "")
