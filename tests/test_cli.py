"""The command line on a store of synthetic finished runs: damaged runs are reported by `status`,
left out of `table` and `figures` with a warning that names them, and refused by `analyze`; a damaged
campaign record is a warning, and the other campaigns are still read; `table --json` holds the
CSV's numbers; every failure is one line on stderr with exit code 2 (the traceback only with --debug)."""

from __future__ import annotations

import csv
import json
import math

import pytest
from click.testing import CliRunner

from dustcampaign.cli import main
from dustcampaign.store.store import Store
from dustcampaign.testing import committed_run


@pytest.fixture
def store(tmp_path):
    """Three finished runs of campaign 'synthetic' (N = 20, 10 m/s, seeds 0-2); the second truncated."""
    store = Store(tmp_path / "store")
    ids = [committed_run(store, seed=seed) for seed in range(3)]
    store.record_campaign("synthetic", ids, "name: synthetic\n", tmp_path / "synthetic.yaml")
    run_h5 = store.run_dir(ids[1]) / "run.h5"
    run_h5.write_bytes(run_h5.read_bytes()[:4096])
    store.ids = ids
    return store


def campaign(*args):
    result = CliRunner().invoke(main, [str(a) for a in args])
    return result


def one_line_error(result, text):
    """Exit code 2, and the error is the last line on stderr (after any warnings), the only one."""
    assert result.exit_code == 2, result.output
    lines = result.stderr.splitlines()
    assert lines[-1].startswith("error: ") and all(line.startswith("warning: ") for line in lines[:-1]), lines
    assert text in lines[-1]
    assert "Traceback" not in result.output


def test_status_reports_the_damaged_run(store):
    status = json.loads(campaign("status", "--store", store.root, "--json").stdout)
    assert status == {"done": 2, "failed": 0, "pending": 0, "damaged": 1, "total": 3, "running": 0}
    text = campaign("status", "--store", store.root).stdout
    assert "2 done, 0 failed, 0 pending, 1 damaged of 3" in text
    assert f"damaged {store.ids[1]}: run.h5 has 4096 bytes" in text


def test_table_leaves_out_the_damaged_run_and_names_it(store, tmp_path):
    result = campaign("table", "--store", store.root, "-o", tmp_path / "t.csv")
    assert result.exit_code == 0, result.output
    assert f"left out 1 damaged run(s), which `campaign run SWEEP` runs again: {store.ids[1]} (run.h5" in result.stderr
    assert "2 runs; written to" in result.stdout
    with open(tmp_path / "t.csv") as fh:
        assert sorted(row["run_id"] for row in csv.DictReader(fh)) == sorted([store.ids[0], store.ids[2]])


def test_table_json_holds_the_csvs_numbers_at_full_precision(store, tmp_path):
    result = campaign("table", "--store", store.root, "-o", tmp_path / "t.csv", "--json")
    rows = json.loads(result.stdout)
    with open(tmp_path / "t.csv") as fh:
        csv_rows = list(csv.DictReader(fh))
    assert [row["run_id"] for row in rows] == [row["run_id"] for row in csv_rows]
    compared = 0
    for row, csv_row in zip(rows, csv_rows, strict=True):
        for column, value in row.items():
            if isinstance(value, float):
                assert value == float(csv_row[column]), column  # the same double, not one rounded
                compared += 1
    assert compared >= 2 * 20
    # the values that 10 decimal places turned into 0.0, 1e-10 or -2e-10
    assert rows[0]["timestep"] == 5e-11
    assert rows[0]["separation_energy_J"] > 0 and math.isclose(
        rows[0]["collision_energy_J"] / rows[0]["separation_energy_J"], rows[0]["E_over_Esep"], rel_tol=1e-15)
    assert 0 < abs(rows[0]["W_f_n_J"]) < 1e-10


def test_figures_leave_out_the_damaged_run_and_write_the_rest(store, tmp_path):
    result = campaign("figures", "--store", store.root, "-o", tmp_path / "fig", "--samples", 2)
    assert result.exit_code == 0, result.output
    assert "campaign synthetic: left out 1 damaged run(s)" in result.stderr and store.ids[1] in result.stderr
    assert "synthetic: 2 runs" in result.stdout
    out = tmp_path / "fig" / "synthetic"
    assert {"campaign.csv", "fig6_vs_E_over_Esep.png", "table1_energy_balance.csv"} <= {p.name for p in out.iterdir()}


