"""table1_energy_balance.md: two tables of at most 11 columns, each value with its standard error, the
columns every set shares said once; the numbers are those of the balance (a hand-made two-set balance)."""

from __future__ import annotations

import pandas as pd

from dustcampaign.report.balance_markdown import balance_markdown


def _balance() -> pd.DataFrame:
    rows = []
    for n, a, w in ((200, 0.5, -26.51), (400, 1.0, -30.0)):
        row = {"n_grains": n, "velocity": 10.0, "damping_ratio": a, "material": "silica", "youngs_modulus_factor": 0.5,
               "friction_mode": "static", "spring_reset": "elastic", "runs": 10, "time_us": 2.0,
               "collision_energy_pJ": 114.9, "closure_error": -2.166e-4}
        for q in ("W_f_n", "W_f_s", "W_t_r", "W_t_s", "W_t_t", "E_kin", "E_rot", "E_pot", "E_diss", "E_fin"):
            row[f"{q}_pJ"], row[f"{q}_pJ_se"] = 1.0, 0.5
        row["W_f_n_pJ"], row["W_f_n_pJ_se"] = w, 0.1342
        rows.append(row)
    return pd.DataFrame(rows)


def test_two_narrow_tables_with_errors_beside_their_values():
    text = balance_markdown(_balance())
    tables = [[line for line in block.splitlines() if line.startswith("|")] for block in text.split("## ")[1:]]
    assert len(tables) == 2
    widths = [line.count("|") - 1 for table in tables for line in table]
    assert max(widths) <= 11
    channels, energies = tables
    assert channels[0] == "| N | v [m/s] | A / A_orig | runs | E | W_f_n | W_f_s | W_t_r | W_t_s | W_t_t |"
    assert channels[2] == "| 200 | 10 | 0.5 | 10 | 114.9 | -26.51 ± 0.13 | 1 ± 0.5 | 1 ± 0.5 | 1 ± 0.5 | 1 ± 0.5 |"
    assert energies[3].startswith("| 400 | 10 | 1 | 10 | 1 ± 0.5 |") and energies[3].endswith("| -0.000217 |")
    assert "Every set: material silica; Young's modulus factor 0.5; friction static; spring reset elastic; " \
           "time [us] 2." in text


def test_a_reading_that_varies_is_a_column():
    balance = _balance()
    balance.loc[1, "friction_mode"] = "kinetic"
    channels = balance_markdown(balance).split("## ")[1].splitlines()
    assert "| N | v [m/s] | A / A_orig | friction | runs |" in channels[2] and "| kinetic |" in channels[5]
