"""Figs. 6-8 and what the paper says of them: no collapse over N at alpha = 0, more fragmentation with v up and N
and A down, nearly all sets fragmenting at 0.5 A_orig (Sect. 3.2, Fig. 6), a better collapse with N_s than with X
(Fig. 7); and the table of X and N_s per set the figures plot. Compute (set_outcomes, fragmentation_steps,
fragmenting_counts) -> the figures (campaign figures, drawn already) -> Markdown and verdict lines."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..errors import DustError
from .mass_ratio import has_two_sizes
from .paper_values import PAPER_ALPHA
from .scaling import collapse_quality, curve_points
from .section import SNAPSHOT_TIMES_US, Section, series_at, set_keys
from .statements import SIGMAS
from .text import fmt as _fmt
from .text import md_table as _md_table
from .text import plus_minus as _pm

__all__ = ["set_outcomes", "fragmentation_steps", "fragmenting_counts", "add_figs6_8", "add_sets_table"]

FRAGMENTING_X = 0.15  # Sect. 3.2: a collision with X below this is fragmenting
NEARLY_ALL = 0.8  # Fig. 6's "nearly all collisions [...] become fragmenting" read as at least this share of the sets


def set_outcomes(table: pd.DataFrame) -> pd.DataFrame:
    """Per set (N, v, A; two sizes: (N_t, N_p, v, A)): runs, E/E_sep, mean and standard error of the mean of
    final X and N_s."""
    grouped = table.groupby(set_keys(table), sort=True)
    out = grouped.agg(runs=("final_Ns", "size"), E_over_Esep=("E_over_Esep", "first"),
                      X=("final_X", "mean"), X_std=("final_X", "std"),
                      Ns=("final_Ns", "mean"), Ns_std=("final_Ns", "std")).reset_index()
    root = np.sqrt(out["runs"].to_numpy(dtype=float))
    out["X_se"] = out.pop("X_std").fillna(0.0) / root
    out["Ns_se"] = out.pop("Ns_std").fillna(0.0) / root
    return out


def _outcomes_at(table: pd.DataFrame, series: dict, t_us: float | None) -> pd.DataFrame:
    """set_outcomes of X and N_s read at t_us after the start (series_at), or at the end of the runs (None)."""
    if t_us is None:
        return set_outcomes(table)
    return set_outcomes(table.assign(final_X=[series_at(series[r], "X", t_us) for r in table["run_id"]],
                                     final_Ns=[series_at(series[r], "Ns", t_us) for r in table["run_id"]]))


def fragmentation_steps(outcomes: pd.DataFrame, along: str, sign: int) -> dict:
    """Neighbouring sets along `along` (N, v or A) with the other two fixed: how many steps move N_s by `sign`
    (+1: N_s should grow along it, so X fall) and X the other way ("in_order" of "steps", per quantity), and
    how many move the wrong way by more than SIGMAS combined standard errors ("reversed")."""
    others = [k for k in set_keys(outcomes) if k != along]
    out = {}
    for quantity, direction in (("Ns", sign), ("X", -sign)):
        steps = in_order = reversed_ = 0
        for _, line in outcomes.groupby(others, sort=True):
            line = line.sort_values(along)
            y, se = line[quantity].to_numpy(dtype=float), line[f"{quantity}_se"].to_numpy(dtype=float)
            change = direction * np.diff(y)
            steps += len(change)
            in_order += int((change > 0).sum())
            reversed_ += int((change < -SIGMAS * np.hypot(se[1:], se[:-1])).sum())
        out[quantity] = {"steps": steps, "in_order": in_order, "reversed": reversed_}
    return out


def fragmenting_counts(outcomes: pd.DataFrame) -> dict:
    """Per A: the sets, those whose mean X is below FRAGMENTING_X, and the count's bounds when the sets within
    SIGMAS standard errors of it are counted either way ("surely", "possibly")."""
    counts = {}
    for a, sets in outcomes.groupby("damping_ratio", sort=True):
        x, band = sets["X"].to_numpy(dtype=float), SIGMAS * sets["X_se"].to_numpy(dtype=float)
        counts[float(a)] = {"sets": len(sets), "fragmenting": int((x < FRAGMENTING_X).sum()),
                            "surely": int((x + band < FRAGMENTING_X).sum()),
                            "possibly": int((x - band < FRAGMENTING_X).sum())}
    return counts


def add_figs6_8(sec: Section, table: pd.DataFrame, equal: pd.DataFrame, series: dict, files: dict) -> None:
    """Figs. 6-8 (`files`, of every run) and the paper's statements on them, judged on the runs of equal sizes
    (`equal`: all of `table` for an equal-size campaign)."""
    two_sizes = has_two_sizes(table)
    table = equal
    pts = {q: curve_points(table, q) for q in ("final_Ns", "final_X")}
    # a campaign of two sizes: its fitted alpha is of the (N_t, N_p) curves, not of the equal sizes judged here
    fit = {} if two_sizes else sec.data.get("fit", {})
    alpha = fit.get("alpha", {}).get("value")

    def quality(q, a, b=0.0, strat=True):
        try:
            return collapse_quality(pts[q], a, b, strat)
        except DustError:
            return float("nan")

    s0, s23 = quality("final_Ns", 0.0), quality("final_Ns", PAPER_ALPHA)
    sec.data["collapse"] = {"S_Ns_alpha0": s0, "S_Ns_alpha_paper": s23,
                            "S_X_alpha_paper": quality("final_X", PAPER_ALPHA)}
    outcomes = set_outcomes(table)
    frag = {a: float((g["X"] < FRAGMENTING_X).mean()) for a, g in outcomes.groupby("damping_ratio")}
    sec.add("### Fig. 6: X and N_s against E/E_sep", "",
            "> Paper: \"this parameter does not allow to collapse all collision data on a single curve\"; "
            "\"with increasing velocity and decreasing grain numbers, more fragmentation occurs\"; \"by reducing "
            "the friction coefficient by a factor of 0.5, nearly all collisions [...] become fragmenting\" "
            "(X < 0.15).", "",
            *([f"The figures show every (N_t, N_p); the numbers and verdicts here are of the {len(table)} equal-size "
               "runs only (the unequal ones: the mass-ratio section).", ""] if two_sizes else []),
            f"Ours: collapse quality of N_s over the sizes at alpha = 0: S = {_fmt(s0)} (against "
            f"{_fmt(s23)} at alpha = 2/3"
            + (f" and {_fmt(fit['alpha']['quality'])} at the fitted alpha" if alpha is not None else "") + "). "
            "Sets with X < 0.15 (fragmentation regime): "
            + ", ".join(f"{100 * f:.0f} % at A = {a:g}" for a, f in frag.items()) + ".", "")
    sec.data["fragmenting_fraction"] = {str(a): f for a, f in frag.items()}
    _fig6_statements(sec, table, series, s0, s23)
    sec.figure(files["fig6"], f"{sec.name}: Fig. 6")
    sec.add("### Fig. 7: against E/(E_sep (2N)^alpha)", "",
            "> Paper: \"our data collapse on a single curve for all N [...]; the best results were achieved with "
            "alpha in the range 0.6-0.7\"; \"Data collapse works better with the fragmentation parameter N_s "
            "than with the agglomeration parameter X\".", "",
            "Ours: alpha = " + (_pm(alpha, fit["alpha"]["stderr"]) if alpha is not None else "n/a")
            + f"; at alpha = 2/3, S(N_s) = {_fmt(s23)} and S(X) = {_fmt(sec.data['collapse']['S_X_alpha_paper'])} "
            "(same measure, each over its own scatter).", "")
    s_x = sec.data["collapse"]["S_X_alpha_paper"]
    if math.isfinite(s23) and math.isfinite(s_x):
        sec.statements.claim("Sect. 3.2, Fig. 7", "data collapse works better with N_s than with X (read: a smaller "
                             "collapse quality S at alpha = 2/3)", f"S(N_s) = {_fmt(s23)}, S(X) = {_fmt(s_x)}",
                             "S(N_s) < S(X)", s23 < s_x,
                             f"Fig. 7: at alpha = 2/3 N_s collapses worse than X (S = {_fmt(s23)} against "
                             f"{_fmt(s_x)}, each over its own scatter); the paper: better with N_s.")
    sec.figure(files["fig7"], f"{sec.name}: Fig. 7")
    if "fig8" in files:
        beta = fit.get("beta")
        sec.add("### Fig. 8: against E/(E_sep (2N)^alpha (A/A_orig)^beta)", "",
                "> Paper: \"such a data collapse works well with beta = 0.8\".", "",
                "Ours: beta = " + (_pm(beta["value"], beta["stderr"]) if beta else "n/a") + " at the fitted alpha"
                + (f", {_pm(fit['beta_at_paper_alpha']['value'], fit['beta_at_paper_alpha']['stderr'])} at "
                   "alpha = 2/3" if "beta_at_paper_alpha" in fit else "") + ".", "")
        sec.figure(files["fig8"], f"{sec.name}: Fig. 8")
    else:
        sec.add("### Fig. 8", "", "Not drawn: the campaign has a single damping A.", "")


def _fig6_statements(sec: Section, table: pd.DataFrame, series: dict, s0: float, s23: float) -> None:
    """Fig. 6's statements as verdict lines: no collapse over N at alpha = 0, more fragmentation with v up
    and N down (and A down; not compared when a set has one orientation, so no standard error), and nearly
    all sets fragmenting at 0.5 A_orig, read at the end of the runs and at SNAPSHOT_TIMES_US."""
    where = "Sect. 3.2, Fig. 6"
    data: dict = {}
    if math.isfinite(s0) and math.isfinite(s23):
        holds = s0 > SIGMAS**2 and s0 > 2.0 * s23
        sec.statements.claim(where, "E/E_sep \"does not allow to collapse all collision data on a single curve\" "
                             f"(read: S at alpha = 0 above {SIGMAS**2:g}, the curves of N apart by more than "
                             f"{SIGMAS:g} errors, and above twice S at alpha = 2/3)",
                             f"S = {_fmt(s0)} at alpha = 0, {_fmt(s23)} at 2/3", "no collapse", holds,
                             f"Fig. 6: N_s over E/E_sep collapses over N (S = {_fmt(s0)} at alpha = 0, "
                             f"{_fmt(s23)} at 2/3); the paper: it does not.")
        data["collapse"] = {"S_alpha0": s0, "S_alpha_paper": s23, "holds": holds}
    outcomes = set_outcomes(table)
    said = (("velocity", 1, "v", "\"with increasing velocity [...] more fragmentation occurs\""),
            ("n_grains", -1, "N", "\"with [...] decreasing grain numbers, more fragmentation occurs\""),
            ("damping_ratio", -1, "A", "\"with increasing dissipation [...] fragmentation is prevented\""))
    data["steps"] = {}
    single = int(outcomes["runs"].min()) < 2
    for along, sign, name, claim in said:
        if outcomes[along].nunique() < 2:
            continue
        if single:  # a set of one orientation has no standard error: no step can be told from the scatter
            sec.statements.not_compared(where, f"{claim} (read: no step the wrong way beyond our error)",
                                        "N_s up, X down" if sign > 0 else "N_s down, X up",
                                        "a set with one orientation has no standard error to judge a step by")
            continue
        steps = fragmentation_steps(outcomes, along, sign)
        data["steps"][along] = steps
        ns, x = steps["Ns"], steps["X"]
        holds = ns["reversed"] == 0 and x["reversed"] == 0
        ours = (f"steps in {name} with the others fixed, in order: N_s {ns['in_order']} of {ns['steps']}, X "
                f"{x['in_order']} of {x['steps']}; the wrong way by more than {SIGMAS:g} errors: N_s {ns['reversed']}, "
                f"X {x['reversed']}")
        sec.statements.claim(where, f"{claim} (read: no step the wrong way beyond our error)", ours,
                             "N_s up, X down" if sign > 0 else "N_s down, X up", holds,
                             f"Fig. 6, {claim}: {ours}.")
    data["fragmenting"] = {}
    for t_us in (None, *SNAPSHOT_TIMES_US):
        counts = fragmenting_counts(_outcomes_at(table, series, t_us))
        label = "end" if t_us is None else f"{t_us:g}"
        data["fragmenting"][label] = {str(a): c for a, c in counts.items()}
        low = min(counts) if counts else None
        if low is None or not np.isclose(low, 0.5):
            if t_us is None:
                sec.statements.not_compared(where, "at 0.5 A_orig \"nearly all collisions [...] become "
                                            "fragmenting\"", "nearly all", "no set at A = 0.5 A_orig in this campaign")
            continue
        c = counts[low]
        others = ", ".join(f"{k['fragmenting']} at {a:g}" for a, k in counts.items() if a != low)
        when = "at the end of the runs" if t_us is None else f"read at {t_us:g} us"
        ours = (f"{c['fragmenting']} of {c['sets']} sets ({c['surely']}-{c['possibly']} with the sets within "
                f"{SIGMAS:g} errors of X = {FRAGMENTING_X:g} counted either way)" + (f"; {others} A_orig" if others
                                                                                   else ""))
        sec.statements.claim(where + f", {when}", "at 0.5 A_orig \"nearly all collisions [...] become fragmenting\" "
                             f"(X < {FRAGMENTING_X:g}; read: at least {100 * NEARLY_ALL:.0f} % of the sets)", ours,
                             "nearly all", c["fragmenting"] >= NEARLY_ALL * c["sets"],
                             f"Fig. 6, {when}: at 0.5 A_orig {c['fragmenting']} of {c['sets']} sets fragmenting "
                             f"(X < {FRAGMENTING_X:g}; {c['surely']}-{c['possibly']} with the sets within {SIGMAS:g} "
                             "errors of it counted either way)" + (f", at the other A: {others} A_orig" if others else "")
                             + "; the paper: nearly all.")
    sec.data["fig6_statements"] = data


def add_sets_table(sec: Section, table: pd.DataFrame) -> None:
    out = set_outcomes(table)
    alpha = sec.data.get("fit", {}).get("alpha", {}).get("value", PAPER_ALPHA)
    two_sizes = has_two_sizes(table)
    # the N of N^alpha: 2N, for two sizes N_t + N_p (the fit's, scaling.fit_alpha's default)
    n_scaling = out["n_grains"] + (out["projectile_grains"] if two_sizes else out["n_grains"])
    s = out["E_over_Esep"] / n_scaling ** alpha
    rows = [[int(r.n_grains), *([int(r.projectile_grains)] if two_sizes else []), f"{r.velocity:g}",
             f"{r.damping_ratio:g}", int(r.runs), f"{r.E_over_Esep:.4g}", f"{si:.4g}", _pm(r.X, r.X_se),
             _pm(r.Ns, r.Ns_se)] for r, si in zip(out.itertuples(), s, strict=True)]
    sec.data["sets"] = [{k: (v.item() if hasattr(v, "item") else v) for k, v in row.items()}
                        for row in out.to_dict(orient="records")]
    sizes = ["N_t", "N_p"] if two_sizes else ["N"]
    scaled = f"E/(E_sep (N_t + N_p)^{alpha:.3f})" if two_sizes else f"E/(E_sep (2N)^{alpha:.3f})"
    sec.add(f"### X and N_s per set ({', '.join(sizes)}, v, A)", "",
            "Final values, mean ± standard error over the orientations (Figs. 6-8 plot these).", "",
            _md_table([*sizes, "v [m/s]", "A/A_orig", "runs", "E/E_sep", scaled, "X", "N_s"], rows))
