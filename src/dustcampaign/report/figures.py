"""A campaign's figures and tables from its table: Figs. 2-5 of one run when its frames are given
(snapshots and density maps), Figs. 6-8 (X and N_s against E/E_sep and the scaled
energies), the collapse quality S(alpha) and S(beta), Table 1 (energy balance) and the fitted exponents;
for a campaign of two sizes also the outcome map, the target's mass change and the collapse onto the
equal sizes (mass_ratio.py).
It draws and writes what results and scaling compute; it must not run the engine or analyse runs itself.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from ..errors import DustError
from ..io.atomic import write_text_atomic
from ..io.runfile import RunFile
from ..model.pair import SCALING_SIZES, ScalingSize
from .balance_markdown import balance_markdown
from .mass_ratio import collapse_onto_equal, collapse_table, has_two_sizes, mass_change, outcome_map
from .plots import PAPER_DENSITY_TIMES, density_figure, new_figure, resolve_run_file, save_figure
from .results import READING_COLUMNS, TABLE1_COLUMNS, write_table
from .scaling import PAPER_ALPHA, PAPER_BETA, ExponentFit, curve_points, fit_scaling, scaling_variable
from .style import (
    colour_and_style_handles,
    damping_style,
    label_panel,
    log_ticks,
    ordered_colors,
    outside_legend,
)

__all__ = ["campaign_figures", "collapse_figure", "energy_balance_table", "paper_table1_comparison"]

_QUANTITIES = (("final_X", "X (Eq. 16)"), ("final_Ns", "$N_s$ (Eq. 17)"))
_PJ = 1e12
# Table 1 of the paper [pJ]: N = 1250, v = 20 m/s, at 2 us, per A / A_orig (mean of its collisions)
PAPER_TABLE1_SET = {"n_grains": 1250, "velocity": 20.0}
PAPER_TABLE1 = {
    1.0: {"W_f_n_pJ": -192.83, "W_f_s_pJ": -190.28, "W_t_r_pJ": -4.03, "W_t_s_pJ": 28.63, "W_t_t_pJ": -20.48,
          "collision_energy_pJ": 459.69, "E_kin_pJ": 78.67, "E_rot_pJ": 3.20, "E_diss_pJ": 378.99, "E_fin_pJ": 460.86},
    0.5: {"W_f_n_pJ": -147.11, "W_f_s_pJ": -215.04, "W_t_r_pJ": -2.22, "W_t_s_pJ": 25.60, "W_t_t_pJ": -18.64,
          "collision_energy_pJ": 459.69, "E_kin_pJ": 98.76, "E_rot_pJ": 4.04, "E_diss_pJ": 357.40, "E_fin_pJ": 460.20},
}


def _sizes(table: pd.DataFrame) -> list[tuple[int, int]]:
    """The table's (N_t, N_p), N_p = N_t for equal sizes, sorted by N_t and then the largest N_p first."""
    n_p = table["projectile_grains"] if "projectile_grains" in table.columns else table["n_grains"]
    return sorted({(int(a), int(b)) for a, b in zip(table["n_grains"], n_p, strict=True)}, key=lambda s: (s[0], -s[1]))


def _of_size(table: pd.DataFrame, size: tuple[int, int]) -> pd.Series:
    n_p = table["projectile_grains"] if "projectile_grains" in table.columns else table["n_grains"]
    return (table["n_grains"] == size[0]) & (n_p == size[1])


def _size_label(size: tuple[int, int]) -> str:
    return f"N = {size[0]}" if size[0] == size[1] else f"N = {size[0]}+{size[1]}"


def _scatter_sets(ax, points: pd.DataFrame, alpha: float, beta: float, scaling_size: ScalingSize = "total") -> None:
    """Set means with their standard errors: one colour per N (per N_t + N_p; style.ordered_colors), one
    line style and marker per A (style.damping_style); the x axis logarithmic with at least three labels;
    `scaling_size`: the N of N^alpha for two sizes (model.pair.scaling_grains)."""
    sizes = _sizes(points)
    dampings = sorted(points["damping_ratio"].unique())
    colors = dict(zip(sizes, ordered_colors(len(sizes)), strict=True))
    for size in sizes:
        for k, a in enumerate(dampings):
            curve = points[_of_size(points, size) & (points.damping_ratio == a)].sort_values("E_over_Esep")
            if curve.empty:
                continue
            ax.errorbar(scaling_variable(curve, alpha, beta, scaling_size), curve["mean"], yerr=curve["sigma"], ms=5, lw=1.2,
                        capsize=2, color=colors[size], label=f"{_size_label(size)}, A = {a:g} $A_{{orig}}$",
                        **damping_style(k))
    ax.set_xscale("log")
    ax.grid(alpha=0.25, which="major")
    log_ticks(ax.xaxis)


