"""The cost model of `campaign run --dry-run` (cost.py): measured throughput and simulated time."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from dustcampaign.cli import main
from dustcampaign.store.store import Store
from dustcampaign.testing import committed_run
from dustcampaign.workflow import campaign as campaign_module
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


def finish(store, spec, simulated_time, engine_time, seed, mpi_ranks=1, engine=ENGINE):
    """A finished run of `spec` (as another orientation) that simulated `simulated_time` in `engine_time`."""
    spec = spec.model_copy(update={"orientation_seed": seed})
    timing = {"engine_time": engine_time, "wall_time": engine_time + 1.0, "mpi_ranks": mpi_ranks, "host": "nodeA",
              "simulated_time": simulated_time,
              "particle_steps": 2 * spec.n_grains * simulated_time / spec.numerics.timestep}
    committed_run(Store(store.root), spec=spec, versions={"engine": engine, "dustcampaign": "test"}, timing=timing,
                  seed=seed)


@pytest.fixture
def store(tmp_path):
    return Store(tmp_path / "store")


def test_throughput_measured_from_finished_runs(tmp_path, store):
    _, specs = sweep_specs(tmp_path, early=False)
    spec = specs[0]
    # 20 grains, 10 us of 50 ps steps: 8e6 particle-steps in 0.5 core-s; 20 us in 2 engine-s on 2 ranks (4 core-s)
    finish(store, spec, 10e-6, 0.5, seed=100)
    finish(store, spec, 20e-6, 2.0, seed=101, mpi_ranks=2)
    finish(store, spec, 20e-6, 99.0, seed=102, engine="an older engine")  # not this engine: left out
    kinetic = spec.model_copy(update={"numerics": spec.numerics.model_copy(update={"friction_mode": "kinetic"})})
    finish(store, kinetic, 20e-6, 99.0, seed=103)  # other force settings: left out
    (size,) = estimate_cost(specs, store, ENGINE, probe=False)
    rate = (8e6 + 16e6) / (0.5 + 4.0)
    assert size.throughput.particle_steps_per_s == pytest.approx(rate, rel=1e-12)
    assert size.throughput.source == "measured from 2 finished runs of N = 20 in the store on nodeA"
    # no early stop: each of the 6 runs lasts its 60 us, 2 * 20 * 1.2e6 particle-steps
    assert size.runs == 6 and size.simulated_time_s == 60e-6
    assert size.simulated_time_source == "the full duration (no early stop)"
    assert size.core_seconds == pytest.approx(6 * 2 * 20 * 1.2e6 / rate, rel=1e-12)


def test_simulated_time_from_finished_runs_with_the_same_stop_settings(tmp_path, store):
    _, specs = sweep_specs(tmp_path)
    slow, fast = specs[0], specs[-1]
    assert (slow.velocity, fast.velocity) == (10.0, 20.0)
    finish(store, slow, 10e-6, 1.0, seed=100)
    finish(store, slow, 14e-6, 1.0, seed=101)
    other_stop = slow.numerics.early_stop.model_copy(update={"settle_time": 1e-6})
    finish(store, slow.model_copy(update={"numerics": slow.numerics.model_copy(update={"early_stop": other_stop})}),
           50e-6, 1.0, seed=102)  # other stop settings: left out of the times (not of the throughput)
    (size,) = estimate_cost(specs, store, ENGINE, probe=False)
    rate = 2 * 20 * (10e-6 + 14e-6 + 50e-6) / 50e-12 / 3.0
    assert size.throughput.particle_steps_per_s == pytest.approx(rate, rel=1e-12)
    # the 3 runs at 10 m/s take their set's mean, 12 us; those at 20 m/s the mean of their size, also 12 us
    assert size.simulated_time_s == pytest.approx(12e-6, rel=1e-12)
    assert size.simulated_time_source == ("3 runs at the mean of finished runs of the same (N, v, A) set and stop "
                                          "settings; 3 runs at the mean of finished runs of the same N and stop settings")
    assert size.core_seconds == pytest.approx(6 * 2 * 20 * 12e-6 / 50e-12 / rate, rel=1e-12)

    finish(store, fast, 30e-6, 1.0, seed=103)
    (size,) = estimate_cost(specs, store, ENGINE, probe=False)
    assert size.simulated_time_s == pytest.approx((3 * 12e-6 + 3 * 30e-6) / 6, rel=1e-12)
    # another size has none of its own: the mean of all runs with these stop settings, (10 + 14 + 30) / 3 us
    _, bigger = sweep_specs(tmp_path, n_grains=40)
    (size,) = estimate_cost(bigger, store, ENGINE, probe=False)
    assert size.simulated_time_s == pytest.approx(18e-6, rel=1e-12)
    assert size.simulated_time_source == "the mean of all finished runs with the same stop settings"
    assert size.throughput.source.startswith("assumed")  # and no throughput measured at N = 40


def test_early_stop_without_finished_runs_assumes_the_full_duration(tmp_path, store):
    _, specs = sweep_specs(tmp_path)
    (size,) = estimate_cost(specs, store, None)  # engine not built: nothing can be probed
    assert size.simulated_time_s == 60e-6
    assert "assumed: early stop on, but no finished run with these stop settings" in size.simulated_time_source
    assert size.throughput.particle_steps_per_s == DEFAULT_THROUGHPUT
    assert size.throughput.source == "assumed (the engine is not built, so nothing measured it)"
    assert size.core_seconds == pytest.approx(6 * 2 * 20 * 1.2e6 / DEFAULT_THROUGHPUT, rel=1e-12)


def test_dry_run_prints_what_it_assumed(tmp_path, store, monkeypatch):
    monkeypatch.setattr(campaign_module, "versions", lambda: {"dustcampaign": "test", "engine": ENGINE})
    path, specs = sweep_specs(tmp_path)
    finish(store, specs[0], 12e-6, 0.6, seed=100)  # 9.6e6 particle-steps in 0.6 s: 1.6e7 per s
    out = CliRunner().invoke(main, ["run", str(path), "--dry-run", "--json"])
    assert out.exit_code == 0, out.output
    report = json.loads(out.output)
    assert report["runs"] == report["to_run"] == 6
    size = report["sizes"]["20"]
    assert size["throughput_particle_steps_per_s"] == pytest.approx(1.6e7, rel=1e-12)
    assert size["simulated_time_s"] == pytest.approx(12e-6, rel=1e-12)
    assert report["total_core_hours"] == pytest.approx(6 * 0.6 / 3600, rel=1e-12)
    plain = CliRunner().invoke(main, ["run", str(path), "--dry-run"])
    assert plain.exit_code == 0, plain.output
    text = plain.output
    assert "N = 20: 6 runs, 0.01 core-minutes each" in text
    assert "throughput 1.6e+07 particle-steps/s per core: measured from 1 finished runs of N = 20 in the store" in text
    assert "simulated time 12 us per run (mean): 3 runs at the mean of finished runs of the same (N, v, A)" in text
    assert "total: 0.00 core-hours" in text
    two = CliRunner().invoke(main, ["run", str(path), "--dry-run", "--workers", "2"]).output
    assert f"at least {6 * 0.6 / 3600 / 2:.2f} hours of wall time with 2 local worker(s)" in two
    assert not (store.root / PROBE_FILE).exists()  # measured: nothing probed


@pytest.mark.engine
def test_probe_measures_the_engine_once_and_is_kept_in_the_store(tmp_path, store):
    from dustcampaign.engine.launch import engine_version

    path, specs = sweep_specs(tmp_path, n_grains=12)
    specs = [s.model_copy(update={"numerics": s.numerics.model_copy(update={"duration": 0.4e-6})}) for s in specs]
    engine = engine_version()
    (size,) = estimate_cost(specs, store, engine, probe_seconds=1.0)
    (probe,) = json.loads((store.root / PROBE_FILE).read_text())
    # 1 s at the assumed 8e6 particle-steps/s would be 333 334 steps of 24 grains: capped at one whole run
    assert probe["steps"] == 8000 and probe["engine"] == engine
    assert probe["particle_steps_per_s"] == pytest.approx(24 * 8000 / probe["engine_seconds"], rel=1e-12)
    assert size.throughput.particle_steps_per_s == probe["particle_steps_per_s"]
    assert "probe of N = 12" in size.throughput.source and "now kept in the store" in size.throughput.source
    assert size.core_seconds == pytest.approx(6 * 24 * 8000 / probe["particle_steps_per_s"], rel=1e-12)
    (again,) = estimate_cost(specs, store, engine)  # kept: not probed again
    assert len(json.loads((store.root / PROBE_FILE).read_text())) == 1
    assert again.core_seconds == size.core_seconds and "(kept in the store" in again.throughput.source


def test_core_seconds_are_the_engines_cpu_time_where_it_was_recorded():
    from dustcampaign.workflow.cost import core_seconds_of

    # two ranks sharing cores with other work: 100 s of wall time each, 120 CPU seconds between them
    assert core_seconds_of({"engine_time": 100.0, "mpi_ranks": 2, "engine_cpu_time": 120.0}) == 120.0
    # a run from before CPU time was recorded: wall time times ranks
    assert core_seconds_of({"engine_time": 100.0, "mpi_ranks": 2}) == 200.0
