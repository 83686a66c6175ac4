"""`figures.campaign_figures` on a synthetic campaign table: every file written, the fit it reports
equal to scaling.fit_scaling on the same table, and Table 1 the per-set means."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from dustcampaign.report.figures import campaign_figures, set_mean_series
from dustcampaign.report.paper_values import PAPER_TABLE1
from dustcampaign.report.results import TABLE1_COLUMNS, TABLE_COLUMNS
from dustcampaign.report.scaling import fit_scaling
from dustcampaign.report.table1 import energy_balance_table, paper_table1_comparison
from test_scaling import synthetic_table


def full_table(seed: int = 0) -> pd.DataFrame:
    """The synthetic N_s table of test_scaling with every campaign-table column filled in."""
    table = synthetic_table(2 / 3, 0.8, repeats=3, seed=seed)
    rng = np.random.default_rng(seed)
    table["final_X"] = 0.5 - table["final_Ns"]
    table["collision_energy_J"] = 3.4e-15 * table["n_grains"] * table["velocity"] ** 2
    for column in TABLE1_COLUMNS:
        table[column] = -rng.random(len(table)) * 1e-12
    table["closure_error"] = rng.normal(size=len(table)) * 1e-4
    table["table1_time_s"] = 2e-6
    for column in TABLE_COLUMNS:
        if column not in table:
            table[column] = 0
    return table[TABLE_COLUMNS]


def test_every_file_and_the_reported_fit(tmp_path):
    table = full_table()
    table["run_id"] = [f"r{i}" for i in range(len(table))]
    t = np.linspace(0, 4e-6, 9)
    series = {r: {"time": t.tolist(), "Ns": (ns * t / t[-1]).tolist(), "E_kin": (e * np.exp(-t / 1e-6)).tolist()}
              for r, ns, e in zip(table["run_id"], table["final_Ns"], table["collision_energy_J"], strict=True)}
    files = campaign_figures(table, tmp_path / "c", "synthetic", samples=10, series=series)
    for key in ("table", "table1_csv", "table1_md", "fig6", "fig7", "fig8", "fig9", "fig11", "quality", "fit_json",
                "fit_md"):
        assert files[key].is_file() and files[key].stat().st_size > 300, key
    assert files["fig6"].read_bytes()[:4] == b"\x89PNG"
    reported = json.loads(files["fit_json"].read_text())
    expected = fit_scaling(table, samples=10)
    for key in ("alpha", "beta", "beta_at_paper_alpha"):
        assert reported[key]["value"] == pytest.approx(expected[key].value, rel=1e-12)
        assert reported[key]["stderr"] == pytest.approx(expected[key].stderr, rel=1e-12)
    assert reported["alpha"]["value"] == pytest.approx(2 / 3, abs=0.03)
    assert reported["runs"] == len(table)
    assert "alpha:" in files["fit_md"].read_text()


def test_table1_is_the_per_set_mean_in_picojoules():
    table = full_table(seed=1)
    balance = energy_balance_table(table)
    assert len(balance) == table.groupby(["n_grains", "velocity", "damping_ratio"]).ngroups
    one = balance.iloc[7]
    runs = table[(table.n_grains == one.n_grains) & (table.velocity == one.velocity)
                 & (table.damping_ratio == one.damping_ratio)]
    assert one["runs"] == len(runs) == 3
    assert one["W_f_s_pJ"] == pytest.approx(runs["W_f_s_J"].mean() * 1e12, rel=1e-12)
    assert one["closure_error"] == pytest.approx(runs["closure_error"].mean(), rel=1e-12)
    assert one["time_us"] == pytest.approx(2.0)
    assert one["W_f_s_pJ_se"] == pytest.approx(runs["W_f_s_J"].std(ddof=1) / np.sqrt(3) * 1e12, rel=1e-12)


def test_table1_keeps_model_readings_apart():
    table = full_table(seed=2)
    other = table.copy()
    other["spring_reset"] = "total"
    other["W_f_n_J"] = other["W_f_n_J"] * 2
    balance = energy_balance_table(pd.concat([table, other], ignore_index=True))
    assert len(balance) == 2 * table.groupby(["n_grains", "velocity", "damping_ratio"]).ngroups
    first = balance[(balance.spring_reset == "total")].iloc[0]
    second = balance[(balance.spring_reset != "total")].iloc[0]
    assert first["W_f_n_pJ"] == pytest.approx(2 * second["W_f_n_pJ"], rel=1e-12)


def test_an_empty_campaign_is_a_clear_error(tmp_path):
    from dustcampaign.errors import DustError

    with pytest.raises(DustError, match="no finished runs"):
        campaign_figures(pd.DataFrame(columns=TABLE_COLUMNS), tmp_path, "empty")


def test_set_mean_series_holds_an_early_stopped_runs_last_value():
    runs = pd.DataFrame({"run_id": ["a", "b"]})
    series = {"a": {"time": [0.0, 1.0, 2.0, 3.0], "E_kin": [4.0, 2.0, 1.0, 1.0]},
              "b": {"time": [0.0, 1.0], "E_kin": [4.0, 3.0]}}  # b stopped early at t = 1
    t, mean = set_mean_series(runs, series, "E_kin", np.array([4.0, 2.0]))
    assert t.tolist() == [0.0, 1.0, 2.0, 3.0]
    assert mean.tolist() == pytest.approx([(1.0 + 2.0) / 2, (0.5 + 1.5) / 2, (0.25 + 1.5) / 2, (0.25 + 1.5) / 2])


def test_table1_against_the_paper_only_for_the_papers_set():
    balance = pd.DataFrame({"n_grains": [1250, 1250, 600], "velocity": [20.0, 10.0, 20.0],
                            "damping_ratio": [1.0, 1.0, 1.0], "runs": [10, 10, 10],
                            **{q: [2 * v, 1.0, 1.0] for q, v in PAPER_TABLE1[1.0].items()}})
    versus = paper_table1_comparison(balance)
    assert len(versus) == len(PAPER_TABLE1[1.0])  # only (1250, 20 m/s, A_orig); no A = 0.5 set
    assert np.allclose(versus["ours_over_paper"], 2.0)
    row = versus[versus.quantity == "E_diss_pJ"].iloc[0]
    assert row["paper_pJ"] == 378.99 and row["ours_pJ"] == pytest.approx(757.98)
    assert paper_table1_comparison(balance.iloc[1:]).empty
