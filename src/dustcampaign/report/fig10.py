"""Fig. 10, the power of each dissipation channel in the paper's two sets, and its four statements: forces
dominate torques, f_n and f_s of similar order, the sliding torque's work positive, dissipation over about 2 us.
Compute (fig10_panels, through mean_power and dissipation_time) -> draw (draw_fig10) -> Markdown and verdict
lines (add_fig10)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.energy import CHANNELS, POWER_SMOOTHING_S, smoothed_power
from ..channels import BY_KEY
from .paper_values import FIG10_SETS, PAPER_CAMPAIGN
from .plots import CHANNEL_COLORS, new_figure, save_figure
from .section import STAND_IN_N, Section, channel_columns, empty_panel, paper_panels, set_label, thermo_of
from .style import outside_legend
from .text import md_table as _md_table

__all__ = ["DISSIPATION_FRACTION", "dissipation_time", "mean_power", "fig10_panels", "draw_fig10", "add_fig10"]

DISSIPATION_FRACTION = 0.9  # the dissipation time: E_diss reaches this fraction of its value at the end
_US, _UW, _PJ = 1e6, 1e6, 1e12


def dissipation_time(record: dict) -> float | None:
    """Time at which E_diss = -sum of the channels first reaches DISSIPATION_FRACTION of its last value."""
    cols = channel_columns(record)
    th = thermo_of(record, list(cols.values()))
    if not all(c in th for c in cols.values()):
        return None
    e_diss = -sum(th[c] for c in cols.values())
    if not len(e_diss) or not np.isfinite(e_diss[-1]) or e_diss[-1] <= 0:
        return None
    return float(th["Time"][int(np.argmax(e_diss >= DISSIPATION_FRACTION * e_diss[-1]))])


def mean_power(records: list[dict], until: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Mean over runs of each channel's power (Gaussian 15 ns, energy.smoothed_power) on the first
    run's thermo times up to `until`."""
    grid = None
    acc: dict[str, list] = {c: [] for c in CHANNELS}
    for rec in records:
        cols = channel_columns(rec)
        th = thermo_of(rec, list(cols.values()))
        t = th["Time"]
        if grid is None:
            grid = t[t <= until + 1e-12]
        for c in CHANNELS:
            acc[c].append(np.interp(grid, t, smoothed_power(t, th[cols[c]], POWER_SMOOTHING_S)))
    return grid, {c: np.mean(v, axis=0) for c, v in acc.items()}


def _ratio(numerator: float, denominator: float, decimals: int) -> str:
    """numerator / denominator to `decimals` decimals; n/a where the denominator is 0 (a channel switched off)."""
    return f"{numerator / denominator:.{decimals}f}" if denominator else "n/a"


def fig10_panels(table: pd.DataFrame, by_id: dict) -> list[dict]:
    """Each panel of FIG10_SETS (section.paper_panels: "panel", "wanted", "chosen", "exact", "label"), and for a
    chosen set also the mean power per channel over its runs ("t", "power") and its numbers ("info": peaks,
    work by 2 us, dissipation time)."""
    panels = []
    for entry, runs in paper_panels(table, FIG10_SETS):
        panels.append(entry)
        if entry["chosen"] is None:
            continue
        label = entry["label"]
        recs = [by_id[r] for r in runs["run_id"]]
        t, power = mean_power(recs, 6e-6)
        t_diss = [d for d in (dissipation_time(r) for r in recs) if d is not None]
        info = {"set": label, "exact": entry["exact"], "runs": len(runs),
                "dissipation_time_us": float(np.mean(t_diss) * _US)}
        for c in CHANNELS:
            k = int(np.argmax(np.abs(power[c])))
            info[f"peak_{c}_uW"] = float(power[c][k] * _UW)
            info[f"peak_{c}_t_us"] = float(t[k] * _US)
            info[f"W_{c}_2us_pJ"] = float(runs[f"W_{c}_J"].mean() * _PJ)
        entry.update(t=t, power=power, info=info)
    return panels


def draw_fig10(name: str, panels: list[dict], path: Path) -> Path:
    """Fig. 10 of `panels` (fig10_panels): the mean power of each channel against time, one panel per set."""
    fig = new_figure(11.0, 4.4)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, entry in zip(axes, panels, strict=True):
        panel = entry["panel"]
        if entry["chosen"] is None:
            empty_panel(ax, f"({panel}) {set_label(*entry['wanted'])}\nnot in this campaign")
            continue
        t, power = entry["t"], entry["power"]
        for c in CHANNELS:
            ax.plot(t * _US, power[c] * _UW, lw=1.4, color=CHANNEL_COLORS[c],
                    label=f"$P_{{\\mathrm{{{BY_KEY[c].subscript}}}}}$ {BY_KEY[c].label}")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_title(f"({panel}) {entry['label']}" + ("" if entry["exact"] else " (stands in)"), fontsize=8,
                     loc="left")
        ax.set_xlabel("t [µs]")
        ax.set_ylabel("power [µW] (< 0: dissipated)")
        ax.grid(alpha=0.25)
    if any(entry["chosen"] is not None for entry in panels):
        outside_legend(fig, fig.axes[0].get_legend_handles_labels()[0] or fig.axes[-1].get_legend_handles_labels()[0],
                       where="bottom", ncol=len(CHANNELS))
    fig.suptitle(f"{name}: Fig. 10, power per channel, Gaussian {POWER_SMOOTHING_S * 1e9:g} ns, mean over "
                 "orientations", fontsize=10)
    return save_figure(fig, path)