def _sets_legend(fig, points: pd.DataFrame) -> None:
    """One legend for all panels, beside them: the colour of each N, the line and marker of each A."""
    sizes = _sizes(points)
    dampings = sorted(points["damping_ratio"].unique())
    handles = colour_and_style_handles(
        [(_size_label(size), c) for size, c in zip(sizes, ordered_colors(len(sizes)), strict=True)],
        [(f"A = {a:g} $A_{{orig}}$", damping_style(k)) for k, a in enumerate(dampings)])
    outside_legend(fig, handles, where="bottom")


def _axis_label(alpha: float, beta: float) -> str:
    if alpha == 0 and beta == 0:
        return "$E / E_{sep}$"
    text = f"$E / [E_{{sep}} (2N)^{{{alpha:.3g}}}"
    if beta != 0:
        text += f" (A/A_{{orig}})^{{{beta:.3g}}}"
    return text + "]$"


def panels_figure(table: pd.DataFrame, columns: list[tuple[float, float, str]], title: str):
    """Rows X and N_s, one column per (alpha, beta, heading): the Figure of Figs. 6-8, its panels lettered
    (a), (b), ... row by row and its legend beside them."""
    fig = new_figure(4.6 * len(columns) + 1.0, 7.8)
    axes = fig.subplots(2, len(columns), squeeze=False)
    points = {}
    for row, (quantity, label) in enumerate(_QUANTITIES):
        points[quantity] = curve_points(table, quantity)
        for col, (alpha, beta, heading) in enumerate(columns):
            ax = axes[row][col]
            _scatter_sets(ax, points[quantity], alpha, beta)
            ax.set_xlabel(_axis_label(alpha, beta))
            ax.set_ylabel(label)
            label_panel(ax, row * len(columns) + col, heading)
    _sets_legend(fig, points[_QUANTITIES[0][0]])
    fig.suptitle(title + "\nfinal values, mean ± standard error over the orientations", fontsize=10)
    return fig


def _panels(table: pd.DataFrame, columns: list[tuple[float, float, str]], title: str, path: Path) -> Path:
    return save_figure(panels_figure(table, columns, title), path)


_QUALITY_TITLES = {
    "alpha": "$\\alpha$: the sizes N collapsed at each A ($\\beta$ = 0)",
    "beta": "$\\beta$: all (N, A) curves collapsed, at the fitted $\\alpha$",
    "beta_at_paper_alpha": "$\\beta$: all (N, A) curves collapsed, at $\\alpha$ = 2/3",
}
_QUALITY_ZOOM = 6.0  # the lower row spans the fit ± this many bootstrap errors


