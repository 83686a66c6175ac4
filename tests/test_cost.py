"""The cost model of `campaign run --dry-run` (cost.py): measured throughput and simulated time."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from dustcampaign.cli import main
from dustcampaign.store.store import Store
from dustcampaign.testing import committed_run
from dustcampaign.workflow import campaign as campaign_module
from dustcampaign.workflow import cost
from dustcampaign.workflow.cost import DEFAULT_THROUGHPUT, PROBE_FILE, estimate_cost

ENGINE = "liggghts-dust-test+liggghts-test"
SWEEP = """\
name: costs
store: store
axes:
  n_grains: [20]
  velocity: [10.0, 20.0]
  repeats: 3
numerics:
  timestep: 50.0e-12
  duration: 60.0e-6
  early_stop: {{enabled: {early}, settle_time: 2.0e-6}}
"""


def sweep_specs(tmp_path, early: bool = True, n_grains: int = 20):
    path = tmp_path / "costs.yaml"
    path.write_text(SWEEP.format(early=str(early).lower()).replace("[20]", f"[{n_grains}]"))
    return path, campaign_module.plan_campaign(path, need_engine=False).specs


def finish(store, spec, simulated_time, engine_time, seed=None, mpi_ranks=1, engine=ENGINE):
    """A finished run of `spec` (as another orientation `seed`, unless None) that simulated `simulated_time`
    in `engine_time`; returns its run id."""
    spec = spec if seed is None else spec.model_copy(update={"orientation_seed": seed})
    timing = {"engine_time": engine_time, "wall_time": engine_time + 1.0, "mpi_ranks": mpi_ranks, "host": "nodeA",
              "simulated_time": simulated_time,
              "particle_steps": 2 * spec.n_grains * simulated_time / spec.numerics.timestep}
    return committed_run(Store(store.root), spec=spec, versions={"engine": engine, "dustcampaign": "test"},
                         timing=timing, seed=spec.orientation_seed)


@pytest.fixture
def store(tmp_path):
    return Store(tmp_path / "store")


@pytest.fixture
def no_committed_records(monkeypatch):
    """The dry run learns from --records only, not from the records of the checkout."""
    monkeypatch.setattr(cost, "learning_dirs", lambda records_dir: [] if records_dir is None else [records_dir])


def dry_run(*args):
    return CliRunner().invoke(main, ["run", *map(str, args), "--dry-run"])


def test_throughput_measured_from_finished_runs(tmp_path, store):
    _, specs = sweep_specs(tmp_path, early=False)
    spec = specs[0]
    # 20 grains, 10 us of 50 ps steps: 8e6 particle-steps in 0.5 core-s; 20 us in 2 engine-s on 2 ranks (4 core-s)
    finish(store, spec, 10e-6, 0.5, seed=100)
    finish(store, spec, 20e-6, 2.0, seed=101, mpi_ranks=2)
    finish(store, spec, 20e-6, 99.0, seed=102, engine="an older engine")  # not this engine: left out
    kinetic = spec.model_copy(update={"numerics": spec.numerics.model_copy(update={"friction": "kinetic"})})
    finish(store, kinetic, 20e-6, 99.0, seed=103)  # other force settings: left out
    (size,) = estimate_cost(specs, store, ENGINE, probe=False)
    rate = (8e6 + 16e6) / (0.5 + 4.0)
    assert size.throughput.particle_steps_per_s == pytest.approx(rate, rel=1e-12)
    assert size.throughput.source == "measured from 2 finished runs of N = 20 (2 in the store, on nodeA)"
    # no early stop: each of the 6 runs lasts its 60 us, 2 * 20 * 1.2e6 particle-steps
    assert size.runs == 6 and size.simulated_time_s == 60e-6
    assert size.simulated_time_source == "the full duration (no early stop)"
    assert size.core_seconds == pytest.approx(6 * 2 * 20 * 1.2e6 / rate, rel=1e-12)


def test_simulated_time_from_the_nearest_set_with_the_same_stop_settings(tmp_path, store):
    _, specs = sweep_specs(tmp_path)
    slow, fast = specs[0], specs[-1]
    assert (slow.velocity, fast.velocity) == (10.0, 20.0)
    finish(store, slow, 10e-6, 1.0, seed=100)
    finish(store, slow, 14e-6, 1.0, seed=101)
    other_stop = slow.numerics.early_stop.model_copy(update={"settle_time": 1e-6})
    finish(store, slow.model_copy(update={"numerics": slow.numerics.model_copy(update={"early_stop": other_stop})}),
           50e-6, 1.0, seed=102)  # other stop settings: left out of the times (not of the throughput)
    ice = fast.model_copy(update={"material": {**fast.material, "name": "ice"}})
    finish(store, ice, 40e-6, 1.0, seed=103)  # of another material: nearer in v, but only if nothing else is
    (size,) = estimate_cost(specs, store, ENGINE, probe=False)
    rate = 2 * 20 * (10e-6 + 14e-6 + 50e-6 + 40e-6) / 50e-12 / 4.0
    assert size.throughput.particle_steps_per_s == pytest.approx(rate, rel=1e-12)
    # the 3 runs at 10 m/s take their set's mean, 12 us; those at 20 m/s the nearest set's, the same
    assert size.simulated_time_s == pytest.approx(12e-6, rel=1e-12)
    assert size.simulated_time_source == (
        "3 runs at the mean of its own (N, v, A) set's finished runs with these stop settings (2 runs a set, in the "
        "store); 3 runs at the mean of the nearest set with finished runs of these stop settings, none of its own "
        "(N = 20, v = 10 m/s, A = 1 (silica, phi = 0.28): 2 runs in the store)")
    assert size.core_seconds == pytest.approx(6 * 2 * 20 * 12e-6 / 50e-12 / rate, rel=1e-12)

    finish(store, fast, 30e-6, 1.0, seed=104)
    (size,) = estimate_cost(specs, store, ENGINE, probe=False)
    assert size.simulated_time_s == pytest.approx((3 * 12e-6 + 3 * 30e-6) / 6, rel=1e-12)
    assert size.simulated_time_source.startswith("the mean of its own (N, v, A) set's finished runs")
    # another size has none of its own: the nearest set in N, v and A, the one at 10 m/s (ln 2 away in N
    # and in v, but at 40 grains and 10 m/s, it is nearer to 20 grains at 10 m/s than to 20 m/s)
    _, bigger = sweep_specs(tmp_path, n_grains=40)
    (size,) = estimate_cost(bigger[:1], store, ENGINE, probe=False)
    assert size.simulated_time_s == pytest.approx(12e-6, rel=1e-12)
    assert "nearest set" in size.simulated_time_source and "N = 20, v = 10 m/s" in size.simulated_time_source
    # and the throughput of the nearest size measured
    assert size.throughput.source.startswith("measured from 5 finished runs of N = 20, the nearest size measured")
    # off centre, where only head-on runs finished: the nearest head-on set, said to be of another impact parameter
    (size,) = estimate_cost([fast.model_copy(update={"impact_parameter": 0.5})], store, ENGINE, probe=False)
    assert size.simulated_time_s == pytest.approx(30e-6, rel=1e-12)
    assert "(N = 20, v = 20 m/s, A = 1 (silica, phi = 0.28): 1 runs in the store, of another impact parameter)" in \
        size.simulated_time_source


def test_early_stop_without_finished_runs_assumes_the_full_duration(tmp_path, store):
    _, specs = sweep_specs(tmp_path)
    (size,) = estimate_cost(specs, store, None)  # engine not built: nothing can be probed
    assert size.simulated_time_s == 60e-6
    assert "assumed: early stop on, but no finished run with these stop settings" in size.simulated_time_source
    assert size.throughput.particle_steps_per_s == DEFAULT_THROUGHPUT
    assert size.throughput.source == "assumed (the engine is not built, so nothing measured it)"
    assert size.core_seconds == pytest.approx(6 * 2 * 20 * 1.2e6 / DEFAULT_THROUGHPUT, rel=1e-12)


def test_dry_run_prints_what_it_assumed(tmp_path, store, monkeypatch, no_committed_records):
    monkeypatch.setattr(campaign_module, "versions", lambda: {"dustcampaign": "test", "engine": ENGINE})
    path, specs = sweep_specs(tmp_path)
    finish(store, specs[0], 12e-6, 0.6, seed=100)  # 9.6e6 particle-steps in 0.6 s: 1.6e7 per s
    out = dry_run(path, "--json")
    assert out.exit_code == 0, out.output
    report = json.loads(out.stdout)
    assert report["runs"] == report["to_run"] == 6 and report["in_store"] == report["in_records"] == 0
    assert report["learned_from"] == {"the store": 1}
    size = report["sizes"]["20"]
    assert size["throughput_particle_steps_per_s"] == pytest.approx(1.6e7, rel=1e-12)
    assert size["simulated_time_s"] == pytest.approx(12e-6, rel=1e-12)
    assert report["total_core_hours"] == pytest.approx(6 * 0.6 / 3600, rel=1e-12)
    plain = dry_run(path)
    assert plain.exit_code == 0, plain.output
    text = plain.stdout
    assert plain.stderr.splitlines()[0] == "costs.yaml: 6 runs"
    assert f"6 runs: 0 done in {store.root}, 6 to run" in text
    assert "N = 20: 6 runs, 0.01 core-minutes each" in text
    assert "throughput 1.6e+07 particle-steps/s per core: measured from 1 finished runs of N = 20 (1 in the store" in text
    assert "simulated time 12 us per run (mean): 3 runs at the mean of its own (N, v, A) set's" in text
    assert "total: 0.06 core-minutes" in text  # 6 runs of 0.6 s: said in minutes, not "0.00 core-hours"
    two = dry_run(path, "--workers", "2").stdout
    assert f"at least {6 * 0.6 / 60 / 2:.2f} minutes of wall time with 2 local worker(s)" in two
    assert not (store.root / PROBE_FILE).exists()  # measured: nothing probed


def test_dry_run_learns_from_records_and_counts_the_recorded_runs_done(tmp_path, monkeypatch, no_committed_records):
    """The runs of --records count as done; the records of another engine give the throughput, and say so;
    the first line comes before the records are read; nothing is written into the sweep's folder."""
    from dustcampaign.store import records

    monkeypatch.setattr(campaign_module, "versions", lambda: {"dustcampaign": "test", "engine": ENGINE})
    path, specs = sweep_specs(tmp_path)
    old = Store(tmp_path / "old")
    ids = [finish(old, spec, 12e-6, 0.6) for spec in specs[:2]]  # two runs of the sweep, by this engine
    older = [finish(old, spec, 20e-6, 2.0, seed=100 + k, engine="engine-1") for k, spec in enumerate(specs)]
    old.record_campaign("costs", ids + older, path.read_text(), path)
    results = tmp_path / "results"
    records.export_campaign(old, "costs", results)
    folder = tmp_path.stat().st_mtime_ns, sorted(p.name for p in tmp_path.iterdir())
    empty = tmp_path / "empty"

    out = dry_run(path, "--store", empty, "--records", results)
    assert out.exit_code == 0, out.output
    assert out.stdout.splitlines()[0] == f"6 runs: 0 done in {empty}, 2 with a record in {results} (done), 4 to run"
    progress = out.stderr.splitlines()
    assert progress[0] == "costs.yaml: 6 runs" and progress[-1] == f"  reading 8 run records in {results / 'costs'} ..."
    assert f"finished runs to learn from: 8 in the records in {results / 'costs'} (those" in out.stdout
    # the throughput of this engine's own two runs (2 x 9.6e6 particle-steps in 1.2 s)
    assert "throughput 1.6e+07 particle-steps/s per core: measured from 2 finished runs of N = 20" in out.stdout
    report = json.loads(dry_run(path, "--store", empty, "--records", results, "--json").stdout)
    assert (report["in_records"], report["to_run"]) == (2, 4)
    # each set holds one run of this engine (12 us) and three of engine-1 (20 us)
    assert report["sizes"]["20"]["simulated_time_s"] == pytest.approx(18e-6, rel=1e-12)
    assert (folder[0], folder[1]) == (tmp_path.stat().st_mtime_ns, sorted(p.name for p in tmp_path.iterdir()))
    assert not empty.exists()

    # learned from the records of another engine only: used, and named
    monkeypatch.setattr(campaign_module, "versions", lambda: {"dustcampaign": "test", "engine": "engine-2"})
    text = dry_run(path, "--store", empty, "--records", results, "--no-probe").stdout
    assert "runs: 0 done in" in text and "0 with a record" in text  # other run ids: none of them done
    # all 8 runs: 2 * 20 grains for (2 * 12 + 6 * 20) us of 50 ps steps in 13.2 core-s
    rate = 2 * 20 * (2 * 12e-6 + 6 * 20e-6) / 50e-12 / (2 * 0.6 + 6 * 2.0)
    assert (f"throughput {rate:.3g} particle-steps/s per core: measured from 8 finished runs of N = 20 (8 in the "
            f"records in {results / 'costs'}, on nodeA) by the engine engine-1, {ENGINE}, not this one (the one built "
            "here is engine-2; a newer engine may be faster: --probe measures it)") in text


