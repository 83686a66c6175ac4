"""Frame excerpts (store/frames.py): the figure run's frames kept beside the records, equal to its run.h5's
to float32 precision, and Figs. 2-5 of the report drawn from them as from the full run."""

import json

import numpy as np
import pytest

from dustcampaign.io.runfile import RunFile, check_layout
from dustcampaign.report.figures import campaign_figures
from dustcampaign.report.plots import density_figure
from dustcampaign.report.results import records_table
from dustcampaign.store import frames, records
from dustcampaign.store.store import Store
from dustcampaign.testing import committed_run


@pytest.fixture
def store(tmp_path, monkeypatch):
    """Campaign 'synthetic': three finished runs (N = 20, 10 m/s, seeds 2, 0, 1), N = 20 made the figure set."""
    monkeypatch.setattr(frames, "FIGURE_SETS", ({"n_grains": 20, "velocity": 10.0, "damping_ratio": 1.0},))
    store = Store(tmp_path / "store")
    ids = [committed_run(store, seed=seed) for seed in (2, 0, 1)]
    store.record_campaign("synthetic", ids, "name: synthetic\n", tmp_path / "synthetic.yaml")
    store.ids = ids
    return store


def test_the_figure_run_is_the_papers_set_then_table1s_at_the_highest_damping_and_lowest_seed():
    def spec(n, v, a, seed):
        return {"n_grains": n, "velocity": v, "damping_ratio": a, "orientation_seed": seed}

    runs = {"t1": spec(1250, 20.0, 0.5, 0), "t1-orig": spec(1250, 20.0, 1.0, 4), "other": spec(2500, 10.0, 1.0, 0)}
    assert frames.figure_run(runs) == "t1-orig"
    assert frames.figure_run({k: v for k, v in runs.items() if k != "t1-orig"}) == "t1"
    runs.update({"fig2-s3": spec(3750, 10.0, 1.0, 3), "fig2-s1": spec(3750, 10.0, 1.0, 1),
                 "fig2-half": spec(3750, 10.0, 0.5, 0)})
    assert frames.figure_run(runs) == "fig2-s1"
    assert frames.figure_run({"other": runs["other"]}) is None


def test_export_keeps_the_figure_runs_frames_at_the_papers_times_to_float32_precision(store, tmp_path):
    results = tmp_path / "results"
    out = records.export_campaign(store, "synthetic", results)
    figure_id = store.ids[1]  # orientation seed 0
    assert out["frames"] == results / "synthetic" / "frames" / f"{figure_id}.h5"
    check_layout(out["frames"])
    with RunFile(out["frames"]) as excerpt, RunFile(store.run_dir(figure_id) / "run.h5") as full:
        t = full.times - full.times[0]
        # the frames nearest 0, 1 and 2 us (the run's 11 frames span 2 us) and the last one
        wanted = sorted({int(np.argmin(np.abs(t - w))) for w in frames.EXCERPT_TIMES if w <= t[-1]} | {len(t) - 1})
        assert wanted == [0, 5, 10]
        np.testing.assert_array_equal(excerpt.times, full.times[wanted])
        assert excerpt.spec == full.spec and excerpt.extra_names == [] and excerpt.thermo() == {}
        np.testing.assert_array_equal(excerpt.atoms("home"), full.atoms("home"))
        for k, index in enumerate(wanted):
            a, b = excerpt.frame(k), full.frame(index)
            np.testing.assert_array_equal(a.ids, b.ids)
            for name in ("positions", "velocities", "omegas"):
                mine, theirs = getattr(a, name), getattr(b, name)
                scale = np.nanmax(np.abs(theirs))
                assert np.nanmax(np.abs(mine - theirs)) <= 1e-7 * scale
    # exported again: kept as it is; an excerpt of another run is removed
    mtime = out["frames"].stat().st_mtime_ns
    stale = out["frames"].with_name(f"{store.ids[0]}.h5")
    stale.write_bytes(out["frames"].read_bytes())
    again = records.export_campaign(store, "synthetic", results)
    assert again["frames"] == out["frames"] and out["frames"].stat().st_mtime_ns == mtime
    assert sorted(p.name for p in out["frames"].parent.iterdir()) == [out["frames"].name]
    assert frames.campaign_excerpt(results, "synthetic") == ((figure_id, out["frames"]), [])