def quality_figure(fits: dict[str, ExponentFit], paper: dict[str, float]):
    """S(exponent) of each fit: the whole scan above, the fit ± its bootstrap error (the band) and the
    paper's value below, zoomed so that the band is seen; S explained in the title."""
    fig = new_figure(4.8 * len(fits), 6.4)
    axes = fig.subplots(2, len(fits), squeeze=False)
    for col, (key, fit) in enumerate(fits.items()):
        finite = np.isfinite(fit.scan_quality)
        x, s = fit.scan_x[finite], fit.scan_quality[finite]
        for row, ax in enumerate(axes[:, col]):
            ax.semilogy(x, s, "k-", lw=1.2, label="S against the exponent")
            if np.isfinite(fit.stderr):
                ax.axvspan(fit.value - fit.stderr, fit.value + fit.stderr, color="tab:red", alpha=0.3, lw=0,
                           label="fit ± bootstrap error")
            ax.axvline(fit.value, color="tab:red", lw=1.2, label="fitted value (minimum of S)")
            ax.axvline(paper[fit.name], color="tab:blue", ls="--", lw=1.2, label="the paper's value")
            ax.axhline(1.0, color="0.5", ls=":", lw=1, label="S = 1: agree within their errors")
            ax.set_xlabel(f"$\\{fit.name}$")
            ax.set_ylabel("collapse quality S")
            if row == 1:
                width = _QUALITY_ZOOM * (fit.stderr if np.isfinite(fit.stderr) and fit.stderr > 0 else 0.02)
                lo = min(fit.value - width, paper[fit.name] - 0.2 * width)
                hi = max(fit.value + width, paper[fit.name] + 0.2 * width)
                near = (x >= lo) & (x <= hi)
                ax.set_xlim(lo, hi)
                ax.set_ylim(0.7, max(2.0, 1.5 * float(np.max(s[near], initial=fit.quality))))
            else:
                ax.set_ylim(0.7, None)
            log_ticks(ax.yaxis)
            ax.grid(alpha=0.25, which="major")
        label_panel(axes[0, col], col, _QUALITY_TITLES.get(key, key.replace("_", " ")))
        label_panel(axes[1, col], len(fits) + col, f"near the minimum: fit {fit.value:.3f} ± {fit.stderr:.3f}, paper "
                    f"{paper[fit.name]:.3g}\nS = {fit.quality:.3g} at the fit: the curves about "
                    f"{math.sqrt(fit.quality):.2g} errors apart")
    outside_legend(fig, axes[1, 0].get_legend_handles_labels()[0], where="bottom", ncol=5)
    fig.suptitle("collapse quality S: the mean over pairs of curves of (y$_p$ - y$_q$)$^2$ / ($\\sigma_p^2$ + "
                 "$\\sigma_q^2$) where they overlap; S about 1: the curves agree within their errors, S = k: they "
                 "differ by about $\\sqrt{k}$ errors", fontsize=9)
    return fig


def collapse_figure(table: pd.DataFrame, alphas: dict[ScalingSize, float], title: str, path: Path) -> Path:
    """N_s of every (N_t, N_p) curve against E / (E_sep N^alpha), a panel per choice of N (model.pair.SCALING_SIZES)
    at its fitted alpha (`alphas`; a choice without one is drawn at the paper's 2/3)."""
    fig = new_figure(4.6 * len(SCALING_SIZES) + 1.0, 4.6)
    axes = fig.subplots(1, len(SCALING_SIZES), squeeze=False)[0]
    for k, (ax, size) in enumerate(zip(axes, SCALING_SIZES, strict=True)):
        alpha = alphas.get(size, PAPER_ALPHA)
        points = curve_points(table, "final_Ns", size)
        _scatter_sets(ax, points, alpha, 0.0, size)
        n = "N_t + N_p" if size == "total" else "2\\,\\min(N_t, N_p)"
        ax.set_xlabel(f"$E / [E_{{sep}} ({n})^{{{alpha:.3g}}}]$")
        ax.set_ylabel("$N_s$ (Eq. 17)")
        label_panel(ax, k, f"N = {'N_t + N_p' if size == 'total' else '2 min(N_t, N_p)'}: $\\alpha$ = {alpha:.3f}"
                    + ("" if size in alphas else " (not fitted: 2/3)"))
    _sets_legend(fig, points)
    fig.suptitle(title + "\nfinal values, mean ± standard error over the orientations", fontsize=10)
    return save_figure(fig, path)


def _quality_plot(fits: dict[str, ExponentFit], paper: dict[str, float], path: Path) -> Path:
    return save_figure(quality_figure(fits, paper), path)


