"""How the campaign figures read: panel letters, log axes with enough labelled ticks, colours for an
ordered quantity (N or v) and line styles for the damping A, and legends kept outside the data.
It styles axes and figures that others have drawn; it computes nothing of the data."""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

__all__ = ["MIN_LOG_LABELS", "panel_letter", "label_panel", "log_ticks", "ordered_colors", "damping_style",
           "outside_legend", "colour_and_style_handles"]

MIN_LOG_LABELS = 3  # a log axis shows at least this many labelled ticks
_SEQUENCE_CMAP, _SEQUENCE_END = "plasma", 0.82  # dark blue to orange: ordered, and no pale yellow on white
_LINESTYLES = ("-", "--", ":", "-.")
_MARKERS = ("o", "s", "^", "D", "v", "P")
_LOG_SUBS = ((1.0,), (1.0, 2.0, 5.0), (1.0, 2.0, 3.0, 5.0, 7.0), tuple(float(k) for k in range(1, 10)))


def panel_letter(k: int) -> str:
    """'(a)' for k = 0, '(b)' for 1, ..."""
    return f"({chr(ord('a') + k)})"


def label_panel(ax, k: int, text: str = "", fontsize: float = 9) -> None:
    """The panel's letter, and `text` after it, as its title on the left."""
    ax.set_title(f"{panel_letter(k)} {text}".strip(), loc="left", fontsize=fontsize)


def _plain(value: float, _pos=None) -> str:
    """A tick value to three significant digits, without an exponent up to 1e6: 2000, 0.05, 1.23."""
    return f"{float(f'{value:.3g}'):g}"


def log_ticks(axis, min_labels: int = MIN_LOG_LABELS) -> int:
    """Label a log axis (ax.xaxis or ax.yaxis, its data already drawn) in plain numbers at 1, 2, 5 times a
    power of ten, or finer mantissas where fewer than `min_labels` of those lie within its limits (a
    short range); the other mantissas get unlabelled minor ticks. Returns the number of labels shown."""
    lo, hi = sorted(axis.get_view_interval())
    if lo <= 0:
        return 0
    ticks: list[float] = []
    for subs in _LOG_SUBS:
        ticks = _log_positions(lo, hi, subs)
        if len(ticks) >= min_labels:
            break
    if len(ticks) < min_labels:  # less than a factor 1.3 wide: evenly spaced plain numbers
        ticks = list(np.linspace(lo, hi, min_labels + 2)[1:-1])
    axis.set_major_locator(FixedLocator(ticks))
    axis.set_major_formatter(FuncFormatter(_plain))
    axis.set_minor_locator(LogLocator(base=10.0, subs=tuple(float(k) for k in range(1, 10))))
    axis.set_minor_formatter(NullFormatter())
    return len(ticks)


def _log_positions(lo: float, hi: float, subs: Sequence[float]) -> list[float]:
    """Every mantissa of `subs` times a power of ten within [lo, hi]."""
    out = []
    for power in range(math.floor(math.log10(lo)), math.floor(math.log10(hi)) + 1):
        for m in subs:
            value = m * 10.0 ** power
            if lo * (1 - 1e-9) <= value <= hi * (1 + 1e-9):
                out.append(value)
    return out


def ordered_colors(count: int) -> list[tuple]:
    """`count` colours in order (the smallest value dark blue, the largest orange), each clear on white."""
    cmap = matplotlib.colormaps[_SEQUENCE_CMAP]
    return [cmap(x) for x in np.linspace(0.0, _SEQUENCE_END, count)] if count > 1 else [cmap(0.0)]


def damping_style(k: int) -> dict:
    """Line style and marker of the k-th damping A (in increasing order)."""
    return {"linestyle": _LINESTYLES[k % len(_LINESTYLES)], "marker": _MARKERS[k % len(_MARKERS)]}


def colour_and_style_handles(colour_labels: Sequence[tuple[str, tuple]], style_labels: Sequence[tuple[str, dict]],
                             marker: bool = True) -> list[Line2D]:
    """Legend handles: one coloured line per (label, colour), then one grey line per (label, style) of
    damping_style (without its marker unless `marker`), so that a legend reads colour and style apart."""
    handles = [Line2D([], [], color=c, lw=2.0, label=label) for label, c in colour_labels]
    for label, style in style_labels:
        kw = dict(style) if marker else {"linestyle": style["linestyle"]}
        handles.append(Line2D([], [], color="0.3", lw=1.2, ms=5, label=label, **kw))
    return handles


def outside_legend(fig, handles: Sequence, title: str | None = None, where: str = "right", fontsize: float = 8,
                   ncol: int | None = None):
    """A figure legend beside the axes (`where`: "right", or "bottom" in as many columns as the figure's
    width holds), so that it covers no data."""
    loc = "outside right upper" if where == "right" else "outside lower center"
    if ncol is None:
        ncol = 1 if where == "right" else max(1, min(len(handles), int(fig.get_figwidth() / 1.5)))
    return fig.legend(handles=list(handles), loc=loc, fontsize=fontsize, title=title, title_fontsize=fontsize,
                      ncol=ncol, frameon=False)
