"""Table 1 per set (table1.energy_balance_table) as Markdown a reader can take in at a glance.

The balance has 31 columns: the set, the model reading, and each energy with its standard error. As one
Markdown table that is a line no one reads, so it is written as two tables of at most 11 columns, each
value beside its standard error ("-26.51 ± 0.13"): the work of each channel, then the energies and the
closure. Columns that hold one value for every set (the material, the model reading, the time) are said
once above the tables instead of in every row.
"""

from __future__ import annotations

import math

import pandas as pd

from ..channels import WORK_CHANNELS
from .results import READING_COLUMNS

SET_COLUMNS = {"n_grains": "N", "velocity": "v [m/s]", "damping_ratio": "A / A_orig"}
_READING_NAMES = {"material": "material", "youngs_modulus_factor": "Young's modulus factor",
                  "friction_mode": "friction", "spring_reset": "spring reset", "time_us": "time [us]"}
WORK_COLUMNS = {f"W_{c.key}_pJ": f"W_{c.key}" for c in WORK_CHANNELS}  # Table 1's channel columns
ENERGY_COLUMNS = {"E_kin_pJ": "E_kin", "E_rot_pJ": "E_rot", "E_pot_pJ": "E_pot", "E_diss_pJ": "E_diss",
                  "E_fin_pJ": "E_fin"}


def _number(value: object, digits: int = 4) -> str:
    if isinstance(value, float) and not math.isfinite(value):
        return "–"
    return f"{value:.{digits}g}" if isinstance(value, float) else str(value)


def _with_error(row: pd.Series, column: str) -> str:
    error = row.get(f"{column}_se", float("nan"))
    if not isinstance(error, float) or not math.isfinite(error):
        return _number(row[column])
    return f"{_number(row[column])} ± {_number(error, 2)}"


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def balance_markdown(balance: pd.DataFrame) -> str:
    """The Markdown of table1_energy_balance.md: a title, what is common to every set, and the two tables
    (channels; energies and closure), one row per set and varying reading, values in pJ."""
    common = [c for c in (*READING_COLUMNS, "time_us") if c in balance and balance[c].nunique(dropna=False) == 1]
    varying = [c for c in (*READING_COLUMNS, "time_us") if c in balance and c not in common]
    keys = [*SET_COLUMNS, *varying, "runs"]
    key_head = [SET_COLUMNS.get(c, _READING_NAMES.get(c, c)) for c in keys]
    said = "; ".join(f"{_READING_NAMES[c]} {_number(balance[c].iloc[0])}" for c in common) if len(balance) else ""
    key_cells = [[str(int(row[c])) if c in ("n_grains", "runs") else _number(row[c]) for c in keys]
                 for _, row in balance.iterrows()]
    channels = _table([*key_head, "E", *WORK_COLUMNS.values()],
                      [[*cells, _number(row["collision_energy_pJ"]), *(_with_error(row, c) for c in WORK_COLUMNS)]
                       for cells, (_, row) in zip(key_cells, balance.iterrows(), strict=True)])
    energies = _table([*key_head, *ENERGY_COLUMNS.values(), "closure"],
                      [[*cells, *(_with_error(row, c) for c in ENERGY_COLUMNS), _number(row["closure_error"], 3)]
                       for cells, (_, row) in zip(key_cells, balance.iterrows(), strict=True)])
    return "\n".join([
        "# Table 1: energy balance per set, mean over orientations ± its standard error [pJ]", "",
        (f"Every set: {said}. " if said else "")
        + "E is the collision energy (Eq. 13); W the work of each channel (negative: dissipated); closure the "
        "relative error of the energy balance. The same numbers at full precision: table1_energy_balance.csv.", "",
        "## Work of each channel", "", channels,
        "## Energies", "", energies,
    ])