def _set_mean_series(runs: pd.DataFrame, series: dict, key: str, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean over a set's runs of series[key] / scale at every time any of them has (their cadences may
    differ); a run that stopped early (its fragments and kinetic energy had settled) keeps its last value."""
    traces = [(np.asarray(series[r]["time"]), np.asarray(series[r][key], dtype=float) / e)
              for r, e in zip(runs["run_id"], scale, strict=True) if r in series]
    times = np.unique(np.concatenate([t for t, _ in traces]))
    return times, np.mean([np.interp(times, t, y) for t, y in traces], axis=0)


EARLY_STOP_NOTE = ("dot: a line ends where the last run of its set ended, stopped early once its fragments and "
                   "kinetic energy had settled;\nthe mean holds each shorter run's last value")


def mark_early_ends(ax, ends: list[tuple[float, float, tuple]], t_max: float) -> bool:
    """A dot at the end (t, y, colour) of each line that ends before t_max (an early stop); True if any."""
    early = [(t, y, c) for t, y, c in ends if t < t_max * (1 - 1e-6)]
    for t, y, c in early:
        ax.plot([t], [y], "o", ms=3.5, color=c, zorder=3)
    return bool(early)


def time_series_figure(table: pd.DataFrame, series: dict, key: str, ylabel: str, relative: bool, title: str):
    """One panel per N (per N_t + N_p), lettered; a line per (v, A), the mean over orientations (Figs. 9 and 11): colour
    the velocity, line style the damping, a dot where a line ends early; the legend beside the panels."""
    sizes = _sizes(table)
    velocities = sorted(table["velocity"].unique())
    dampings = sorted(table["damping_ratio"].unique())
    colors = dict(zip(velocities, ordered_colors(len(velocities)), strict=True))
    cols = min(len(sizes), 4)
    rows = -(-len(sizes) // cols)
    fig = new_figure(4.4 * cols + 0.6, 3.4 * rows + 1.2)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False, sharey=True).ravel())
    ends: dict[int, list] = {}
    for p, (ax, size) in enumerate(zip(axes, sizes, strict=False)):
        ends[p] = []
        for v in velocities:
            for j, a in enumerate(dampings):
                runs = table[_of_size(table, size) & (table.velocity == v) & (table.damping_ratio == a)]
                if runs.empty or not any(r in series for r in runs["run_id"]):
                    continue
                scale = runs["collision_energy_J"].to_numpy() if relative else np.ones(len(runs))
                t, y = _set_mean_series(runs, series, key, scale)
                ax.plot(t * 1e6, y, color=colors[v], lw=1.2, linestyle=damping_style(j)["linestyle"])
                ends[p].append((float(t[-1] * 1e6), float(y[-1]), colors[v]))
        label_panel(ax, p, _size_label(size))
        ax.set_xlabel("t [µs]")
        if p % cols == 0:
            ax.set_ylabel(ylabel)
        ax.grid(alpha=0.25)
    if relative:
        for ax in axes[:len(sizes)]:
            ax.set_yscale("log")
    t_max = max((t for e in ends.values() for t, _, _ in e), default=0.0)
    early = False
    for p, ax in enumerate(axes[:len(sizes)]):
        early |= mark_early_ends(ax, ends[p], t_max)
        if relative:
            log_ticks(ax.yaxis)
    for ax in axes[len(sizes):]:
        ax.set_visible(False)
    handles = colour_and_style_handles([(f"v = {v:g} m/s", colors[v]) for v in velocities],
                                       [(f"A = {a:g} $A_{{orig}}$", damping_style(j)) for j, a in enumerate(dampings)],
                                       marker=False)
    if early:
        handles.append(Line2D([], [], color="0.3", marker="o", ms=3.5, ls="none",
                              label="ended early\n(early stop)"))
    outside_legend(fig, handles, where="bottom")
    fig.suptitle(title + (f"\n{EARLY_STOP_NOTE}" if early else ""), fontsize=10)
    return fig


def _time_series_plot(table: pd.DataFrame, series: dict, key: str, ylabel: str, relative: bool, title: str,
                      path: Path) -> Path:
    return save_figure(time_series_figure(table, series, key, ylabel, relative, title), path)


def energy_balance_table(table: pd.DataFrame) -> pd.DataFrame:
    """Table 1 per set (N, v, A) and model reading: the mean over orientations of the energies [pJ] and
    its standard error (`<quantity>_se`), with E and the relative closure error."""
    columns = ["collision_energy_J", *TABLE1_COLUMNS, "closure_error"]
    sizes = ["n_grains", "projectile_grains"] if has_two_sizes(table) else ["n_grains"]
    sets = table.groupby([*sizes, "velocity", "damping_ratio", *READING_COLUMNS], sort=True)
    out = sets[columns].mean()
    errors = sets[list(TABLE1_COLUMNS)].sem()
    for column in TABLE1_COLUMNS:
        out[f"{column}_se"] = errors[column]
    out.insert(0, "runs", sets.size())
    for column in ["collision_energy_J", *TABLE1_COLUMNS, *(f"{c}_se" for c in TABLE1_COLUMNS)]:
        out[column] = out[column] * _PJ
    out = out.rename(columns={c: c.replace("_J", "_pJ") for c in out.columns})
    out.insert(1, "time_us", sets["table1_time_s"].first() * 1e6)
    return out.reset_index()


def paper_table1_comparison(balance: pd.DataFrame) -> pd.DataFrame:
    """Our Table 1 next to the paper's for the sets the paper reports (N = 1250, v = 20 m/s): one row
    per (A, model reading, quantity) with ours and its standard error, the paper's, and ours / paper.
    Empty if the campaign has no such set."""
    rows = []
    for a, paper in PAPER_TABLE1.items():
        match = balance[(balance.n_grains == PAPER_TABLE1_SET["n_grains"])
                        & np.isclose(balance.velocity, PAPER_TABLE1_SET["velocity"])
                        & np.isclose(balance.damping_ratio, a)]
        for _, ours in match.iterrows():
            reading = {c: ours[c] for c in READING_COLUMNS if c in ours}
            for quantity, value in paper.items():
                se = ours.get(quantity.replace("_pJ", "_pJ_se"), np.nan)
                rows.append({"damping_ratio": a, **reading, "runs": int(ours["runs"]), "quantity": quantity,
                             "ours_pJ": ours[quantity], "ours_se_pJ": se, "paper_pJ": value,
                             "ours_over_paper": ours[quantity] / value})
    return pd.DataFrame(rows, columns=["damping_ratio", *READING_COLUMNS, "runs", "quantity", "ours_pJ",
                                       "ours_se_pJ", "paper_pJ", "ours_over_paper"])


def _markdown(frame: pd.DataFrame, digits: int = 4) -> str:
    head = "| " + " | ".join(frame.columns) + " |"
    rule = "|" + "---|" * len(frame.columns)
    rows = ["| " + " | ".join(f"{v:.{digits}g}" if isinstance(v, float) else str(v) for v in row) + " |"
            for row in frame.itertuples(index=False)]
    return "\n".join([head, rule, *rows]) + "\n"


def _fit_summary(fits: dict, runs: int, samples: int) -> tuple[dict, str]:
    data = {"runs": runs, "bootstrap_samples": samples, "paper": {"alpha": PAPER_ALPHA, "beta": PAPER_BETA}}
    lines = [f"# Scaling fit ({runs} runs, {samples} bootstrap resamples of the orientations)", ""]
    for key, fit in fits.items():
        data[key] = fit.as_dict()
        lines.append(f"- {key.replace('_', ' ')}: {fit.value:.3f} ± {fit.stderr:.3f} (16-84 %: "
                     f"{fit.interval[0]:.3f} to {fit.interval[1]:.3f}); collapse quality S = {fit.quality:.3g}, "
                     f"{fit.n_curves} curves, overlap {100 * fit.overlap_fraction:.0f} % of possible")
    lines.append(f"- paper: alpha = {PAPER_ALPHA:.3f} (0.6-0.7), beta = {PAPER_BETA}")
    return data, "\n".join(lines) + "\n"


def _figures_2_to_5(table: pd.DataFrame, run_dirs: dict[str, Path], out_dir: Path) -> dict[str, Path]:
    """Fig. 2 (snapshot.figure2) and Figs. 3-5 (plots.density_figure at the paper's times within the
    run) of the figure run, with the density maps' numbers in fig3_5_densities.json; {} without one."""
    from .snapshot import figure2, figure_run_of

    run_id = figure_run_of(table, run_dirs)
    if run_id is None:
        return {}
    files = {"fig2": figure2(table, run_dirs, out_dir / "fig2_snapshots.png")}
    with RunFile(resolve_run_file(run_dirs[run_id])) as rf:
        t = rf.times - rf.times[0]
    half = 0.5 * float(np.min(np.diff(t))) if len(t) > 1 else 0.0
    times = [w for w in PAPER_DENSITY_TIMES if w <= t[-1] + half]
    files["fig3_5"], facts = density_figure(run_dirs[run_id], out_dir / "fig3_5_densities.png", times)
    files["fig3_5_json"] = write_text_atomic(out_dir / "fig3_5_densities.json",
                                             json.dumps({"run_id": run_id, **facts}, indent=1))
    return files


