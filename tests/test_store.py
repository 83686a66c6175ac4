"""The store's view of a campaign: which runs are running (their locks), stale scratch directories (only
this host's), and campaign manifests."""

from __future__ import annotations

import subprocess
import sys

import pytest

from dustcampaign.errors import DustError
from dustcampaign.runlock import HOST
from dustcampaign.store import Store


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_running_counts_live_locks_of_the_given_runs(tmp_path):
    store = Store(tmp_path / "store")
    store.create()
    assert store.running(["aaaa", "bbbb"]) == 0
    a = store.lock("aaaa")
    assert a.acquire()
    assert store.lock("cccc").acquire()  # some other campaign's run
    assert store.running(["aaaa", "bbbb"]) == 1
    (store.runs_dir / ".lock-bbbb").write_text(f"{HOST} {dead_pid()}\n")  # its process died
    assert store.running(["aaaa", "bbbb"]) == 1
    (store.runs_dir / ".lock-bbbb").write_text("node17 4242\n")  # another host's: only it can tell
    assert store.running(["aaaa", "bbbb"]) == 2
    a.release()
    assert store.running(["aaaa", "bbbb"]) == 1


def test_clean_stale_scratch_keeps_other_hosts_and_live_processes(tmp_path):
    store = Store(tmp_path / "store")
    store.create()
    mine_dead = store.runs_dir / f".tmp-aaaa-{HOST}-{dead_pid()}"
    mine_live = store.scratch_dir("bbbb")
    other_host = store.runs_dir / ".tmp-cccc-node-17.cluster-1234"
    other_host_same_pid = store.runs_dir / f".tmp-dddd-x{HOST}-{dead_pid()}"
    for d in (mine_dead, other_host, other_host_same_pid):
        d.mkdir()
    assert store.clean_stale_scratch() == 1
    assert not mine_dead.exists()
    assert mine_live.exists() and other_host.exists() and other_host_same_pid.exists()


def test_campaign_manifests_by_name(tmp_path):
    store = Store(tmp_path / "store")
    store.record_campaign("one", ["r1", "r2"], "name: one\n")
    store.record_campaign("two", ["r2", "r3"], "name: two\n")
    assert store.campaign_names() == ["one", "two"]
    assert store.campaign_run_ids("two") == ["r2", "r3"]
    assert store.campaign_run_ids() == ["r1", "r2", "r3"]
    with pytest.raises(DustError, match="no campaign 'three'.*one, two"):
        store.campaign_run_ids("three")
