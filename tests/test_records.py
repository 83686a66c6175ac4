"""Run records (records.py): round trip, size bound, digest check, and the commands that read them."""

import gzip
import json
import os

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from dustcampaign.cli import main
from dustcampaign.report.results import records_table, table_and_skipped
from dustcampaign.store import records
from dustcampaign.store.store import Store
from dustcampaign.store.summaries import run_summary
from dustcampaign.testing import committed_run


@pytest.fixture
def store(tmp_path):
    """Campaign 'synthetic': three finished runs (N = 20, 10 m/s, seeds 0-2)."""
    store = Store(tmp_path / "store")
    ids = [committed_run(store, seed=seed) for seed in range(3)]
    store.record_campaign("synthetic", ids, "name: synthetic\n", tmp_path / "synthetic.yaml")
    store.ids = ids
    return store


def campaign(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def test_records_round_trip_within_their_precision_and_give_the_stores_table(store, tmp_path):
    out = records.export_campaign(store, "synthetic", tmp_path / "results")
    assert sorted(out["written"]) == sorted(store.ids) and not out["skipped"]
    assert json.loads((tmp_path / "results" / "synthetic" / "campaign.json").read_text())["run_ids"] == store.ids
    loaded = []
    for run_id in store.ids:
        path = records.record_path(tmp_path / "results", "synthetic", run_id)
        assert path.stat().st_size <= records.MAX_RECORD_BYTES
        record = records.read_record(path)
        loaded.append(record)
        summary = run_summary(store, run_id)
        # the summary is kept exactly, its series to 6 significant digits
        assert record["summary"] == {k: v for k, v in summary.items() if k not in ("series", "run")}
        for key, values in summary["series"].items():
            np.testing.assert_allclose(record["series"][key], values, rtol=5e-6, atol=0)
        with __import__("h5py").File(store.run_dir(run_id) / "run.h5") as h5:
            for name in ("Time", "w_fn", "e_kin"):
                if name in h5["thermo"]:
                    np.testing.assert_allclose(record["thermo"][name], h5["thermo"][name][()], rtol=5e-6)
        assert record["thermo_stride"] == 1
        assert record["versions"] == json.loads((store.run_dir(run_id) / "spec.json").read_text())["versions"]
    table, _ = table_and_skipped(store, store.ids)
    pd.testing.assert_frame_equal(records_table(loaded), table)


def test_a_long_run_keeps_every_kth_thermo_line_to_stay_under_the_bound(store):
    record = records.build_record(store, store.ids[0], "synthetic")
    rows = 6001  # the paper's 60 us at 10 ns
    rng = np.random.default_rng(1)
    names = ["Time", "e_kin", "e_pot", "e_rot", "e_spring", "e_total", "n_fragme", "w_fn", "w_fs", "w_tr", "w_ts",
             "w_tt"]
    record["thermo_full"] = {name: records._round(list(np.cumsum(rng.random(rows)) * 1e-14)) for name in names}
    data, blob = records._sized(record)
    assert len(blob) <= records.MAX_RECORD_BYTES
    stride = data["record"]["thermo_stride"]
    assert stride > 1 and stride & (stride - 1) == 0
    kept = data["record"]["thermo"]["w_fn"]
    assert kept[:2] == record["thermo"]["w_fn"][:2] and kept[-1] == record["thermo"]["w_fn"][-1]
    assert len(kept) == len(range(0, rows, stride)) + (1 if (rows - 1) % stride else 0)


def test_a_damaged_record_is_reported_not_trusted(store, tmp_path):
    results = tmp_path / "results"
    records.export_campaign(store, "synthetic", results)
    truncated, altered = (records.record_path(results, "synthetic", run_id) for run_id in store.ids[:2])
    truncated.write_bytes(truncated.read_bytes()[:200])
    data = json.loads(gzip.decompress(altered.read_bytes()))
    data["record"]["summary"]["final_Ns"] = 0.5  # an edit that does not update the digest
    altered.write_bytes(gzip.compress(json.dumps(data).encode()))
    with pytest.raises(records.DamagedRecord, match="unreadable"):
        records.read_record(truncated)
    with pytest.raises(records.DamagedRecord, match="does not match its SHA-256"):
        records.read_record(altered)
    # without the store: the damaged records are counted damaged, and left out of the table with a warning
    result = campaign("status", "--store", tmp_path / "none", "--records", results, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout) == {"done": 1, "failed": 0, "pending": 0, "damaged": 2, "total": 3,
                                         "running": 0}
    result = campaign("table", "--records", results, "--json")
    assert result.exit_code == 0, result.output
    assert [row["run_id"] for row in json.loads(result.stdout)] == [store.ids[2]]
    assert "left out 2 damaged run(s)" in result.stderr and "SHA-256" in result.stderr
    # export writes them again from the store, and keeps the valid one as it is
    before = os.stat(records.record_path(results, "synthetic", store.ids[2])).st_mtime_ns
    out = records.export_campaign(store, "synthetic", results)
    assert sorted(out["written"]) == sorted(store.ids[:2]) and out["kept"] == [store.ids[2]]
    assert os.stat(records.record_path(results, "synthetic", store.ids[2])).st_mtime_ns == before
    assert records.status(results)["done"] == 3


def test_export_command_and_figures_from_records_alone(store, tmp_path):
    results = tmp_path / "results"
    result = campaign("export", store.root, "--to", results)
    assert result.exit_code == 0, result.output
    assert "synthetic: 3 records written, 0 kept" in result.stdout
    from_store = campaign("table", "--store", store.root, "-o", tmp_path / "store.csv", "--json")
    from_records = campaign("table", "--records", results, "-o", tmp_path / "records.csv", "--json")
    assert from_records.exit_code == 0, from_records.output
    assert from_records.stdout == from_store.stdout
    assert (tmp_path / "records.csv").read_bytes() == (tmp_path / "store.csv").read_bytes()
    result = campaign("figures", "--records", results, "-o", tmp_path / "fig", "--samples", 2)
    assert result.exit_code == 0, result.output
    assert "synthetic: 3 runs" in result.stdout
    assert (tmp_path / "fig" / "synthetic" / "table1_energy_balance.csv").is_file()


def test_a_record_of_corrupt_bytes_or_of_another_run_is_damaged(store, tmp_path):
    results = tmp_path / "results"
    records.export_campaign(store, "synthetic", results)
    first, second = (records.record_path(results, "synthetic", run_id) for run_id in store.ids[:2])
    blob = bytearray(first.read_bytes())
    blob[len(blob) // 2] ^= 0xFF  # one flipped byte inside the compressed stream
    first.write_bytes(bytes(blob))
    with pytest.raises(records.DamagedRecord):
        records.read_record(first)
    second.rename(second.with_name("0123456789abcdef.json.gz"))
    with pytest.raises(records.DamagedRecord, match="not of its file name"):
        records.read_record(second.with_name("0123456789abcdef.json.gz"))


def test_a_summary_edited_in_its_cache_is_computed_again_and_the_user_told(store, tmp_path):
    from dustcampaign.errors import DustWarning
    from dustcampaign.store.summaries import SUMMARY_FILE

    run_id = store.ids[0]
    right = run_summary(store, run_id)["final_Ns"]
    cache = store.run_dir(run_id) / SUMMARY_FILE

    def edit():
        kept = json.loads(cache.read_text())
        kept["summary"]["final_Ns"] = 0.1234
        cache.write_text(json.dumps(kept))

    edit()
    with pytest.warns(DustWarning, match="summary.json: its summary does not match its SHA-256"):
        assert run_summary(store, run_id)["final_Ns"] == right != 0.1234
    edit()
    result = campaign("table", "--store", store.root, "--json")
    assert result.exit_code == 0, result.output
    assert [row["final_Ns"] for row in json.loads(result.stdout) if row["run_id"] == run_id] == [right]
    assert f"warning: {cache}: its summary does not match its SHA-256" in result.stderr
    edit()
    result = campaign("export", store.root, "--to", tmp_path / "results")
    assert result.exit_code == 0 and "does not match its SHA-256" in result.stderr, result.output
    assert records.read_record(records.record_path(tmp_path / "results", "synthetic", run_id))["summary"][
        "final_Ns"] == right
