"""The paper's quantitative statements as verdict lines, and the rule that sorts a difference into one that
matters and one that is only detectable.

A statement is a number of the paper (or a claim about an ordering or a count) beside ours. Its verdict:
- a number: **agrees** when ours lies within SIGMAS standard errors of the paper's value; beyond that,
  **detectable only** when ours is still within MATERIAL_FRACTION (5 %) of the paper's value, or within the
  paper's own stated accuracy where it gives one (E_fin: "better than 1 %" of E), else **differs**;
- a claim: **holds** or **does not hold**, by a reading of the words stated beside it;
- **not compared**: the campaign has no set the statement is about (nor one near enough to stand in).
"differs" and "does not hold" are the material differences; "detectable only" is listed apart from them.

It holds verdicts and writes Markdown; it computes no physics and reads no records.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["AGREES", "DETECTABLE", "DIFFERS", "FAILS", "HOLDS", "MATERIAL_FRACTION", "NOT_COMPARED", "RULE", "SIGMAS",
           "Statement", "Statements", "number_verdict"]

SIGMAS = 2.0  # "beyond our error": more than this many standard errors
MATERIAL_FRACTION = 0.05  # a difference beyond our error but within this fraction of the paper's value is detectable only
AGREES, DETECTABLE, DIFFERS = "agrees", "detectable only", "**differs**"
HOLDS, FAILS, NOT_COMPARED = "holds", "**does not hold**", "not compared"
MATERIAL = (DIFFERS, FAILS)
RULE = (f"A number **agrees** when ours is within {SIGMAS:g} standard errors of the paper's; beyond that it is "
        f"**detectable only** when ours is within {100 * MATERIAL_FRACTION:.0f} % of the paper's value (or within the "
        "paper's own stated accuracy, such as E_fin's 1 % of E), and **differs** otherwise. A claim (an ordering, a "
        "count) **holds** or **does not hold** by the reading given with it. \"differs\" and \"does not hold\" are "
        "the material differences; \"detectable only\" ones are listed apart; \"not compared\": the campaign has no "
        "set the statement is about.")


def number_verdict(ours: float, se: float | None, paper: float | tuple[float, float],
                   accuracy: float | None = None, rounding: float = 0.0, sigmas: float = SIGMAS) -> str:
    """The verdict on our value `ours` ± `se` against the paper's value (a number, or a range (lo, hi) that
    counts as met anywhere inside): AGREES, DETECTABLE or DIFFERS (see the module docstring). `accuracy`: the
    paper's stated absolute accuracy of this value, if any; `rounding`: half the last digit the paper gives
    (ours within it of the paper's agrees); `se` None or 0: only the tolerances count."""
    lo, hi = paper if isinstance(paper, tuple) else (paper, paper)
    gap = max(lo - ours, ours - hi, 0.0)
    gap = max(gap - rounding, 0.0)
    edge = lo if ours < lo else hi
    if gap == 0.0 or (se is not None and math.isfinite(se) and gap <= sigmas * se):
        return AGREES
    if gap <= MATERIAL_FRACTION * abs(edge) or (accuracy is not None and gap <= accuracy):
        return DETECTABLE
    return DIFFERS


@dataclass
class Statement:
    """One verdict line: where in the paper, what it says, ours (with its error), the paper's, the verdict."""

    where: str
    claim: str
    ours: str
    paper: str
    verdict: str
    detail: str = ""


class Statements:
    """The verdict lines of one campaign, in the order they were judged; numbered from 1."""

    def __init__(self) -> None:
        self.lines: list[Statement] = []

    def add(self, where: str, claim: str, ours: str, paper: str, verdict: str, detail: str = "") -> str:
        """Record one line; `detail`: the sentence the lists of differences give for it. Returns the verdict."""
        self.lines.append(Statement(where, claim, ours, paper, verdict, detail))
        return verdict

    def claim(self, where: str, claim: str, ours: str, paper: str, holds: bool, detail: str = "") -> bool:
        self.add(where, claim, ours, paper, HOLDS if holds else FAILS, detail)
        return holds

    def not_compared(self, where: str, claim: str, paper: str, why: str) -> None:
        self.add(where, claim, why, paper, NOT_COMPARED, f"{where}, {claim}: {why}.")

    def of(self, *verdicts: str) -> list[Statement]:
        return [s for s in self.lines if s.verdict in verdicts]

    def material(self) -> list[Statement]:
        return self.of(*MATERIAL)

    def detectable(self) -> list[Statement]:
        return self.of(DETECTABLE)

    def uncompared(self) -> list[Statement]:
        return self.of(NOT_COMPARED)

    def as_data(self) -> list[dict]:
        return [{"number": k, **vars(s)} for k, s in enumerate(self.lines, start=1)]

    def markdown(self) -> str:
        """The verdict lines as a Markdown table: number, where, statement, ours ± error, paper, verdict."""
        rows = ["| # | where | the paper's statement | ours (± standard error) | paper | verdict |",
                "|---|---|---|---|---|---|"]
        rows += [f"| {k} | {s.where} | {s.claim} | {s.ours} | {s.paper} | {s.verdict} |"
                 for k, s in enumerate(self.lines, start=1)]
        return "\n".join(rows) + "\n"

    def line_of(self, statement: Statement) -> str:
        """A list item naming the statement by its number: its detail, else its table row in words."""
        number = self.lines.index(statement) + 1
        text = statement.detail or (f"{statement.where}, {statement.claim}: ours {statement.ours}, the paper "
                                    f"{statement.paper}.")
        return f"({number}) {text}"