CLASS_COLORS = {"sticking": "#1b9e77", "bouncing": "#7570b3", "mass transfer": "#66a61e", "erosion": "#e6ab02",
                 "fragmentation": "#d95f02"}


def _panel_keys(frame: pd.DataFrame) -> list[tuple[int, float]]:
    return sorted({(int(n), float(a)) for n, a in zip(frame["n_grains"], frame["damping_ratio"], strict=True)})


def outcome_map_figure(cells: pd.DataFrame, title: str, path: Path) -> Path:
    """The outcome map (mass_ratio.outcome_map): velocity against mass ratio N_p/N_t, each cell coloured by its
    majority class with its share (and runs) written in it; one panel per target N and damping."""
    panels = _panel_keys(cells)
    ratios = sorted(cells["mass_ratio"].unique())
    velocities = sorted(cells["velocity"].unique())
    fig = new_figure(max(4.5, 1.25 * len(ratios) + 2.2) * len(panels), 0.75 * len(velocities) + 2.2)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, (n, a) in zip(axes, panels, strict=True):
        part = cells[(cells.n_grains == n) & (cells.damping_ratio == a)]
        for _, cell in part.iterrows():
            x, y = ratios.index(cell["mass_ratio"]), velocities.index(cell["velocity"])
            ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, color=CLASS_COLORS[cell["majority"]],
                                                      alpha=0.35 + 0.65 * float(cell["share"])))
            ax.text(x, y, f"{cell['majority']}\n{100 * cell['share']:.0f} % of {int(cell['runs'])}", ha="center",
                    va="center", fontsize=7)
        ax.set_xlim(-0.5, len(ratios) - 0.5)
        ax.set_ylim(-0.5, len(velocities) - 0.5)
        ax.set_xticks(range(len(ratios)), [f"{r:.3g}" for r in ratios])
        ax.set_yticks(range(len(velocities)), [f"{v:g}" for v in velocities])
        ax.set_xlabel("mass ratio $N_p / N_t$")
        ax.set_ylabel("v [m/s]")
        ax.set_title(f"target N = {n}, A = {a:g} $A_{{orig}}$", fontsize=10)
    handles = [Patch(color=color, label=cls) for cls, color in CLASS_COLORS.items()]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=11)
    return save_figure(fig, path)