def test_figs_2_to_5_from_the_excerpt_match_those_of_the_full_run(store, tmp_path):
    results = tmp_path / "results"
    excerpt = records.export_campaign(store, "synthetic", results)["frames"]
    loaded, _ = records.campaign_records(results, "synthetic")
    table = records_table(loaded)
    files = campaign_figures(table, tmp_path / "figs", "synthetic", samples=2, run_dirs={excerpt.stem: excerpt})
    assert {"fig2", "fig3_5", "fig3_5_json"} <= set(files)
    facts = json.loads(files["fig3_5_json"].read_text())
    assert facts["run_id"] == excerpt.stem
    assert facts["times_s"] == pytest.approx([0.0, 1e-6, 2e-6], abs=1e-12)  # the paper's 0-3 and 10 us within 2 us
    _, full = density_figure(store.run_dir(excerpt.stem), tmp_path / "full.png", facts["times_s"])
    for key in ("peak_grain_density_um3", "peak_contact_density_um3", "E_rel_J"):
        np.testing.assert_allclose(facts[key], full[key], rtol=1e-5, atol=1e-30)
    assert facts["peak_contact_density_um3"][-1] > 0 and facts["E_rel_J"][1] > 0


def _corrupt_chunk(path, dataset: str = "frames/positions") -> None:
    import h5py

    with h5py.File(path) as h5:
        ds = h5[dataset]
        info = ds.id.get_chunk_info(ds.id.get_num_chunks() // 2)
    data = bytearray(path.read_bytes())
    middle = info.byte_offset + info.size // 2
    data[middle:middle + 16] = bytes(b ^ 0xFF for b in data[middle:middle + 16])
    path.write_bytes(bytes(data))


def test_a_damaged_or_truncated_excerpt_is_named_left_out_of_the_report_and_written_again(store, tmp_path):
    from click.testing import CliRunner

    from dustcampaign.cli import main

    results = tmp_path / "results"
    excerpt = records.export_campaign(store, "synthetic", results)["frames"]
    assert frames.excerpt_problem(excerpt) is None
    good = excerpt.read_bytes()
    _corrupt_chunk(excerpt)
    check_layout(excerpt)  # its layout is intact: only reading its frames tells
    for damaged, reason in ((excerpt.read_bytes(), "damaged frame excerpt, unreadable"),
                            (good[:len(good) // 2], "truncated file")):
        excerpt.write_bytes(damaged)
        problem = frames.excerpt_problem(excerpt)
        assert str(excerpt) in problem and reason in problem
        assert frames.campaign_excerpt(results, "synthetic") == (None, [problem])
        result = CliRunner().invoke(main, ["report", "--records", str(results), "--samples", "2"])
        assert result.exit_code == 1, result.output
        assert f"warning: {problem}; Figs. 2-5 of campaign synthetic left out" in result.stderr
        report = (results / "REPORT.md").read_text()
        assert f"this campaign's frame excerpt is damaged ({problem})" in report
    assert records.export_campaign(store, "synthetic", results)["frames"] == excerpt
    assert frames.excerpt_problem(excerpt) is None


def test_an_excerpt_whose_frames_differ_from_its_digest_is_damaged(store, tmp_path):
    """frames/time is not compressed: a changed value reads back without error, and only the digest tells."""
    import h5py

    excerpt = records.export_campaign(store, "synthetic", tmp_path / "results")["frames"]
    with h5py.File(excerpt, "r+") as h5:
        h5["frames/time"][1] = 123.0
    assert frames.excerpt_problem(excerpt) == f"{excerpt}: damaged frame excerpt (its frames do not match its SHA-256)"