def test_a_damaged_campaign_record_is_a_warning_and_the_others_still_count(store, tmp_path):
    other = committed_run(store, seed=7)
    store.record_campaign("other", [other], "name: other\n", tmp_path / "other.yaml")
    (store.campaigns_dir / "synthetic.json").write_text("garbage")
    result = campaign("status", "--store", store.root, "--json")
    assert result.exit_code == 0
    assert json.loads(result.stdout)["total"] == 1
    assert "synthetic.json: damaged campaign record" in result.stderr
    result = campaign("figures", "--store", store.root, "-o", tmp_path / "fig", "--samples", 2)
    assert result.exit_code == 0, result.output
    assert "campaign synthetic skipped" in result.stderr and "other: 1 runs" in result.stdout


def test_analyze_refuses_a_damaged_run(store):
    one_line_error(campaign("analyze", store.run_dir(store.ids[1])), "damaged run (run.h5 has 4096 bytes")


def test_an_os_error_is_one_line(store, tmp_path):
    (tmp_path / "file").write_text("")
    one_line_error(campaign("table", "--store", store.root, "-o", tmp_path / "file" / "t.csv"), "file: File exists")


def test_an_unexpected_error_is_one_line_and_debug_shows_the_traceback(store, monkeypatch):
    def broken(self, run_ids=None):
        raise RuntimeError("something nobody foresaw")

    monkeypatch.setattr(Store, "status", broken)
    one_line_error(campaign("status", "--store", store.root),
                   "unexpected RuntimeError: something nobody foresaw (`campaign --debug ...` shows where)")
    result = campaign("--debug", "status", "--store", store.root)
    assert result.exit_code == 2
    assert "Traceback" in result.stderr and "in broken" in result.stderr
    assert result.stderr.rstrip().splitlines()[-1].startswith("error: unexpected RuntimeError")


def test_aggregate_build_refuses_a_billion_grains(tmp_path):
    result = campaign("aggregate", "build", "--n", 1_000_000_000, "--no-relax", "-o", tmp_path / "a.h5")
    assert result.exit_code == 2 and "1000000000 is not in the range x<=500000" in result.stderr
    assert not (tmp_path / "a.h5").exists()


def test_a_reader_that_goes_away_ends_the_command_quietly():
    """`campaign materials | head -0`: no "Broken pipe" error; the exit code of a process killed by SIGPIPE."""
    import os
    import signal
    import subprocess
    import sys

    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader has gone before the first line is written
    try:
        proc = subprocess.run([sys.executable, "-m", "dustcampaign.cli", "materials"], stdout=write_end,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(write_end)
    assert (proc.returncode, proc.stderr) == (128 + signal.SIGPIPE, "")


def test_durations_below_an_hour_are_in_minutes():
    from dustcampaign.cli import hours_text

    assert hours_text(0.355 / 60 / 2) == "0.18 minutes"  # one run of 0.355 core-minutes on 2 cores
    assert hours_text(0.5, "core-") == "30 core-minutes"
    assert hours_text(2.27) == "2.27 hours"


def test_counts_stay_integers_when_a_run_has_none():
    """A row without N1 (pandas would make every N1 a float: 1474.0) keeps the others whole numbers."""
    from dustcampaign.report.results import TABLE_COLUMNS, table_of, table_records

    rows = [dict.fromkeys(TABLE_COLUMNS, 0.1) | {"campaign": "c", "n_grains": 200, "orientation_seed": s,
                                                 "N1": n1, "N2": 3, "n_fragments": 7, "timestep": 1e-10}
            for s, n1 in ((0, 1474), (1, None))]
    table = table_of(rows)
    assert table["n_grains"].dtype == "int64" and str(table["N1"].dtype) == "Int64"
    assert table[["n_grains", "N1"]].to_string(index=False).split() == ["n_grains", "N1", "200", "1474", "200", "<NA>"]
    assert [r["N1"] for r in table_records(table)] == [1474, None]


def test_engine_info_exits_1_without_a_usable_engine(tmp_path, monkeypatch):
    """`campaign engine info` says where it looked; with no engine there it exits 1, so a script can test for one."""
    monkeypatch.setenv("DUSTCAMPAIGN_ENGINE", str(tmp_path / "empty"))
    (tmp_path / "empty").mkdir()
    result = campaign("engine", "info")
    assert result.exit_code == 1, result.output
    assert f"engine directory: {tmp_path / 'empty'}" in result.output and "engine: not usable" in result.output