def mass_change_figure(change: pd.DataFrame, title: str, path: Path) -> Path:
    """The target's mass change G / M_t (mass_ratio.mass_change) against velocity, a line per mass ratio, with
    the standard error over orientations; one panel per target N and damping."""
    panels = _panel_keys(change)
    fig = new_figure(5.0 * len(panels), 3.9)
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    cmap = matplotlib.colormaps["viridis"]
    ratios = sorted(change["mass_ratio"].unique())
    for ax, (n, a) in zip(axes, panels, strict=True):
        for k, ratio in enumerate(ratios):
            line = change[(change.n_grains == n) & (change.damping_ratio == a) & (change.mass_ratio == ratio)]
            line = line.sort_values("velocity")
            ax.errorbar(line["velocity"], line["mass_change"], yerr=line["mass_change_se"].fillna(0.0), fmt="o-",
                        ms=4, lw=1, capsize=2, color=cmap(k / max(len(ratios) - 1, 1)),
                        label=f"$N_p/N_t$ = {ratio:.3g}")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_xscale("log")
        log_ticks(ax.xaxis)
        ax.set_xlabel("v [m/s]")
        ax.set_ylabel("target's mass change $(M_L - M_t) / M_t$")
        ax.set_title(f"target N = {n}, A = {a:g} $A_{{orig}}$", fontsize=10)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=11)
    return save_figure(fig, path)


def _two_size_files(table: pd.DataFrame, out_dir: Path, name: str, samples: int) -> dict[str, Path]:
    """The outcome map, the target's mass change and the collapse onto the equal sizes of a two-size campaign."""
    files: dict[str, Path] = {}
    cells = outcome_map(table)
    files["outcome_map_csv"] = write_table(cells, out_dir / "outcome_map.csv")
    files["outcome_map"] = outcome_map_figure(cells, f"{name}: outcome map (majority class, its share)",
                                              out_dir / "outcome_map.png")
    change = mass_change(table)
    files["mass_change_csv"] = write_table(change, out_dir / "target_mass_change.csv")
    files["mass_change"] = mass_change_figure(change, f"{name}: the target's mass gain or loss",
                                              out_dir / "target_mass_change.png")
    if (table["projectile_grains"] == table["n_grains"]).any():
        fits = [collapse_onto_equal(table, size=size, samples=samples) for size in ("total", "smaller")]
        files["collapse_md"] = write_text_atomic(out_dir / "collapse_onto_equal.md",
                                                 "# N_s against E / (E_sep N^alpha): unequal sizes onto the equal "
                                                 f"ones\n\n{_markdown(collapse_table(fits))}")
        files["collapse_json"] = write_text_atomic(out_dir / "collapse_onto_equal.json",
                                                   json.dumps([f.as_dict() for f in fits], indent=1))
    return files


