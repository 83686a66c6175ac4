"""`import dustcampaign`: exactly the documented names, loaded on first use; the interface on a store of
synthetic runs gives what the store's own readers give."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import dustcampaign
from dustcampaign.report.results import table_and_skipped
from dustcampaign.store.store import Store
from dustcampaign.store.summaries import run_summary
from dustcampaign.testing import committed_run

EXPORTED = ["open_campaigns", "open_run", "universe", "Campaigns", "Run", "ExponentFit", "DustError"]


def test_the_package_exports_exactly_the_documented_names():
    assert dustcampaign.__all__ == EXPORTED
    for name in EXPORTED:
        assert getattr(dustcampaign, name).__doc__, f"{name} has no docstring"
        assert name in dustcampaign.api.__doc__, f"the interface's docstring does not present {name}"
    assert set(EXPORTED) <= set(dir(dustcampaign))
    with pytest.raises(AttributeError):
        dustcampaign.campaign_table  # noqa: B018  (only the names above)


def test_importing_the_package_loads_none_of_it():
    """`import dustcampaign` (and so the `campaign` command) does not pull in pandas or matplotlib."""
    code = "import sys, dustcampaign; print(sorted(m for m in ('pandas', 'matplotlib', 'h5py') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.fixture
def store(tmp_path):
    store = Store(tmp_path / "store")
    ids = [committed_run(store, velocity=v, seed=seed) for v in (10.0, 20.0) for seed in range(2)]
    store.record_campaign("synthetic", ids, "name: synthetic\n", tmp_path / "synthetic.yaml")
    return store


def test_a_store_through_the_interface(store, tmp_path):
    campaigns = dustcampaign.open_campaigns(store.root)
    assert (campaigns.kind, campaigns.names) == ("store", ["synthetic"])
    table = campaigns.table("synthetic")
    expected, _ = table_and_skipped(store, campaign="synthetic")
    assert table.equals(expected) and len(table) == 4
    run = campaigns.run(table.run_id[2])
    summary = run_summary(store, table.run_id[2])
    assert run.spec["velocity"] == table.velocity[2] and run.summary["final_X"] == table.final_X[2]
    np.testing.assert_array_equal(run.series["N_s"], summary["series"]["Ns"])
    np.testing.assert_array_equal(run.series["time"], summary["series"]["time"])
    assert list(run.thermo.columns[:2]) == ["Step", "Time"] and len(run.thermo) == 201
    frames = list(run.frames())
    assert run.n_frames == len(frames) == 11 and frames[-1].time == pytest.approx(run.series["time"].iloc[-1]
                                                                                   + frames[0].time)
    np.testing.assert_array_equal(run.frame(3).positions, frames[3].positions)
    u = run.universe()
    assert (len(u.atoms), u.trajectory.n_frames) == (len(frames[0].ids), 11)
    with pytest.raises(dustcampaign.DustError, match="no campaign 'other' here"):
        campaigns.table("other")


def test_a_path_that_holds_no_campaigns_says_so(tmp_path):
    with pytest.raises(dustcampaign.DustError, match="neither a store"):
        dustcampaign.open_campaigns(tmp_path)
