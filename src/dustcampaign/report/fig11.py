"""Fig. 11, E_kin(t)/E in the paper's three panels (velocity, size and damping varied), and its statements as
orderings of the lines' ends and of the times to E_kin = E/2. Compute (fig11_panels, through
_kinetic_series) -> draw (draw_fig11) -> Markdown and verdict lines (add_fig11)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .figures import EARLY_STOP_NOTE, mark_early_ends, set_mean_series
from .paper_values import FIG11_PANELS, FIG11_TIME_SCALE, PAPER_CAMPAIGN
from .plots import new_figure, save_figure
from .section import (
    AXIS_SYMBOLS,
    AXIS_UNITS,
    STAND_IN_N,
    Section,
    empty_panel,
    paper_set,
    select_runs,
    thermo_of,
)
from .style import log_ticks, ordered_colors
from .text import md_table as _md_table

__all__ = ["fig11_panels", "draw_fig11", "add_fig11"]

_US = 1e6


def _kinetic_series(records: list[dict]) -> dict[str, dict]:
    """Run id -> {"time", "E_kin"}: the translational kinetic energy of every grain, for
    figures.set_mean_series. The grains the deck deleted as departed count with their state when
    deleted: the thermo's e_kin leaves them out, the frames' series (analysis.summary) keeps them. So
    the thermo's lines (10 ns apart) until the first deletion (n_left > 0), the frames (one per
    dump_interval) after it; a deletion follows a frame, at which both hold every grain."""
    out = {}
    for rec in records:
        th = thermo_of(rec, ["e_kin", "n_left"])
        if "e_kin" not in th:
            continue
        t, e_kin = th["Time"], th["e_kin"]
        if "n_left" in th and (th["n_left"] > 0).any():
            first = int(np.argmax(th["n_left"] > 0))
            frame_t = np.asarray(rec["series"]["time"], dtype=float)
            later = frame_t > t[first - 1]
            t = np.concatenate([t[:first], frame_t[later]])
            e_kin = np.concatenate([e_kin[:first], np.asarray(rec["series"]["E_kin"], dtype=float)[later]])
        out[rec["run_id"]] = {"time": t, "E_kin": e_kin}
    return out


def fig11_panels(table: pd.DataFrame, records: list[dict]) -> list[dict]:
    """Each panel of FIG11_PANELS: {"panel", "vary", "fixed", "chosen": the set of `table` (its fixed values) that
    is it or stands in for it (None when there is none), "exact"}, and for a chosen set also its "title", the
    values of `vary` it has ("values"), per value with runs its mean E_kin(t)/E ("curves": colour index, t, y)
    and its numbers ("lines")."""
    thermo = _kinetic_series(records)
    panels = []
    for panel, vary, fixed in FIG11_PANELS:
        chosen, exact = paper_set(table, **fixed)
        sub = select_runs(table, **chosen) if chosen else table.iloc[:0]
        entry = {"panel": panel, "vary": vary, "fixed": fixed, "chosen": None if sub.empty else chosen,
                 "exact": exact}
        panels.append(entry)
        if sub.empty:
            continue
        values = sorted(sub[vary].unique())
        entry.update(title=", ".join(f"{AXIS_SYMBOLS[k]} = {v:g}{AXIS_UNITS[k]}" for k, v in chosen.items()),
                     values=values, curves=[], lines=[])
        for i, value in enumerate(values):
            runs = select_runs(sub, **{vary: value})
            runs = runs[runs["run_id"].isin(thermo)]
            if runs.empty:
                continue
            t, y = set_mean_series(runs, thermo, "E_kin", runs["collision_energy_J"].to_numpy())
            half = float(t[int(np.argmax(y <= 0.5 * y[0]))]) if (y <= 0.5 * y[0]).any() else float("nan")
            entry["curves"].append((i, t, y))
            entry["lines"].append({vary: float(value), "runs": len(runs),
                                   "Ekin_over_E_2us": float(np.interp(2e-6, t, y)), "Ekin_over_E_end": float(y[-1]),
                                   "t_end_us": float(t[-1] * _US), "t_half_us": half * _US})
    return panels


def draw_fig11(name: str, panels: list[dict], path: Path) -> Path:
    """Fig. 11 of `panels` (fig11_panels): E_kin(t)/E on a shared logarithmic scale, a line per value of what
    varies, one time axis for all panels and a dot where a line ends early."""
    fig = new_figure(12.6, 4.4)
    axes = fig.subplots(1, 3, squeeze=False, sharey=True)[0]
    t_max, ends, early = 0.0, {}, False
    for ax, entry in zip(axes, panels, strict=True):
        panel, vary = entry["panel"], entry["vary"]
        if entry["chosen"] is None:
            text = ", ".join(f"{AXIS_SYMBOLS[k]} = {v:g}{AXIS_UNITS[k]}" for k, v in entry["fixed"].items())
            empty_panel(ax, f"({panel}) {text}\nnot in this campaign")
            continue
        colors = ordered_colors(len(entry["values"]))
        ends[panel] = (ax, [])
        for i, t, y in entry["curves"]:
            value = entry["values"][i]
            ax.plot(t * _US, y, color=colors[i], lw=1.5, label=f"{AXIS_SYMBOLS[vary]} = {value:g}{AXIS_UNITS[vary]}")
            ends[panel][1].append((float(t[-1] * _US), float(y[-1]), colors[i]))
            t_max = max(t_max, float(t[-1] * _US))
        ax.set_yscale("log")
        ax.set_title(f"({panel}) {entry['title']}" + ("" if entry["exact"] else " (stands in)"), fontsize=8,
                     loc="left")
        ax.set_xlabel("t [µs]")
        ax.grid(alpha=0.25)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=min(len(entry["values"]), 3),
                  frameon=False)
    for ax, lines in ends.values():  # one time axis for all panels: the longest line's end
        ax.set_xlim(0, t_max)
        early |= mark_early_ends(ax, lines, t_max)
    if ends:  # the shared E_kin/E scale, named and labelled on the first panel drawn
        first = next(iter(ends.values()))[0]
        first.set_ylabel("$E_{kin}/E$")
        first.yaxis.set_tick_params(labelleft=True)
        log_ticks(first.yaxis)
    fig.suptitle(f"{name}: Fig. 11, $E_{{kin}}(t)/E$ of every grain (the departed at their state when deleted), "
                 "mean over orientations" + (f"\n{EARLY_STOP_NOTE}" if early else ""), fontsize=10)
    return save_figure(fig, path)


def add_fig11(sec: Section, table: pd.DataFrame, records: list[dict]) -> None:
    """Fig. 11 into the campaign's section: the paper's words, the figure, its lines' numbers and the verdict
    lines."""
    sec.add("### Fig. 11: E_kin(t)/E", "",
            "> Paper: (a) N = 2500, 0.75 A_orig: \"for higher collision velocities, energy will initially be "
            "dissipated faster [...] but collisions at lower velocities dissipate energy for a longer time and [...] "
            "at the end of the simulation have dissipated a higher fraction\"; (b) 20 m/s, A_orig: \"large-cluster "
            "collisions lead to longer-lasting energy dissipation\"; (c) N = 2500, 20 m/s: \"only negligibly "
            "affected by the dissipation constant A [...] affects the collision time scale only negligibly. However, "
            "energy dissipation proceeds for longer time scales for large values of A\".", "")
    panels = fig11_panels(table, records)
    rows, found = [], {}
    for entry in panels:
        panel, vary, fixed = entry["panel"], entry["vary"], entry["fixed"]
        if entry["chosen"] is None:
            text = ", ".join(f"{AXIS_SYMBOLS[k]} = {v:g}{AXIS_UNITS[k]}" for k, v in fixed.items())
            sec.add(f"- ({panel}) {text}: not in this campaign"
                    + ("" if sec.name == PAPER_CAMPAIGN or "n_grains" not in fixed else
                       f", nor N within {100 * STAND_IN_N:.0f} % of it: not compared"))
            sec.statements.not_compared(f"Fig. 11{panel}", f"E_kin(t)/E at {text}", "", "no such set in this campaign")
            continue
        found[panel] = {"fixed": entry["chosen"], "exact": entry["exact"], "lines": entry["lines"]}
        for line in entry["lines"]:
            half = line["t_half_us"]
            rows.append([panel, entry["title"] + ("" if entry["exact"] else " (stands in)"),
                         f"{AXIS_SYMBOLS[vary]} = {line[vary]:g}", line["runs"],
                         f"{half:.3f}" if math.isfinite(half) else "not within the run",
                         f"{line['Ekin_over_E_2us']:.4f}", f"{line['Ekin_over_E_end']:.4f} at {line['t_end_us']:.3g}"])
    sec.data["fig11"] = found
    sec.figure(draw_fig11(sec.name, panels, sec.fig_dir / "fig11_paper_panels.png"), f"{sec.name}: Fig. 11")
    if rows:
        sec.add(_md_table(["panel", "fixed", "line", "runs", "E_kin = E/2 at t [us]", "E_kin/E at 2 us",
                           "E_kin/E at the end, t [us]"], rows))
    # the paper's statements as orderings of the lines' ends (kinetic energy left = less dissipated), and
    # (c)'s time scale: the time at which E_kin falls to E/2 within FIG11_TIME_SCALE of each other across A
    said = {"a": (1, "lower v dissipate a higher fraction"), "b": (-1, "larger N dissipate for longer"),
            "c": (-1, "dissipation proceeds for longer at larger A")}
    verdicts = []

    def check(panel: str, measured: str, ours: str, claim: str, holds: bool) -> None:
        text = f"({panel}) {measured} {ours}; the paper: {claim}"
        verdicts.append(f"{text}: {'holds' if holds else '**does not hold**'}")
        stand_in = "" if found[panel]["exact"] else " (" + ", ".join(
            f"{AXIS_SYMBOLS[k]} = {v:g}" for k, v in found[panel]["fixed"].items()) + " stands in)"
        sec.statements.claim(f"Fig. 11{panel}{stand_in}", measured, ours, claim, holds, f"Fig. 11{text}.")

    for panel, (sign, claim) in said.items():
        lines = found.get(panel, {}).get("lines", [])
        if len(lines) < 2:
            continue
        ends = [line["Ekin_over_E_end"] for line in lines]
        vary = [k for k in lines[0] if k in AXIS_SYMBOLS][0]
        check(panel, f"E_kin/E at the end for increasing {AXIS_SYMBOLS[vary]}", ", ".join(f"{e:.3g}" for e in ends), claim,
              all(sign * (y - x) >= 0 for x, y in zip(ends, ends[1:], strict=False)))
    lines = found.get("c", {}).get("lines", [])
    halves = [line["t_half_us"] for line in lines if math.isfinite(line["t_half_us"])]
    if len(halves) > 1:
        check("c", "E_kin falls to E/2 for increasing A at", f"{', '.join(f'{h:.3g}' for h in halves)} us",
              f"the collision time scale only negligibly affected (read: within {100 * FIG11_TIME_SCALE:.0f} %)",
              max(halves) <= (1.0 + FIG11_TIME_SCALE) * min(halves))
    if verdicts:
        sec.add("The paper's statements, checked on these lines:", "", *(f"- {v}" for v in verdicts), "")