def campaign_figures(table: pd.DataFrame, out_dir: Path, name: str, samples: int = 200,
                     series: dict[str, dict] | None = None, run_dirs: dict[str, Path] | None = None) -> dict[str, Path]:
    """Every figure and table of one campaign's table into out_dir; returns name -> path. With the
    runs' time series (results.run_series), also N_s(t) and E_kin(t)/E (Figs. 9 and 11); with the runs'
    directories (or run files, such as a records folder's frame excerpt), Figs. 2-5 of one run of the
    paper's or Table 1's set (_figures_2_to_5)."""
    if table.empty:
        raise DustError(f"campaign {name!r}: no finished runs in the store yet (run `campaign run` first)")
    out_dir.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {"table": write_table(table, out_dir / "campaign.csv")}

    balance = energy_balance_table(table)
    files["table1_csv"] = write_table(balance, out_dir / "table1_energy_balance.csv")
    files["table1_md"] = write_text_atomic(out_dir / "table1_energy_balance.md", balance_markdown(balance))
    versus = paper_table1_comparison(balance)
    if not versus.empty:
        files["table1_paper"] = write_text_atomic(out_dir / "table1_vs_paper.md",
                                                  "# Table 1 against the paper (N = 1250, v = 20 m/s, 2 us) [pJ]\n\n"
                                                  f"{_markdown(versus)}")

    if series:
        files["fig9"] = _time_series_plot(table, series, "Ns", "$N_s$", False,
                                          f"{name}: Fig. 9, $N_s(t)$ of every set, mean over orientations",
                                          out_dir / "fig9_Ns_vs_time.png")
        files["fig11"] = _time_series_plot(table, series, "E_kin", "$E_{kin} / E$", True,
                                           f"{name}: Fig. 11, $E_{{kin}}(t)/E$ of every set, mean over orientations",
                                           out_dir / "fig11_Ekin_vs_time.png")
    if run_dirs:
        files.update(_figures_2_to_5(table, run_dirs, out_dir))
    if has_two_sizes(table):
        files.update(_two_size_files(table, out_dir, name, samples))
    files["fig6"] = _panels(table, [(0.0, 0.0, "against $E/E_{sep}$")], f"{name}: Fig. 6",
                            out_dir / "fig6_vs_E_over_Esep.png")
    try:
        fits = fit_scaling(table, samples=samples)
    except DustError as exc:
        fits = {}
        files["fit_md"] = write_text_atomic(out_dir / "scaling_fit.md", f"# Scaling fit\n\nnot determined: {exc}\n")
    alpha = fits["alpha"].value if "alpha" in fits else None
    fig7 = [(PAPER_ALPHA, 0.0, "paper: $\\alpha$ = 2/3")]
    if alpha is not None:
        fig7.append((alpha, 0.0, f"fitted: $\\alpha$ = {alpha:.3f} ± {fits['alpha'].stderr:.3f}"))
    files["fig7"] = _panels(table, fig7, f"{name}: Fig. 7", out_dir / "fig7_vs_scaled_alpha.png")
    if table["damping_ratio"].nunique() > 1:
        fig8 = [(PAPER_ALPHA, PAPER_BETA, "paper: $\\alpha$ = 2/3, $\\beta$ = 0.8")]
        if "beta" in fits:
            beta = fits["beta"]
            fig8.append((alpha, beta.value, f"fitted: $\\alpha$ = {alpha:.3f}, $\\beta$ = {beta.value:.2f} ± "
                                             f"{beta.stderr:.2f}"))
        files["fig8"] = _panels(table, fig8, f"{name}: Fig. 8", out_dir / "fig8_vs_scaled_alpha_beta.png")
    if fits:
        files["quality"] = _quality_plot(fits, {"alpha": PAPER_ALPHA, "beta": PAPER_BETA},
                                         out_dir / "collapse_quality.png")
        data, text = _fit_summary(fits, len(table), samples)
        files["fit_json"] = write_text_atomic(out_dir / "scaling_fit.json", json.dumps(data, indent=1))
        files["fit_md"] = write_text_atomic(out_dir / "scaling_fit.md", text)
    return files
