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


# ---------------------------------------------------------------------------
# campaigns that share runs, same-name sweeps, what export reads
# ---------------------------------------------------------------------------
def test_a_run_two_campaigns_share_gets_a_record_in_each_campaigns_folder(store, tmp_path):
    results = tmp_path / "results"
    extra = committed_run(store, seed=3)
    store.record_campaign("more", [*store.ids, extra], "name: more\n", tmp_path / "more.yaml")
    records.export_campaign(store, "synthetic", results)
    out = records.export_campaign(store, "more", results)
    assert sorted(out["written"]) == sorted([*store.ids, extra]) and out["kept"] == []
    loaded, _ = records.campaign_records(results, "more")
    assert sorted(r["run_id"] for r in loaded) == sorted([*store.ids, extra])
    assert {r["campaign"] for r in loaded} == {"more"}
    # a store that holds only the new run: the shared ones are copied from the other campaign's folder
    elsewhere = Store(tmp_path / "elsewhere")
    committed_run(elsewhere, seed=3)
    elsewhere.record_campaign("more", [*store.ids, extra], "name: more\n", tmp_path / "more.yaml")
    copied = tmp_path / "copied"
    records.export_campaign(store, "synthetic", copied)
    out = records.export_campaign(elsewhere, "more", copied)
    assert sorted(out["written"]) == sorted([*store.ids, extra]) and not out["skipped"]
    loaded, damaged = records.campaign_records(copied, "more")
    assert len(loaded) == 4 and not damaged and {r["campaign"] for r in loaded} == {"more"}
    original = records.read_record(records.record_path(copied, "synthetic", store.ids[0]))
    assert records.read_record(records.record_path(copied, "more", store.ids[0])) == {**original, "campaign": "more"}


def _other_numerics_store(tmp_path) -> Store:
    """Campaign 'synthetic' again, in another store, of the same runs at half the timestep."""
    from dustcampaign.testing import run_spec
    from dustcampaign.workflow.sweep import Numerics

    other = Store(tmp_path / "other")
    ids = [committed_run(other, spec=run_spec(seed=seed).model_copy(update={"numerics": Numerics(timestep=25e-12)}))
           for seed in range(3)]
    other.record_campaign("synthetic", ids, "name: synthetic\n", tmp_path / "other.yaml")
    other.ids = ids
    return other


def test_a_same_name_sweep_of_other_numerics_is_refused_by_export_the_report_and_the_figures(store, tmp_path):
    results = tmp_path / "results"
    records.export_campaign(store, "synthetic", results)
    manifest = (results / "synthetic" / "campaign.json").read_bytes()
    other = _other_numerics_store(tmp_path)
    result = campaign("export", other.root, "--to", results)
    assert result.exit_code == 2 and result.stderr.count("\n") == 1, result.output
    assert "another sweep's (numerics.timestep 5e-11" in result.stderr and "2.5e-11" in result.stderr
    assert sorted(records.Records(results).paths("synthetic")) == sorted(store.ids)
    assert (results / "synthetic" / "campaign.json").read_bytes() == manifest
    # a folder that mixes them already (copied together by hand): the report leaves the campaign out
    records.export_campaign(other, "synthetic", tmp_path / "part")
    for path in (tmp_path / "part" / "synthetic" / "runs").iterdir():
        path.rename(results / "synthetic" / "runs" / path.name)
    result = campaign("report", "--records", results, "--samples", 2)
    assert result.exit_code == 1, result.output
    assert "campaign synthetic: not reported" in result.stderr and "numerics.timestep: " in result.stderr
    report = (results / "REPORT.md").read_text()
    assert "Not reported: its run records are of more than one sweep" in report and "Table 1" not in report
    result = campaign("figures", "--records", results, "-o", tmp_path / "fig", "--samples", 2)
    assert result.exit_code == 1, result.output
    assert "campaign synthetic: left out, its run records are of more than one sweep" in result.stderr
    assert not (tmp_path / "fig" / "synthetic").exists()


