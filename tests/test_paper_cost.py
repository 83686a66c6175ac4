"""benchmarks/paper_cost.py at its smallest: three stratified sets at a hundredth of the paper's N and times."""

import json
import subprocess
import sys

import pytest

from dustcampaign.store.store import Store

pytestmark = [pytest.mark.engine, pytest.mark.slow]


def test_tiny_paper_cost_writes_the_measured_numbers(repo_root, tmp_path):
    out = tmp_path / "paper_cost.json"
    proc = subprocess.run([sys.executable, str(repo_root / "benchmarks" / "paper_cost.py"), "--sets", "3",
                           "--scale", "0.01", "--output", str(out), "--store", str(tmp_path / "store"), "--workers", "2"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    result = json.loads(out.read_text())
    assert result["runs"] == {"default": 3, "paper": 3}
    sets = result["sets"]
    # the first three stratified sets, one per size, N = 1250, 2500, 3750 scaled by 0.01
    assert [(s["n_grains"], s["velocity"], s["damping_ratio"]) for s in sets] == [(12, 10.0, 1.0), (25, 15.0, 0.75),
                                                                                  (38, 20.0, 1.0)]
    # one run per size: the study's 150 runs of a size cost 150 of it
    assert result["core_hours_450"] == pytest.approx(150 * sum(s["core_seconds"] for s in sets) / 3600, rel=1e-12)
    assert result["paper_protocol_core_hours_450"] == pytest.approx(
        150 * sum(s["paper_core_seconds"] for s in sets) / 3600, rel=1e-12)
    assert result["speedup"] == pytest.approx(result["paper_protocol_core_hours_450"] / result["core_hours_450"],
                                              rel=1e-12)
    assert result["max_abs_dNs"] == max(abs(s["dNs"]) for s in sets) <= 1
    assert result["mean_abs_dX"] == pytest.approx(sum(abs(s["dX"]) for s in sets) / 3, rel=1e-12)
    assert result["max_abs_closure_error"] <= 1e-3
    # another timestep, and grains removed: a default run is not its paper run replayed, so nothing says it is
    assert result["protocols"]["default"]["timestep"] != result["protocols"]["paper"]["timestep"]
    assert all(s["replay_exact"] is None for s in sets)
    assert all(0 < s["stop_time"] <= result["protocols"]["default"]["duration"] * (1 + 1e-9) for s in sets)
    # the core-seconds are the store's: the paper protocol's run of N = 12, from its timing.json
    store = Store(tmp_path / "store")
    (run_id,) = store.manifest("paper_cost_paper_N12")["run_ids"]
    timing = json.loads((store.run_dir(run_id) / "timing.json").read_text())
    # its engine's CPU time: of the order of its wall time (one rank), never more than that plus start-up
    assert sets[0]["paper_core_seconds"] == timing["engine_cpu_time"] > 0
    assert timing["engine_cpu_time"] <= timing["engine_time"] * timing["mpi_ranks"] + 0.05
    assert result["protocols"]["paper"]["duration"] == pytest.approx(0.6e-6, rel=1e-12)
    assert "450 runs:" in proc.stdout and "speed-up" in proc.stdout

    # again into a new store, taking the paper protocol's runs from the first: none of them runs again
    again = tmp_path / "again.json"
    proc = subprocess.run([sys.executable, str(repo_root / "benchmarks" / "paper_cost.py"), "--sets", "3",
                           "--scale", "0.01", "--output", str(again), "--store", str(tmp_path / "store2"),
                           "--paper-store", str(tmp_path / "store"), "--workers", "2"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    second = json.loads(again.read_text())
    assert second["runs"] == {"default": 3, "paper": 3}
    assert not any(name.startswith("paper_cost_paper") for name in Store(tmp_path / "store2").campaign_names())
    assert [s["paper_core_seconds"] for s in second["sets"]] == [s["paper_core_seconds"] for s in sets]

    # and from the paper runs' records (`campaign export`), as benchmarks/results/reference_runs holds them
    records = tmp_path / "records"
    for name in Store(tmp_path / "store").campaign_names():
        if name.startswith("paper_cost_paper"):
            subprocess.run([sys.executable, "-m", "dustcampaign.cli", "export", str(tmp_path / "store"), "--to",
                            str(records), "--campaign", name], check=True, capture_output=True, timeout=300)
    third_path = tmp_path / "third.json"
    proc = subprocess.run([sys.executable, str(repo_root / "benchmarks" / "paper_cost.py"), "--sets", "3",
                           "--scale", "0.01", "--output", str(third_path), "--store", str(tmp_path / "store2"),
                           "--paper-records", str(records), "--workers", "2"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    third = json.loads(third_path.read_text())
    assert third["runs"] == {"default": 3, "paper": 3}
    assert [(s["dNs"], s["dX"], s["paper_core_seconds"]) for s in third["sets"]] == [
        (s["dNs"], s["dX"], s["paper_core_seconds"]) for s in second["sets"]]
    assert [s["replay_exact"] for s in third["sets"]] == [s["replay_exact"] for s in second["sets"]]


def test_paper_cost_refuses_too_few_sets(repo_root, tmp_path):
    proc = subprocess.run([sys.executable, str(repo_root / "benchmarks" / "paper_cost.py"), "--sets", "2",
                           "--output", str(tmp_path / "out.json")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--sets must be 'all' or a number from 3 to 9, got '2'" in proc.stderr
    assert not (tmp_path / "out.json").exists()


def test_the_benchmark_measures_the_protocol_of_campaigns_paper(repo_root):
    # the default protocol of benchmarks/paper_cost.py is campaigns/paper.yaml's numerics, key for key, so its
    # runs are the campaign's own (run ids do not depend on the sweep's name)
    import importlib.util

    import yaml

    from dustcampaign.workflow.sweep import Numerics

    spec = importlib.util.spec_from_file_location("paper_cost", repo_root / "benchmarks" / "paper_cost.py")
    paper_cost = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(paper_cost)
    campaign = yaml.safe_load((repo_root / "campaigns" / "paper.yaml").read_text())
    assert Numerics(**campaign["numerics"]).model_dump() == Numerics(**paper_cost.DEFAULT_PROTOCOL).model_dump()
    assert campaign["axes"]["n_grains"] == list(paper_cost.SIZES)
    assert campaign["axes"]["velocity"] == list(paper_cost.VELOCITIES)
    assert campaign["axes"]["damping_ratio"] == list(paper_cost.DAMPINGS)
