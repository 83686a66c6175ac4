"""The figures and tables of a campaign of two sizes: the outcome map (velocity against mass ratio, each cell its
majority class), the target's mass change against velocity, and the collapse onto the equal sizes
(mass_ratio.collapse_onto_equal) as Markdown and JSON. It draws and writes what mass_ratio computes."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import pandas as pd
from matplotlib.patches import Patch, Rectangle

from ..io.atomic import write_text_atomic
from .mass_ratio import collapse_onto_equal, collapse_table, mass_change, outcome_map
from .plots import new_figure, save_figure
from .results import write_table
from .style import log_ticks
from .text import frame_table

__all__ = ["CLASS_COLORS", "outcome_map_figure", "mass_change_figure", "two_size_files"]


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


def two_size_files(table: pd.DataFrame, out_dir: Path, name: str, samples: int) -> dict[str, Path]:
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
                                                 f"ones\n\n{frame_table(collapse_table(fits))}")
        files["collapse_json"] = write_text_atomic(out_dir / "collapse_onto_equal.json",
                                                   json.dumps([f.as_dict() for f in fits], indent=1))
    return files

