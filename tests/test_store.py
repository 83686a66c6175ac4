"""The store's view of a campaign: each run's state from its files (damaged when they no longer match
the digest recorded at commit), which runs are running (their locks), stale scratch directories
(only this host's), and campaign manifests (damaged ones, same-name sweeps, names that are paths)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import h5py
import pytest

from dustcampaign.errors import DustError
from dustcampaign.store.runlock import HOST
from dustcampaign.store.store import Store, verify_run_dir
from dustcampaign.testing import committed_run


@pytest.fixture
def store(tmp_path):
    return Store(tmp_path / "store")


def dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_committed_run_records_a_digest_of_each_file(store):
    run_id = committed_run(store)
    record = json.loads((store.run_dir(run_id) / "spec.json").read_text())["files"]
    assert set(record) == {"run.h5", "log.liggghts"}
    assert record["run.h5"]["bytes"] == (store.run_dir(run_id) / "run.h5").stat().st_size
    assert len(record["run.h5"]["sha256"]) == 64
    assert store.state(run_id) == "done"
    assert store.status([run_id]) == {"done": 1, "failed": 0, "pending": 0, "damaged": 0, "total": 1, "running": 0}


@pytest.mark.parametrize("damage, reason", [
    (lambda d: (d / "run.h5").write_bytes((d / "run.h5").read_bytes()[:1000]), "run.h5 has 1000 bytes"),
    (lambda d: (d / "run.h5").write_bytes(b"\x00" * (d / "run.h5").stat().st_size), "run.h5 differs"),
    (lambda d: (d / "run.h5").unlink(), "run.h5 and failure.json are both missing"),
    (lambda d: (d / "log.liggghts").write_text("edited\n"), "log.liggghts has 7 bytes"),
    (lambda d: (d / "spec.json").write_text("{garbage"), "spec.json is unreadable"),
    (lambda d: (d / "spec.json").write_text('{"spec": {}}'), "records no digest"),
    (lambda d: (d / "spec.json").write_text((d / "spec.json").read_text().replace('"velocity": 10.0',
                                                                                  '"velocity": 20.0')),
     "spec.json differs from what was committed"),
])
def test_a_damaged_run_is_reported_with_its_reason(store, damage, reason):
    run_id = committed_run(store)
    damage(store.run_dir(run_id))
    state = store.inspect(run_id)
    assert state.state == "damaged"
    assert reason in state.reason
    assert store.status([run_id])["damaged"] == 1
    assert store.damaged([run_id]) == {run_id: state.reason}
    assert run_id not in store.done_runs()


def test_a_bit_flip_in_a_dataset_is_found_by_the_full_check(store):
    """Same size, same time, the HDF5 layout intact: only the digest can tell (the quick check of
    every state query trusts an unmodified file's time; reading it for analysis checks the digest)."""
    run_id = committed_run(store)
    path = store.run_dir(run_id) / "run.h5"
    with h5py.File(path) as h5:  # a byte of the first frame's positions
        offset = h5["frames/positions"].id.get_chunk_info(0).byte_offset
    stat = path.stat()
    data = bytearray(path.read_bytes())
    data[offset + 5] ^= 0xFF
    path.write_bytes(bytes(data))
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    with pytest.raises(DustError, match="run.h5 differs from what was committed"):
        verify_run_dir(store.run_dir(run_id))
    os.utime(path, None)  # once its time differs from the record, the quick check hashes it too
    assert store.state(run_id) == "damaged"


def test_commit_refuses_a_run_file_that_is_not_one(store):
    store.create()
    scratch = store.scratch_dir("abcd")
    (scratch / "spec.json").write_text("{}")
    (scratch / "run.h5").write_text("not HDF5")
    with pytest.raises(DustError, match="cannot open"):
        store.commit(scratch, "abcd")
    assert store.state("abcd") == "pending"


def test_a_damaged_run_is_replaced_by_its_rerun(store):
    run_id = committed_run(store)
    (store.run_dir(run_id) / "run.h5").write_bytes(b"garbage")
    assert committed_run(store) == run_id
    assert store.state(run_id) == "done"


def test_running_counts_live_locks_of_the_given_runs(store):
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


def test_clean_stale_scratch_keeps_other_hosts_and_live_processes(store):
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


def test_campaign_manifests_by_name(store, tmp_path):
    store.record_campaign("one", ["r1", "r2"], "name: one\n", tmp_path / "one.yaml")
    store.record_campaign("two", ["r2", "r3"], "name: two\n", tmp_path / "two.yaml")
    assert store.campaign_names() == ["one", "two"]
    assert store.campaign_run_ids("two") == ["r2", "r3"]
    assert store.campaign_run_ids() == ["r1", "r2", "r3"]
    with pytest.raises(DustError, match="no campaign 'three'.*one, two"):
        store.campaign_run_ids("three")


def test_same_name_from_another_sweep_file_is_refused(store, tmp_path):
    store.record_campaign("study", ["r1"], "name: study\n", tmp_path / "a.yaml")
    store.record_campaign("study", ["r1", "r2"], "name: study\n", tmp_path / "a.yaml")  # the same sweep, grown
    with pytest.raises(DustError, match=r"b.yaml: key 'name': campaign 'study' is already recorded .* from .*a.yaml"):
        store.record_campaign("study", ["r9"], "name: study\n", tmp_path / "b.yaml")
    assert store.campaign_run_ids("study") == ["r1", "r2"]


def test_a_damaged_manifest_is_reported_and_the_others_still_read(store, tmp_path):
    store.record_campaign("good", ["r1"], "name: good\n", tmp_path / "good.yaml")
    store.record_campaign("bad", ["r2"], "name: bad\n", tmp_path / "bad.yaml")
    (store.campaigns_dir / "bad.json").write_text("{not json")
    assert store.campaign_run_ids() == ["r1"]
    assert list(store.damaged_campaigns()) == ["bad"]
    with pytest.raises(DustError, match="bad.json: damaged campaign record"):
        store.campaign_run_ids("bad")
    store.record_campaign("bad", ["r2"], "name: bad\n", tmp_path / "bad.yaml")  # a rerun writes it again
    assert store.campaign_run_ids("bad") == ["r2"]


@pytest.mark.parametrize("name", ["..", ".", "../x", "a/b", ".hidden", "-x", "x\n"])
def test_path_like_campaign_names_are_refused(store, name):
    store.create()
    with pytest.raises(DustError, match="not a campaign name"):
        store.campaign_run_ids(name)
