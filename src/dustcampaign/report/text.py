"""Numbers and tables as the report writes them in Markdown: a value to three figures (n/a when it is none),
a value with its error, a table of rows. It formats only; it computes nothing."""

from __future__ import annotations

import math

__all__ = ["fmt", "plus_minus", "md_table", "frame_table"]


def fmt(value, digits: int = 3) -> str:
    """`value` to `digits` significant figures; n/a for None or a non-finite float."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}g}"


def plus_minus(value: float, err: float | None, digits: int = 3) -> str:
    """"value ± err" to `digits` decimals; the value alone where err is None or not finite."""
    if err is None or not math.isfinite(err):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {err:.{digits}f}"


def md_table(header: list[str], rows: list[list]) -> str:
    """A Markdown table of `rows` under `header`, each cell as str() gives it."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def frame_table(frame, digits: int = 4) -> str:
    """A Markdown table of a DataFrame's columns and rows, a float to `digits` significant figures."""
    head = "| " + " | ".join(frame.columns) + " |"
    rule = "|" + "---|" * len(frame.columns)
    rows = ["| " + " | ".join(f"{v:.{digits}g}" if isinstance(v, float) else str(v) for v in row) + " |"
            for row in frame.itertuples(index=False)]
    return "\n".join([head, rule, *rows]) + "\n"

