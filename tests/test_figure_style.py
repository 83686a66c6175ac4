"""The campaign figures read at a glance: log axes with at least three labelled ticks, panels lettered
(a), (b), ... in order, legends outside every axes, N told apart by colour where the sweep has one
damping, the collapse-quality band wide enough to see, and a note where a line ends early. Each is
checked on the drawn Figure (after a draw, in pixels), against what the data make the right answer."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from dustcampaign.report import style
from dustcampaign.report.figures import EARLY_STOP_NOTE, panels_figure, quality_figure, time_series_figure
from dustcampaign.report.paper_values import PAPER_ALPHA, PAPER_BETA
from dustcampaign.report.plots import new_figure
from dustcampaign.report.scaling import fit_scaling
from test_figures import full_table as _synthetic_table


def full_table():
    """The synthetic campaign of test_figures as a records table has it: equal sizes, N_p = N."""
    table = _synthetic_table()
    table["projectile_grains"] = table["n_grains"]
    table["mass_ratio"] = 1.0
    return table


def _drawn(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def _labels(axis) -> list[tuple[float, str]]:
    """(value, text) of the labelled major ticks that lie within the axis' limits, as drawn."""
    lo, hi = sorted(axis.get_view_interval())
    return [(t.get_loc(), t.label1.get_text()) for t in axis.get_major_ticks()
            if t.label1.get_visible() and t.label1.get_text() and lo <= t.get_loc() <= hi]


@pytest.mark.parametrize("limits", [(1500, 12000), (3.0, 5.0), (0.08, 1.05), (0.62, 0.76), (2.0, 120.0),
                                    (1.01, 1.2), (40.0, 460.0)])
def test_a_log_axis_shows_at_least_three_labels_that_name_their_ticks(limits):
    fig = new_figure(4, 3)
    ax = fig.subplots()
    ax.plot(limits, limits)
    ax.set_xscale("log")
    ax.set_xlim(*limits)
    shown = style.log_ticks(ax.xaxis)
    _drawn(fig)
    labels = _labels(ax.xaxis)
    assert len(labels) == shown >= style.MIN_LOG_LABELS, labels
    for value, text in labels:  # each label is its tick's value, to three significant digits
        assert float(text) == pytest.approx(value, rel=5e-3)


def _single_damping_table():
    table = full_table()
    return table[table.damping_ratio == table.damping_ratio.max()].reset_index(drop=True)


@pytest.mark.parametrize("columns", [[(0.0, 0.0, "against E/E_sep")],
                                     [(PAPER_ALPHA, 0.0, "paper"), (0.7, 0.0, "fitted")],
                                     [(PAPER_ALPHA, PAPER_BETA, "paper"), (0.7, 0.9, "fitted")]])
def test_figs_6_to_8_lettered_with_the_legend_outside_and_enough_ticks(columns):
    table = full_table()
    fig = panels_figure(table, columns, "synthetic: Fig. 7")
    renderer = _drawn(fig)
    axes = fig.axes
    assert len(axes) == 2 * len(columns)
    assert [ax.get_title(loc="left")[:3] for ax in axes] == [f"({chr(97 + k)})" for k in range(len(axes))]
    assert not any(ax.get_legend() for ax in axes)  # no legend inside a panel
    legend = fig.legends[0].get_window_extent(renderer)
    for ax in axes:
        assert not legend.overlaps(ax.get_window_extent(renderer)), ax.get_title(loc="left")
        assert len(_labels(ax.xaxis)) >= style.MIN_LOG_LABELS
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    sizes, dampings = sorted(table.n_grains.unique()), sorted(table.damping_ratio.unique())
    assert texts == [f"N = {n}" for n in sizes] + [f"A = {a:g} $A_{{orig}}$" for a in dampings]


def test_one_damping_tells_the_sizes_apart_by_colour():
    """The issue's 'one blue': with a single A, each N has its own colour, the legend's colour for it."""
    table = _single_damping_table()
    fig = panels_figure(table, [(0.0, 0.0, "")], "one damping")
    sizes = sorted(table.n_grains.unique())
    lines = [line for line in fig.axes[0].get_lines() if line.get_linestyle() != "None"]  # not the error caps
    assert len(lines) == len(sizes)
    colours = {tuple(np.round(to_rgba(line.get_color()), 6)) for line in lines}
    assert len(colours) == len(sizes)
    legend = {t.get_text(): tuple(np.round(to_rgba(h.get_color()), 6))
              for t, h in zip(fig.legends[0].get_texts(), fig.legends[0].legend_handles, strict=True)}
    assert {legend[f"N = {n}"] for n in sizes} == colours


def test_the_collapse_quality_band_is_seen_and_s_is_explained():
    fits = fit_scaling(full_table(), samples=8)
    fig = quality_figure(fits, {"alpha": PAPER_ALPHA, "beta": PAPER_BETA})
    _drawn(fig)
    zoomed = fig.axes[len(fits):]
    for ax, fit in zip(zoomed, fits.values(), strict=True):
        lo, hi = ax.get_xlim()
        assert lo <= fit.value - fit.stderr and fit.value + fit.stderr <= hi
        assert 2 * fit.stderr / (hi - lo) >= 0.1  # the band covers a tenth of the panel at least
        assert f"S = {fit.quality:.3g}" in ax.get_title(loc="left")
    assert "S about 1: the curves agree within their errors" in fig._suptitle.get_text()
    letters = [ax.get_title(loc="left")[:3] for ax in fig.axes]
    assert letters == [f"({chr(97 + k)})" for k in range(2 * len(fits))]


def _series(table, end_of):
    """N_s(t) rising to each run's final value, every run ending at end_of(row) [s]."""
    out = {}
    for row in table.itertuples():
        t = np.linspace(0.0, end_of(row), 9)
        out[row.run_id] = {"time": t.tolist(), "Ns": (row.final_Ns * t / t[-1]).tolist(),
                           "E_kin": (row.collision_energy_J * np.exp(-t / 1e-6)).tolist()}
    return out


def test_lines_that_end_early_get_a_dot_and_a_note():
    table = full_table()
    table["run_id"] = [f"r{i}" for i in range(len(table))]
    fastest = table.velocity.max()
    series = _series(table, lambda row: 2e-6 if row.velocity == fastest else 4e-6)
    fig = time_series_figure(table, series, "Ns", "N_s", False, "synthetic: Fig. 9")
    dots = [line for ax in fig.axes for line in ax.get_lines() if line.get_marker() == "o"]
    sets_that_end_early = table[table.velocity == fastest].groupby(["n_grains", "damping_ratio"]).ngroups
    assert len(dots) == sets_that_end_early
    assert all(line.get_xdata()[0] == pytest.approx(2.0) for line in dots)
    assert EARLY_STOP_NOTE in fig._suptitle.get_text()
    renderer = _drawn(fig)
    legend = fig.legends[0].get_window_extent(renderer)
    assert not any(legend.overlaps(ax.get_window_extent(renderer)) for ax in fig.axes if ax.get_visible())
    same_end = time_series_figure(table, _series(table, lambda row: 4e-6), "E_kin", "E", True, "synthetic: Fig. 11")
    assert EARLY_STOP_NOTE not in same_end._suptitle.get_text()
    assert not [line for ax in same_end.axes for line in ax.get_lines() if line.get_marker() == "o"]
    _drawn(same_end)
    labelled = [ax for ax in same_end.axes if ax.get_visible() and ax.get_ylabel()]  # the others share its y
    assert labelled and all(len(_labels(ax.yaxis)) >= style.MIN_LOG_LABELS for ax in labelled)
