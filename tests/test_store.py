"""The store's view of a campaign: which runs are running (scratch directories), and campaign manifests."""

from __future__ import annotations

import pytest

from dustcampaign.errors import DustError
from dustcampaign.store import Store


def test_running_counts_the_scratch_directories_of_the_given_runs(tmp_path):
    store = Store(tmp_path / "store")
    store.create()
    assert store.running(["aaaa", "bbbb"]) == 0
    a = store.scratch_dir("aaaa")
    store.scratch_dir("cccc")  # some other campaign's run
    assert store.running(["aaaa", "bbbb"]) == 1
    store.scratch_dir("bbbb")
    assert store.running(["aaaa", "bbbb"]) == 2
    (a / "run.h5").write_text("x")
    (a / "spec.json").write_text("{}")
    store.commit(a, "aaaa")  # finished: the scratch directory is now the run directory
    assert store.running(["aaaa", "bbbb"]) == 1
    assert store.state("aaaa") == "done"


def test_campaign_manifests_by_name(tmp_path):
    store = Store(tmp_path / "store")
    store.record_campaign("one", ["r1", "r2"], "name: one\n")
    store.record_campaign("two", ["r2", "r3"], "name: two\n")
    assert store.campaign_names() == ["one", "two"]
    assert store.campaign_run_ids("two") == ["r2", "r3"]
    assert store.campaign_run_ids() == ["r1", "r2", "r3"]
    with pytest.raises(DustError, match="no campaign 'three'.*one, two"):
        store.campaign_run_ids("three")