def add_fig10(sec: Section, table: pd.DataFrame, by_id: dict) -> None:
    """Fig. 10 into the campaign's section: the paper's words, the figure, its numbers and the verdict lines."""
    sec.add("### Fig. 10: power per channel", "",
            "> Paper (N = 1250, 20 m/s): \"energy dissipation by forces (P_f) is dominant over energy dissipation by "
            "torques (P_t). [...] normal-force dissipation (P_fn) and sliding-force dissipation (P_fs) is of similar "
            "order of magnitude\"; the sliding torque P_ts is positive; \"the time scale for energy dissipation is "
            "around 2 us\".", "")
    panels = fig10_panels(table, by_id)
    rows, found = [], {}
    for entry in panels:
        panel, (n, v, a) = entry["panel"], entry["wanted"]
        if entry["chosen"] is None:
            sec.add(f"- ({panel}) {set_label(n, v, a)}: not in this campaign"
                    + ("" if sec.name == PAPER_CAMPAIGN else f", nor a set of N within {100 * STAND_IN_N:.0f} % of it at "
                       "that v and A: not compared"))
            sec.statements.not_compared(f"Fig. 10{panel}", f"the power per channel of {set_label(n, v, a)}", "",
                                        "no such set in this campaign")
            continue
        label, info = entry["label"], entry["info"]
        found[panel] = info
        for c in CHANNELS:
            rows.append([panel if c == "f_n" else "", label if c == "f_n" else "", c,
                         f"{info[f'peak_{c}_uW']:.4g}", f"{info[f'peak_{c}_t_us']:.3f}", f"{info[f'W_{c}_2us_pJ']:.4g}"])
    sec.data["fig10"] = found
    sec.figure(draw_fig10(sec.name, panels, sec.fig_dir / "fig10_power.png"), f"{sec.name}: Fig. 10")
    if rows:
        sec.add(_md_table(["panel", "set", "channel", "peak power [uW]", "at t [us]", "work by 2 us [pJ]"], rows))
        for panel, info in found.items():
            forces = abs(info["W_f_n_2us_pJ"]) + abs(info["W_f_s_2us_pJ"])
            torques = sum(abs(info[f"W_{c}_2us_pJ"]) for c in ("t_r", "t_s", "t_t"))
            sec.add(f"- ({panel}) forces/torques by 2 us: {_ratio(forces, torques, 1)}; f_n/f_s = "
                    f"{_ratio(info['W_f_n_2us_pJ'], info['W_f_s_2us_pJ'], 2)}; t_s work {info['W_t_s_2us_pJ']:+.3g} pJ "
                    f"(paper: positive); {100 * DISSIPATION_FRACTION:.0f} % of the dissipation done at "
                    f"{info['dissipation_time_us']:.2f} us (mean over runs).")
            _fig10_statements(sec, panel, info, forces, torques)
        sec.add("")


def _fig10_statements(sec: Section, panel: str, info: dict, forces: float, torques: float) -> None:
    """Fig. 10's four statements on one panel as verdict lines, each with the reading of its words."""
    where = f"Fig. 10{panel}" + ("" if info["exact"] else f" ({info['set']} stands in)")
    ratio = info["W_f_n_2us_pJ"] / info["W_f_s_2us_pJ"] if info["W_f_s_2us_pJ"] else math.nan
    t_diss = info["dissipation_time_us"]
    sec.statements.claim(where, "dissipation by forces \"is dominant over\" that by torques (read: more than twice "
                         "their work by 2 us)", f"forces/torques {_ratio(forces, torques, 1)}", "dominant",
                         torques == 0 or forces > 2.0 * torques,
                         f"Fig. 10{panel}: forces do {_ratio(forces, torques, 1)} times the torques' work by 2 us; "
                         "the paper: forces dominate.")
    sec.statements.claim(where, "P_fn and P_fs \"of similar order of magnitude\" (read: work by 2 us within a "
                         "factor 2 of each other)", f"f_n/f_s {ratio:.2f}", "similar", 0.5 <= ratio <= 2.0,
                         f"Fig. 10{panel}: f_n/f_s = {ratio:.2f} by 2 us; the paper: of similar order.")
    sec.statements.claim(where, "the sliding torque's power P_ts is positive (read: its work by 2 us)",
                         f"{info['W_t_s_2us_pJ']:+.3g} pJ", "positive", info["W_t_s_2us_pJ"] > 0,
                         f"Fig. 10{panel}: the sliding torque does net negative work ({info['W_t_s_2us_pJ']:.3g} pJ); "
                         "the paper has it positive.")
    sec.statements.claim(where, "\"the time scale for energy dissipation is around 2 us\" (read: "
                         f"{100 * DISSIPATION_FRACTION:.0f} % of the dissipation done within 1-3 us)",
                         f"{t_diss:.2f} us", "around 2 us", 1.0 <= t_diss <= 3.0,
                         f"Fig. 10{panel}: {100 * DISSIPATION_FRACTION:.0f} % of the dissipation done at {t_diss:.2f} "
                         "us; the paper: around 2 us.")