def test_export_checks_the_run_file_even_when_its_summary_is_cached(store, tmp_path):
    """Bytes of the thermo changed in place, the file's time put back: only the full digest check finds it."""
    import h5py

    run_id = store.ids[0]
    run_summary(store, run_id)  # cached
    path = store.run_dir(run_id) / "run.h5"
    with h5py.File(path) as h5:
        offset = h5["thermo/Time"].id.get_offset()
    stat = path.stat()
    data = bytearray(path.read_bytes())
    data[offset + 8:offset + 24] = bytes(b ^ 0x5A for b in data[offset + 8:offset + 24])
    path.write_bytes(bytes(data))
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert store.state(run_id) == "done"  # the quick check trusts it
    results = tmp_path / "results"
    result = campaign("export", store.root, "--to", results)
    assert result.exit_code == 1, result.output
    assert f"no record of {run_id}" in result.stderr and "run.h5 differs from what was committed" in result.stderr
    assert not records.record_path(results, "synthetic", run_id).exists()
    assert records.campaign_records(results, "synthetic")[0] and not records.Records(results).is_done(run_id)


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


# ---------------------------------------------------------------------------
# records damaged in their shape, not their digest
# ---------------------------------------------------------------------------
def _sealed(record: dict) -> bytes:
    return gzip.compress(json.dumps(records._envelope(record)).encode())


def _bomb() -> bytes:
    """A gzip stream of a JSON string of 20 MB of spaces, a few kB compressed."""
    import zlib

    packer = zlib.compressobj(9, zlib.DEFLATED, 31)
    blob = packer.compress(b'{"format": "dustcampaign-run-record", "pad": "')
    blob += b"".join(packer.compress(b" " * (1 << 20)) for _ in range(20))
    return blob + packer.compress(b'"}') + packer.flush()


def _edited(key: str, value):
    def edit(record: dict) -> bytes:
        target = record
        *parents, last = key.split(".")
        for part in parents:
            target = target[part]
        if value is KeyError:
            del target[last]
        else:
            target[last] = value
        return _sealed(record)
    return edit


@pytest.mark.parametrize("damage, reason", [
    (lambda record: gzip.compress(b"[" * 100_000 + b"]" * 100_000), "nested too deep"),
    (lambda record: _bomb(), "more than 10000000 bytes once decompressed"),
    (_edited("summary", KeyError), "summary: Field required"),
    (_edited("summary", "oops"), "summary: Input should be a mapping"),
    (_edited("spec", None), "spec: Input should be a mapping"),
    (_edited("spec.n_grains", "thirty"), "spec.n_grains: Input should be a valid integer"),
    (_edited("series", None), "series: Input should be a mapping"),
    (_edited("series.X", [None]), "series: column X has 1 values"),
    (_edited("summary.final_Ns", "0.9"), "summary.final_Ns: Input should be a valid number"),
    (_edited("spec.material.youngs_modulus", "54e9"), "spec.material.youngs_modulus: Input should be a valid number"),
])
def test_a_record_of_a_valid_digest_but_not_a_runs_shape_is_damaged(store, tmp_path, damage, reason):
    results = tmp_path / "results"
    records.export_campaign(store, "synthetic", results)
    path = records.record_path(results, "synthetic", store.ids[0])
    path.write_bytes(damage(records.read_record(path)))
    with pytest.raises(records.DamagedRecord, match=reason):
        records.read_record(path)
    result = campaign("status", "--store", tmp_path / "none", "--records", results, "--json")
    assert result.exit_code == 0 and json.loads(result.stdout)["damaged"] == 1, result.output
    assert f"warning: record of {store.ids[0]}: {path}: damaged run record" in result.stderr
    result = campaign("table", "--records", results, "--json")
    assert result.exit_code == 0, result.output
    assert sorted(row["run_id"] for row in json.loads(result.stdout)) == sorted(store.ids[1:])
    result = campaign("export", store.root, "--to", results)
    assert result.exit_code == 0 and "synthetic: 1 records written, 2 kept" in result.stdout, result.output
    records.read_record(path)