def test_record_parts_are_those_of_the_record(tmp_path, store):
    from dustcampaign.store import records

    _, specs = sweep_specs(tmp_path)
    run_id = finish(store, specs[0], 12e-6, 0.6)
    path = records.write_record(store, run_id, "costs", tmp_path / "results")
    record = records.read_record(path)
    import gzip

    parts = cost.record_parts(gzip.decompress(path.read_bytes()).decode())
    assert parts == {"spec": record["spec"], "timing": record["timing"], "versions": record["versions"]}
    (run,) = cost.recorded_runs(tmp_path / "results")
    assert (run.spec, run.timing, run.engine) == (record["spec"], record["timing"], ENGINE)
    path.write_bytes(path.read_bytes()[:200])  # unreadable: left out
    assert cost.recorded_runs(tmp_path / "results") == []


def test_probe_shows_its_progress_and_keeps_its_measurement_outside_the_store(tmp_path, store, monkeypatch):
    """A probe (here of a stand-in engine) writes nothing into the store or the sweep's folder: its
    measurement goes to the user's cache, and the next estimate reads it from there."""
    from types import SimpleNamespace

    from dustcampaign.assembly.aggregate import build_aggregate, save_aggregate

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(cost, "probe_aggregate", lambda store, spec, workdir, progress: save_aggregate(
        build_aggregate(spec.n_grains, spec.filling_factor, 0, spec.material_obj()), workdir / "a.h5"))
    monkeypatch.setattr(cost, "run_deck", lambda deck, workdir, timeout: SimpleNamespace(ok=True))
    _, specs = sweep_specs(tmp_path)
    lines = []
    (size,) = estimate_cost(specs, store, ENGINE, probe_seconds=1.0, progress=lines.append)
    assert lines[0] == "  probing the engine at N = 20 (about 1 s of engine time; --no-probe assumes a throughput instead):"
    assert lines[1] == "    running 200000 steps of 40 grains ..." and lines[2].startswith("    ")
    (kept,) = json.loads((tmp_path / "cache" / "dustcampaign" / PROBE_FILE).read_text())
    assert kept["engine"] == ENGINE and kept["steps"] == 200000
    assert size.throughput.particle_steps_per_s == kept["particle_steps_per_s"]
    assert not store.root.exists()
    (again,) = estimate_cost(specs, store, ENGINE, progress=lines.append)
    assert len(lines) == 3 and "(kept in " in again.throughput.source


