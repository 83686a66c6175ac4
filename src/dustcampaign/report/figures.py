"""A campaign's figures and tables from its table: Figs. 2-5 of one run when its frames are given
(snapshots and density maps, figs2_5), Figs. 6-8 (X and N_s against E/E_sep and the scaled
energies), the collapse quality S(alpha) and S(beta), Figs. 9 and 11 of every set, Table 1 (energy balance,
table1) and the fitted exponents; for a campaign of two sizes also the outcome map, the target's mass change
and the collapse onto the equal sizes (mass_ratio_figures).
It draws and writes what results and scaling compute; it must not run the engine or analyse runs itself.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from ..errors import DustError
from ..io.atomic import write_text_atomic
from ..model.pair import SCALING_SIZES, ScalingSize
from .balance_markdown import balance_markdown
from .figs2_5 import figures_2_to_5
from .mass_ratio import has_two_sizes
from .mass_ratio_figures import two_size_files
from .paper_values import PAPER_ALPHA, PAPER_BETA
from .plots import new_figure, save_figure
from .results import write_table
from .scaling import ExponentFit, curve_points, fit_scaling, scaling_variable
from .style import (
    colour_and_style_handles,
    damping_style,
    label_panel,
    log_ticks,
    ordered_colors,
    outside_legend,
)
from .table1 import energy_balance_table, paper_table1_comparison
from .text import frame_table

__all__ = ["campaign_figures", "collapse_figure", "panels_figure", "quality_figure", "set_mean_series", "EARLY_STOP_NOTE",
           "mark_early_ends", "time_series_figure"]

_QUANTITIES = (("final_X", "X (Eq. 16)"), ("final_Ns", "$N_s$ (Eq. 17)"))
_PJ = 1e12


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


def set_mean_series(runs: pd.DataFrame, series: dict, key: str, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
                t, y = set_mean_series(runs, series, key, scale)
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


def campaign_figures(table: pd.DataFrame, out_dir: Path, name: str, samples: int = 200,
                     series: dict[str, dict] | None = None, run_dirs: dict[str, Path] | None = None) -> dict[str, Path]:
    """Every figure and table of one campaign's table into out_dir; returns name -> path. With the
    runs' time series (results.run_series), also N_s(t) and E_kin(t)/E (Figs. 9 and 11); with the runs'
    directories (or run files, such as a records folder's frame excerpt), Figs. 2-5 of one run of the
    paper's or Table 1's set (figs2_5.figures_2_to_5)."""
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
                                                  f"{frame_table(versus)}")

    if series:
        files["fig9"] = _time_series_plot(table, series, "Ns", "$N_s$", False,
                                          f"{name}: Fig. 9, $N_s(t)$ of every set, mean over orientations",
                                          out_dir / "fig9_Ns_vs_time.png")
        files["fig11"] = _time_series_plot(table, series, "E_kin", "$E_{kin} / E$", True,
                                           f"{name}: Fig. 11, $E_{{kin}}(t)/E$ of every set, mean over orientations",
                                           out_dir / "fig11_Ekin_vs_time.png")
    if run_dirs:
        files.update(figures_2_to_5(table, run_dirs, out_dir))
    if has_two_sizes(table):
        files.update(two_size_files(table, out_dir, name, samples))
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