def test_a_campaign_record_of_no_run_ids_is_damaged_and_never_followed_out_of_the_store(store, tmp_path):
    """A run id in campaign.json that is a path (../../<store>/runs/<id>) names no run: the manifest is damaged."""
    results = tmp_path / "results"
    records.export_campaign(store, "synthetic", results)
    (tmp_path / "empty" / "runs").mkdir(parents=True)
    escape = f"../../{store.root.name}/runs/{store.ids[0]}"  # from empty/runs/ to the store's run
    extra = committed_run(store, seed=7)
    for ids, shown in (([escape, extra], repr(escape)[:60]), ([1, 2, *store.ids], "1 is not a run id")):
        manifest = results / "synthetic" / "campaign.json"
        manifest.write_text(json.dumps({"name": "synthetic", "run_ids": ids, "sweep": ""}))
        result = campaign("status", "--store", tmp_path / "empty", "--records", results, "--json")
        assert result.exit_code == 0, result.output
        assert json.loads(result.stdout) == {"done": 3, "failed": 0, "pending": 0, "damaged": 0, "total": 3,
                                             "running": 0}
        assert f"warning: {manifest}: damaged campaign record (" in result.stderr and shown in result.stderr


def test_table_of_records_none_of_which_is_valid_says_so(store, tmp_path):
    results = tmp_path / "results"
    records.export_campaign(store, "synthetic", results)
    for run_id in store.ids:
        path = records.record_path(results, "synthetic", run_id)
        path.write_bytes(path.read_bytes()[:100])
    result = campaign("table", "--records", results)
    assert result.exit_code == 1, result.output
    assert result.stderr.splitlines()[-1] == (f"error: {results}: no valid run record here (3 damaged); "
                                              f"`campaign export STORE --to {results}` writes them")


def test_table_tells_campaigns_materials_and_impact_parameters_apart(store, tmp_path):
    """An ice run at b = 0.5 of another campaign and a silica head-on run read as different rows, on the
    console and in the CSV, from the store and from the records; --campaign keeps one campaign's."""
    from dustcampaign.model.materials import resolve_material
    from dustcampaign.testing import run_spec

    offset = run_spec(seed=0).model_copy(update={"material": resolve_material("ice").to_dict(),
                                                 "impact_parameter": 0.5, "sweep": "offset"})
    ice = committed_run(store, spec=offset)
    store.record_campaign("offset", [ice, store.ids[0]], "name: offset\n", tmp_path / "offset.yaml")
    results = tmp_path / "results"
    for name in ("synthetic", "offset"):
        records.export_campaign(store, name, results)
    for source in (("--store", store.root), ("--records", results)):
        out = campaign("table", *source, "-o", tmp_path / "t.csv")
        assert out.exit_code == 0, out.output
        header, *rows = out.stdout.splitlines()[:-1]
        assert header.split()[:6] == ["campaign", "material", "N", "b", "v", "A"]
        assert sorted(row.split()[:4] for row in rows) == [["offset", "ice", "20", "0.5"],
                                                           ["offset", "silica", "20", "0"]] + \
            [["synthetic", "silica", "20", "0"]] * 3
        table = pd.read_csv(tmp_path / "t.csv")
        assert table.columns[0] == "campaign"
        assert sorted(zip(table["campaign"], table["run_id"], strict=True)) == sorted(
            [("offset", ice), ("offset", store.ids[0])] + [("synthetic", run_id) for run_id in store.ids])
        only = json.loads(campaign("table", *source, "-o", tmp_path / "o.csv", "--campaign", "offset",
                                   "--json").stdout)
        assert sorted((row["campaign"], row["material"], row["impact_parameter"], row["run_id"]) for row in only) == [
            ("offset", "ice", 0.5, ice), ("offset", "silica", 0.0, store.ids[0])]
        wrong = campaign("table", *source, "--campaign", "nosuch")
        assert wrong.exit_code != 0
        assert "no campaign 'nosuch' here (there are: offset, synthetic)" in wrong.stderr