@pytest.mark.engine
def test_probe_measures_the_engine_once_and_is_kept_in_the_users_cache(tmp_path, store, monkeypatch):
    from dustcampaign.engine.launch import engine_version

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    kept = tmp_path / "cache" / "dustcampaign" / PROBE_FILE
    path, specs = sweep_specs(tmp_path, n_grains=12)
    specs = [s.model_copy(update={"numerics": s.numerics.model_copy(update={"duration": 0.4e-6})}) for s in specs]
    engine = engine_version()
    lines = []
    (size,) = estimate_cost(specs, store, engine, probe_seconds=1.0, progress=lines.append)
    (probe,) = json.loads(kept.read_text())
    # 1 s at the assumed 8e6 particle-steps/s would be 333 334 steps of 24 grains: capped at one whole run
    assert probe["steps"] == 8000 and probe["engine"] == engine
    assert probe["particle_steps_per_s"] == pytest.approx(24 * 8000 / probe["engine_seconds"], rel=1e-12)
    assert size.throughput.particle_steps_per_s == probe["particle_steps_per_s"]
    assert "probe of N = 12" in size.throughput.source and f"now kept in {kept}" in size.throughput.source
    assert size.core_seconds == pytest.approx(6 * 24 * 8000 / probe["particle_steps_per_s"], rel=1e-12)
    assert "    building and relaxing an aggregate of 12 grains ..." in lines  # a relaxed aggregate, not in the store
    assert not store.root.exists()
    (again,) = estimate_cost(specs, store, engine)  # kept: not probed again
    assert len(json.loads(kept.read_text())) == 1
    assert again.core_seconds == size.core_seconds and f"(kept in {kept}" in again.throughput.source


def test_core_seconds_are_the_engines_cpu_time_where_it_was_recorded():
    from dustcampaign.workflow.cost import core_seconds_of

    # two ranks sharing cores with other work: 100 s of wall time each, 120 CPU seconds between them
    assert core_seconds_of({"engine_time": 100.0, "mpi_ranks": 2, "engine_cpu_time": 120.0}) == 120.0
    # a run from before CPU time was recorded: wall time times ranks
    assert core_seconds_of({"engine_time": 100.0, "mpi_ranks": 2}) == 200.0
