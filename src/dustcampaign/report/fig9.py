"""Fig. 9, N_s(t) of the paper's three sets: the mean over the orientations and each run, its peak against "almost
1 at times of 1.5-2.5 us", and its fall after the peak, larger at A_orig and at the lower velocity. Compute
(fig9_panels) -> draw (draw_fig9) -> Markdown and verdict lines (add_fig9)."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from .figures import mark_early_ends, set_mean_series
from .paper_values import FIG9_SETS, PAPER_CAMPAIGN
from .plots import new_figure, save_figure
from .section import STAND_IN_N, Section, empty_panel, paper_panels, set_label
from .text import md_table as _md_table

__all__ = ["fig9_panels", "draw_fig9", "add_fig9"]

_US = 1e6


def fig9_panels(table: pd.DataFrame, series: dict) -> list[dict]:
    """Each panel of FIG9_SETS (section.paper_panels: "panel", "wanted", "chosen", "exact", "label"), and for a
    chosen set also its "runs", the mean N_s(t) over them ("t", "y"), the index "k" of the mean's maximum and
    the "peak" numbers."""
    panels = []
    for entry, runs in paper_panels(table, FIG9_SETS):
        panels.append(entry)
        if entry["chosen"] is None:
            continue
        label = entry["label"]
        t, y = set_mean_series(runs, series, "Ns", np.ones(len(runs)))
        k = int(np.nanargmax(y))
        each = [(float(np.asarray(series[r]["time"])[int(np.nanargmax(np.asarray(series[r]["Ns"], dtype=float)))]),
                 float(np.nanmax(np.asarray(series[r]["Ns"], dtype=float)))) for r in runs["run_id"] if r in series]
        entry.update(runs=runs, t=t, y=y, k=k,
                     peak={"set": label, "exact": entry["exact"], "runs": len(runs), "t_max_us": float(t[k] * _US),
                           "Ns_max": float(y[k]), "Ns_end": float(y[-1]), "t_end_us": float(t[-1] * _US),
                           "each_t_max_us": float(np.mean([e[0] for e in each]) * _US),
                           "each_Ns_max": float(np.mean([e[1] for e in each])),
                           "frame_interval_us": float(np.median(np.diff(t)) * _US) if len(t) > 1 else float("nan")})
    return panels


def draw_fig9(name: str, panels: list[dict], series: dict, path: Path) -> Path:
    """Fig. 9 of `panels` (fig9_panels): each run's N_s(t) in grey, their mean in black with its maximum marked,
    a dot where a run ended early; one time axis for all panels."""
    fig = new_figure(12.6, 4.2)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    early = False
    for ax, entry in zip(axes, panels, strict=True):
        panel = entry["panel"]
        if entry["chosen"] is None:
            empty_panel(ax, f"({panel}) {set_label(*entry['wanted'])}\nnot in this campaign")
            continue
        t, y, k = entry["t"], entry["y"], entry["k"]
        each_end = []
        for rid in entry["runs"]["run_id"]:
            if rid in series:
                ax.plot(np.asarray(series[rid]["time"]) * _US, series[rid]["Ns"], color="0.72", lw=0.7)
                each_end.append((float(series[rid]["time"][-1]) * _US, float(series[rid]["Ns"][-1]), "0.55"))
        early |= mark_early_ends(ax, each_end, float(t[-1]) * _US)
        ax.plot(t * _US, y, "k-", lw=1.6, label="mean over the orientations")
        ax.plot(t[k] * _US, y[k], "rv", label=f"its maximum, {y[k]:.3f} at {t[k] * _US:.2g} µs")
        ax.plot([], [], color="0.72", lw=0.7, label="each orientation")
        ax.set_title(f"({panel}) {entry['label']}" + ("" if entry["exact"] else " (stands in)"), fontsize=8,
                     loc="left")
        ax.set_xlabel("t [µs]")
        ax.set_ylabel("$N_s$")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.25)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, frameon=False)
    fig.suptitle(f"{name}: Fig. 9, $N_s(t)$; grey: each orientation, black: their mean"
                 + ("\ndot: a grey line ends where the early stop ended that run, once its fragments and kinetic "
                    "energy had settled; the mean holds its last value" if early else ""), fontsize=10)
    drawn = [ax for ax in fig.axes if ax.lines]
    for ax in drawn:  # one time axis for the panels, which compare
        ax.set_xlim(0, max(a.get_xlim()[1] for a in drawn))
    return save_figure(fig, path)


def add_fig9(sec: Section, table: pd.DataFrame, series: dict, files: dict) -> None:
    """Fig. 9 into the campaign's section: the paper's words, the figure, its peaks and the verdict lines."""
    sec.add("### Fig. 9: N_s(t)", "",
            "> Paper: for N = 1250 at 20 m/s \"N_s goes up to almost 1 at times of 1.5-2.5 us, indicating complete "
            "fragmentation. However, at later times, N_s decreases again [...]. This process is particularly "
            "pronounced for the higher value of the friction parameter\" (a: 0.5 A_orig, b: A_orig); (c) N = 3750 "
            "at 10 m/s, A_orig: at lower velocity contacts can form again.", "")
    panels = fig9_panels(table, series)
    rows, missing, peaks = [], [], {}
    for entry in panels:
        panel, (n, v, a) = entry["panel"], entry["wanted"]
        if entry["chosen"] is None:
            missing.append(f"({panel}) {set_label(n, v, a)}: no runs in this campaign"
                           + ("" if sec.name == PAPER_CAMPAIGN else f", nor of N within {100 * STAND_IN_N:.0f} % "
                              "of it at that v and A: not compared"))
            sec.statements.not_compared(f"Fig. 9{panel}", f"N_s(t) of {set_label(n, v, a)}", "",
                                        "no such set in this campaign")
            continue
        label, exact, peak = entry["label"], entry["exact"], entry["peak"]
        if not exact:
            missing.append(f"({panel}) {set_label(n, v, a)} is not in this campaign; drawn: {label}, which stands "
                           f"in for it (N within {100 * STAND_IN_N:.0f} %)")
        peaks[panel] = peak
        rows.append([panel, label + ("" if exact else " (stands in)"), peak["runs"], f"{peak['Ns_max']:.3f}",
                     f"{peak['t_max_us']:.2f}", f"{peak['each_Ns_max']:.3f} at {peak['each_t_max_us']:.2f}",
                     f"{peak['Ns_end']:.3f} at {peak['t_end_us']:.3g}", f"{peak['frame_interval_us']:.2g}"])
    sec.data["fig9"] = peaks
    sec.figure(draw_fig9(sec.name, panels, series, sec.fig_dir / "fig9_paper_sets.png"), f"{sec.name}: Fig. 9")
    if rows:
        sec.add(_md_table(["panel", "set", "runs", "max of mean N_s", "at t [us]", "mean of each run's max, at t [us]",
                           "N_s at the end, t [us]", "frame interval [us]"], rows))
    for m in missing:
        sec.add(f"- {m}")
    if missing:
        sec.add("")
    for panel in ("a", "b"):
        p = peaks.get(panel)
        if p:
            sec.statements.claim(f"Fig. 9{panel}" + ("" if p["exact"] else " (stands in)"), f"{p['set']}: N_s \"goes up to almost 1 at times of 1.5-2.5 us\" "
                                 "(read: a peak of the mean of at least 0.9, within a frame of 1.5-2.5 us)",
                                 f"{p['Ns_max']:.3f} at {p['t_max_us']:.2f} us", "almost 1 at 1.5-2.5 us",
                                 p["Ns_max"] >= 0.9 and 1.5 - p["frame_interval_us"] <= p["t_max_us"]
                                 <= 2.5 + p["frame_interval_us"],
                                 f"Fig. 9{panel}: our N_s peaks at {p['Ns_max']:.3f} at {p['t_max_us']:.2f} us; "
                                 "the paper: almost 1 at 1.5-2.5 us.")
    fall = {panel: p["Ns_max"] - p["Ns_end"] for panel, p in peaks.items()}
    if "a" in fall and "b" in fall:
        sec.add(f"Fall of N_s after its peak: {fall['a']:.3f} in (a), {fall['b']:.3f} in (b) (the paper: larger in b)"
                + (f", {fall['c']:.3f} in (c)" if "c" in fall else "") + ".", "")
        sec.statements.claim("Fig. 9a-b", "N_s decreases again after its peak, \"particularly pronounced for the "
                             "higher value of the friction parameter\" (read: a larger fall from the peak to the "
                             "end in b)", f"fall {fall['a']:.3f} (a), {fall['b']:.3f} (b)", "larger in b",
                             fall["b"] > fall["a"],
                             f"Fig. 9: N_s falls after its peak by {fall['b']:.3f} at A_orig and {fall['a']:.3f} at "
                             "0.5 A_orig; the paper has the larger fall at A_orig.")
    if "b" in fall and "c" in fall:
        sec.statements.claim("Fig. 9c", "\"at lower collision velocities, contacts can form again\" (read: N_s "
                             "falls more after its peak in c, 10 m/s, than in b, 20 m/s, both A_orig)",
                             f"fall {fall['c']:.3f} (c), {fall['b']:.3f} (b)", "larger in c", fall["c"] > fall["b"],
                             f"Fig. 9c: N_s falls after its peak by {fall['c']:.3f} at 10 m/s and {fall['b']:.3f} at "
                             "20 m/s; the paper: contacts form again at lower velocity.")
    if "fig9" in files:
        sec.add(f"Every set: [{files['fig9'].name}]({os.path.relpath(files['fig9'], sec.md_root)}).", "")
        sec.figures.append(files["fig9"])
