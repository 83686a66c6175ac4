"""`campaign run` end to end on tiny aggregates: store, status, resume after SIGKILL, failures, Dask."""

import contextlib
import json
import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import fake_engine_env
from dustcampaign.model.materials import SILICA
from dustcampaign.store.store import Store

pytestmark = pytest.mark.engine

SWEEP = """\
name: {name}
store: store
axes:
  n_grains: [12]
  velocity: {velocities}
  damping_ratio: [1.0]
  repeats: {repeats}
numerics:
  timestep: {timestep}
  duration: 0.4e-6
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
"""


def write_sweep(tmp_path, name="t", velocities="[5.0]", repeats=2, timestep="50.0e-12"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(SWEEP.format(name=name, velocities=velocities, repeats=repeats, timestep=timestep))
    return path


SOURCES = Path(__file__).resolve().parents[1] / "src"


def this_checkout(env: dict | None) -> dict:
    """`env` (else this process's) with this checkout's sources first on PYTHONPATH, as an absolute path: a
    command run in another directory imports this code, not whichever checkout pip installed."""
    env = dict(os.environ if env is None else env)
    env["PYTHONPATH"] = os.pathsep.join([str(SOURCES), *filter(None, [env.get("PYTHONPATH")])])
    return env


def campaign(*args, check=True, env=None, **kwargs):
    proc = subprocess.run([sys.executable, "-m", "dustcampaign.cli", *map(str, args)], capture_output=True,
                          text=True, timeout=600, env=this_checkout(env), **kwargs)
    if check and proc.returncode != 0:
        raise AssertionError(f"campaign {args} failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


@contextlib.contextmanager
def campaign_in_background(*args, **kwargs):
    """`campaign ARGS` started, not waited for; yields the Popen (text stdout/stderr) and kills it if the
    test leaves while it runs."""
    kwargs["env"] = this_checkout(kwargs.get("env"))
    proc = subprocess.Popen([sys.executable, "-m", "dustcampaign.cli", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def status(store_dir):
    return json.loads(campaign("status", "--store", store_dir, "--json").stdout)


def test_run_status_and_rerun_skips_done(tmp_path):
    sweep = write_sweep(tmp_path, repeats=2)
    campaign("run", sweep, "--workers", "2")
    assert status(tmp_path / "store") == {"done": 2, "failed": 0, "pending": 0, "damaged": 0, "total": 2, "running": 0}
    store = Store(tmp_path / "store")
    run_ids = store.done_runs()
    for run_id in run_ids:
        d = store.run_dir(run_id)
        assert {"spec.json", "collision.lmp", "log.liggghts", "run.h5"} <= {p.name for p in d.iterdir()}
        deck = (d / "collision.lmp").read_text()
        assert "pair_style      gran model dust" in deck and "shell" not in deck
    e_diss = []
    for run_id in run_ids:
        summary = json.loads(campaign("analyze", store.run_dir(run_id), "--json").stdout)
        e_diss.append(summary["table1"]["E_diss"])
        spec = json.loads((store.run_dir(run_id) / "spec.json").read_text())["spec"]
        # the collision energy at t = 0 is Eq. 13 (aggregates at rest, then +-v/2)
        expected = SILICA.collision_energy(spec["n_grains"], spec["velocity"])
        assert summary["table1"]["E"] == pytest.approx(expected, rel=1e-3)
        assert abs(summary["closure_error"]) <= 1e-3
        assert 0 <= summary["final_Ns"] <= 1 and 0 <= summary["final_X"] <= 0.5
        assert summary["N1"] >= summary["N2"] >= 1
    table = campaign("table", "--store", store.root).stdout
    assert "2 runs; written to" in table
    # figures of a campaign with one curve: Figs. 6-7 and Table 1, the fit reported as not determined
    figures = campaign("figures", "--store", store.root, "--output", tmp_path / "fig", "--samples", 5).stdout
    assert "t: 2 runs" in figures
    out = tmp_path / "fig" / "t"
    assert {"campaign.csv", "fig6_vs_E_over_Esep.png", "fig7_vs_scaled_alpha.png", "table1_energy_balance.csv",
            "table1_energy_balance.md", "scaling_fit.md"} <= {p.name for p in out.iterdir()}
    assert "not determined" in (out / "scaling_fit.md").read_text()
    balance = (out / "table1_energy_balance.csv").read_text().splitlines()
    header, row = balance[0].split(","), balance[1].split(",")
    assert float(row[header.index("E_diss_pJ")]) == pytest.approx(1e12 * sum(e_diss) / 2, rel=1e-5)
    assert int(row[header.index("runs")]) == 2
    before = {r: os.stat(store.run_dir(r) / "run.h5").st_mtime_ns for r in run_ids}
    out = campaign("run", sweep).stderr
    assert "2 already in" in out and "0 to run" in out
    assert before == {r: os.stat(store.run_dir(r) / "run.h5").st_mtime_ns for r in run_ids}


def test_a_damaged_run_is_reported_and_run_again(tmp_path):
    """A truncated run.h5 is damaged: status says so, table leaves it out, and run redoes only it."""
    sweep = write_sweep(tmp_path, repeats=3)
    campaign("run", sweep)
    store = Store(tmp_path / "store")
    damaged, *intact = store.done_runs()
    run_h5 = store.run_dir(damaged) / "run.h5"
    run_h5.write_bytes(run_h5.read_bytes()[:2048])
    stamps = {r: os.stat(store.run_dir(r) / "run.h5").st_mtime_ns for r in intact}
    assert status(store.root) == {"done": 2, "failed": 0, "pending": 0, "damaged": 1, "total": 3, "running": 0}
    table = campaign("table", "--store", store.root)
    assert "2 runs; written to" in table.stdout and damaged in table.stderr
    out = campaign("run", sweep).stderr
    assert "1 to run (1 of them damaged)" in out and f"damaged {damaged}: run.h5 has 2048 bytes" in out
    assert status(store.root) == {"done": 3, "failed": 0, "pending": 0, "damaged": 0, "total": 3, "running": 0}
    assert stamps == {r: os.stat(store.run_dir(r) / "run.h5").st_mtime_ns for r in intact}


def test_a_second_sweep_of_the_same_name_is_refused(tmp_path):
    """It would replace the first one's manifest, and its runs would vanish from status and figures."""
    first = write_sweep(tmp_path, repeats=1)
    campaign("run", first)
    other = tmp_path / "other"
    other.mkdir()
    second = other / "t.yaml"
    second.write_text(first.read_text().replace("[5.0]", "[6.0]").replace("store: store", f"store: {tmp_path}/store"))
    proc = campaign("run", second, check=False)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and f"{second}: key 'name': campaign 't' is already recorded" in proc.stderr
    assert status(tmp_path / "store")["total"] == 1


def test_run_on_two_mpi_ranks_matches_one(tmp_path):
    """--mpi-ranks 2 splits each run over two ranks; the physics must not notice."""
    import h5py
    import numpy as np

    finals = []
    for ranks in (1, 2):
        root = tmp_path / f"r{ranks}"
        root.mkdir()
        campaign("run", write_sweep(root, repeats=1), "--mpi-ranks", ranks)
        (run_id,) = Store(root / "store").done_runs()
        with h5py.File(root / "store" / "runs" / run_id / "run.h5", "r") as h5:
            finals.append(h5["frames/positions"][-1])
    scale = np.abs(finals[0]).max()
    assert np.abs(finals[0] - finals[1]).max() <= 1e-8 * scale


def test_resume_after_sigkill(tmp_path):
    sweep = write_sweep(tmp_path, repeats=4)
    store = Store(tmp_path / "store")
    proc = subprocess.Popen([sys.executable, "-m", "dustcampaign.cli", "run", str(sweep), "--workers", "1"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 300
    while len(store.done_runs()) < 1 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = store.done_runs()
    assert 1 <= len(done_before) < 4, "the kill should land mid-campaign"
    stamps = {r: os.stat(store.run_dir(r) / "run.h5").st_mtime_ns for r in done_before}
    out = campaign("run", sweep, "--workers", "1").stderr
    assert f"{len(done_before)} already in" in out
    assert status(store.root) == {"done": 4, "failed": 0, "pending": 0, "damaged": 0, "total": 4, "running": 0}
    assert stamps == {r: os.stat(store.run_dir(r) / "run.h5").st_mtime_ns for r in done_before}
    assert not list(store.runs_dir.glob(".tmp-*")), "stale scratch directories are cleaned"


def test_failing_run_is_recorded_and_others_finish(tmp_path):
    # the engine double fails the run at 7 m/s the way LIGGGHTS does (ERROR line, non-zero exit)
    env = fake_engine_env(tmp_path, "fake_failing_engine.sh")
    sweep = write_sweep(tmp_path, velocities="[5.0, 7.0, 9.0]", repeats=1)
    proc = campaign("run", sweep, check=False, env=env)
    assert proc.returncode == 1
    assert "2 done, 1 failed" in proc.stderr
    store = Store(tmp_path / "store")
    failed = [r for r in store.campaign_run_ids() if store.state(r) == "failed"]
    assert len(failed) == 1
    failure = store.failure(failed[0])
    assert failure["exit_code"] == 3
    assert any("injected failure" in line for line in failure["log_tail"])
    assert "injected failure" in failure["message"] and "injected failure" in proc.stderr
    assert not (store.run_dir(failed[0]) / "run.h5").exists()
    assert json.loads((store.run_dir(failed[0]) / "spec.json").read_text())["spec"]["velocity"] == 7.0
    # --retry-failed tries it again: with the real engine it now succeeds
    proc = campaign("run", sweep, "--retry-failed")
    assert "1 to run" in proc.stderr
    assert status(store.root) == {"done": 3, "failed": 0, "pending": 0, "damaged": 0, "total": 3, "running": 0}


def test_two_campaigns_of_one_sweep_at_once_run_each_run_once(tmp_path):
    """Each run is locked by the worker that carries it out; the other campaign skips it."""
    started = tmp_path / "engine.log"
    env = fake_engine_env(tmp_path, "fake_counting_engine.sh", DUSTCAMPAIGN_ENGINE_LOG=str(started))
    sweep = write_sweep(tmp_path, repeats=4)
    procs = [subprocess.Popen([sys.executable, "-m", "dustcampaign.cli", "run", str(sweep), "--workers", "1"],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for _ in range(2)]
    errors = [proc.communicate(timeout=600)[1] for proc in procs]
    # one that finishes while the other still runs a run it skipped says so, and exits 1
    for proc, error in zip(procs, errors, strict=True):
        assert proc.returncode == 0 or (proc.returncode == 1 and "runs not done here" in error
                                        and "running in process" in error and "runs failed" not in error), error
    runs = started.read_text().split()
    assert len(runs) == 4 and len(set(runs)) == 4, runs
    assert status(tmp_path / "store")["done"] == 4
    assert not list((tmp_path / "store" / "runs").glob(".lock-*")), "every lock released"


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def hanging_engine_env(tmp_path, base=None, **extra):
    """`base` (default: this environment) in which the engine is tests/fake_hanging_engine.sh: each
    collision run sleeps for ten minutes, or with DUSTCAMPAIGN_TEST_HANG_ONCE=FILE in `extra` the first."""
    hang = {} if "DUSTCAMPAIGN_TEST_HANG_ONCE" in extra else {"DUSTCAMPAIGN_TEST_HANG": "1"}
    return fake_engine_env(tmp_path, "fake_hanging_engine.sh", base, **hang, **extra)


@contextlib.contextmanager
def dask_cluster(scheduler_env=None):
    """A Dask scheduler on localhost; yields (address, start_worker(cwd, env, nanny=True) -> Popen).
    Every process started is stopped at the end."""
    pytest.importorskip("distributed")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", str(port), "--no-dashboard"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, env=scheduler_env, start_new_session=True)]

    def start_worker(cwd, env=None, nanny=True):
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads",
                                       "1", "--nworkers", "1", "--no-dashboard", "--nanny" if nanny else "--no-nanny"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=cwd, env=env,
                                      start_new_session=True))
        return procs[-1]

    try:
        yield address, start_worker
    finally:
        # workers before the scheduler (a worker whose scheduler is gone first keeps trying to reconnect);
        # a process that does not close within 20 s after SIGTERM is killed with its process group
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait(timeout=10)


def wait_until(condition, timeout=60, what="condition"):
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


def test_dask_executor_with_relative_store_from_another_directory(tmp_path):
    """Workers start elsewhere than `campaign run`: the relative store must still be the one runs land in."""
    login, elsewhere = tmp_path / "login", tmp_path / "worker"
    login.mkdir()
    elsewhere.mkdir()
    write_sweep(login, name="d", repeats=3)
    with dask_cluster() as (address, start_worker):
        for _ in range(2):
            start_worker(cwd=elsewhere)
        proc = campaign("run", "d.yaml", "--executor", "dask", "--scheduler", address, "--store", "rel-store",
                        cwd=login, check=False)
    assert proc.returncode == 0, proc.stderr
    assert status(login / "rel-store") == {"done": 3, "failed": 0, "pending": 0, "damaged": 0, "total": 3, "running": 0}
    assert list(elsewhere.iterdir()) == []


@pytest.mark.parametrize("allowed_failures", [3, 0])
def test_dask_worker_lost_mid_run(tmp_path, allowed_failures):
    """A worker killed mid-run: Dask runs it again on another worker; when the scheduler allows no
    failure, the run is recorded as failed in the store and `campaign run` exits 1."""
    sweep = write_sweep(tmp_path, repeats=1)
    store = Store(tmp_path / "store")
    scheduler_env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES=str(allowed_failures))
    with dask_cluster(scheduler_env) as (address, start_worker):
        doomed = start_worker(cwd=tmp_path, env=hanging_engine_env(tmp_path), nanny=False)
        with campaign_in_background("run", sweep, "--executor", "dask", "--scheduler", address) as run:
            wait_until(lambda: any(store.runs_dir.glob(f".tmp-*-{doomed.pid}")), what="the doomed worker's run")
            start_worker(cwd=tmp_path)
            os.killpg(doomed.pid, signal.SIGKILL)  # the worker and its engine
            _, stderr = run.communicate(timeout=120)
    (run_id,) = store.campaign_run_ids()
    if allowed_failures:
        assert run.returncode == 0, stderr
        assert store.state(run_id) == "done"
        assert json.loads((store.run_dir(run_id) / "timing.json").read_text())["simulated_time"] > 0
    else:
        assert run.returncode == 1
        assert store.state(run_id) == "failed"
        message = store.failure(run_id)["message"]
        assert message.startswith("the Dask cluster gave up on it: KilledWorker")
        assert "1 of 1 runs failed, the first: the Dask cluster gave up on it: KilledWorker" in stderr


def test_dask_worker_past_its_deadline_hands_runs_back_and_leaves(tmp_path):
    sweep = write_sweep(tmp_path, repeats=2)
    store = Store(tmp_path / "store")
    with dask_cluster() as (address, start_worker):
        expired = start_worker(cwd=tmp_path, env=dict(os.environ, DUSTCAMPAIGN_DEADLINE=str(time.time() - 1)))
        with campaign_in_background("run", sweep, "--executor", "dask", "--scheduler", address) as run:
            expired.wait(timeout=60)  # it was given a run, handed it back and closed
            assert run.poll() is None
            assert store.status() == {"done": 0, "failed": 0, "pending": 2, "damaged": 0, "total": 2, "running": 0}
            start_worker(cwd=tmp_path)
            _, stderr = run.communicate(timeout=120)
    assert run.returncode == 0, stderr
    assert store.status() == {"done": 2, "failed": 0, "pending": 0, "damaged": 0, "total": 2, "running": 0}


def test_run_stopped_at_its_deadline_is_a_walltime_failure_that_retry_failed_reruns(tmp_path):
    """On Slurm a worker's deadline is its job's walltime less a margin; a run still in the engine then
    is stopped and recorded as failed with that reason."""
    sweep = write_sweep(tmp_path, repeats=1)
    store = Store(tmp_path / "store")
    start = time.monotonic()
    proc = campaign("run", sweep, check=False,
                    env=hanging_engine_env(tmp_path, DUSTCAMPAIGN_DEADLINE=str(time.time() + 4)))
    assert proc.returncode == 1
    assert time.monotonic() - start < 60, "stopped at the deadline, not at the end of the hang"
    (run_id,) = store.campaign_run_ids()
    failure = store.failure(run_id)
    assert failure["message"].startswith("walltime: the engine was stopped at its Slurm job's deadline")
    assert "1 of 1 runs failed, the first: walltime:" in proc.stderr and "--retry-failed" in proc.stderr
    assert "0 to run" in campaign("run", sweep, check=False).stderr  # a failure stays failed ...
    campaign("run", sweep, "--retry-failed")  # ... until asked
    assert store.status() == {"done": 1, "failed": 0, "pending": 0, "damaged": 0, "total": 1, "running": 0}


def test_dry_run_of_paper_campaign_learns_from_the_committed_records(repo_root, tmp_path):
    """From the checkout, on an empty store: the estimate of the 450 runs from the records in results/paper
    (their simulated times and CPU times: the study as run took 23.5 core-hours), which it names."""
    proc = campaign("run", repo_root / "campaigns" / "paper.yaml", "--dry-run", "--no-probe", "--json", "--store",
                    tmp_path / "store", cwd=repo_root)
    report = json.loads(proc.stdout)
    assert report["runs"] == report["to_run"] == 450
    assert report["total_core_hours"] == pytest.approx(23.5, rel=0.3)
    records = f"the records in {Path('results') / 'paper'}"
    assert report["learned_from"][records] == 450
    size = report["sizes"]["3750"]
    assert f"measured from 150 finished runs of N = 3750 (150 in {records}" in size["throughput_source"]
    assert size["simulated_time_source"] == ("the mean of its own (N, v, A) set's finished runs with these stop "
                                             f"settings (10 runs a set, in {records})")
    assert not (tmp_path / "store").exists()


def test_run_with_records_records_runs_and_a_fresh_store_reruns_none(tmp_path):
    """`campaign run --records` writes a record per run; from another store (a fresh clone) the same
    sweep runs nothing, status counts the records as done, and the table from the records alone is
    the table from the store."""
    sweep = write_sweep(tmp_path, repeats=2)
    results = tmp_path / "results"
    out = campaign("run", sweep, "--workers", "2", "--records", results).stderr
    assert "records: 2 written" in out
    # no terminal: a line per finished run, so that a campaign's log shows how far it got
    assert sorted(re.findall(r"\((\d)/2\) .*: simulated [0-9.]+ us in", out)) == ["1", "2"]
    paths = sorted((results / "t" / "runs").glob("*.json.gz"))
    assert len(paths) == 2 and all(p.stat().st_size <= 100_000 for p in paths)
    from_store = campaign("table", "--store", tmp_path / "store", "--json").stdout
    fresh = tmp_path / "clone"
    fresh.mkdir()
    (fresh / "t.yaml").write_text(sweep.read_text())
    out = campaign("run", fresh / "t.yaml", "--records", results).stderr
    assert "2 already in" in out and "0 to run" in out
    assert not (fresh / "store" / "runs").exists() or not any((fresh / "store" / "runs").iterdir())
    assert status_with_records(fresh / "store", results)["done"] == 2
    assert campaign("table", "--records", results, "--json").stdout == from_store
    figures = campaign("figures", "--records", results, "--output", tmp_path / "fig", "--samples", 5).stdout
    assert "t: 2 runs" in figures


def status_with_records(store_dir, records_dir):
    return json.loads(campaign("status", "--store", store_dir, "--records", records_dir, "--json").stdout)


def test_a_run_lasts_its_duration_and_its_final_state_is_analysed(tmp_path):
    """0.3 us with a dump interval beyond it: the run ends at 0.3 us, not at a whole check chunk, and its
    last frame is its final state, not the initial one."""
    sweep = write_sweep(tmp_path, velocities="[10.0]", repeats=1)
    sweep.write_text(sweep.read_text().replace("duration: 0.4e-6", "duration: 0.3e-6")
                     .replace("dump_interval: 0.1e-6", "dump_interval: 0.5e-6\n  early_stop: {check_interval: 0.1e-6}"))
    campaign("run", sweep)
    (run_id,) = Store(tmp_path / "store").done_runs()
    summary = json.loads(campaign("analyze", tmp_path / "store" / "runs" / run_id, "--json").stdout)
    assert summary["n_frames"] == 2 and summary["final_time"] == pytest.approx(0.3e-6, rel=1e-9)
    assert (summary["N1"], summary["n_fragments"]) != (12, 2)  # the aggregates have met: not the initial state


@pytest.fixture
def small_disk(tmp_path):
    """A 900 kB tmpfs at tmp_path/disk (root only), unmounted at the end."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=900k", "tmpfs", str(disk)], capture_output=True).returncode:
        pytest.skip("cannot mount a tmpfs here (needs root)")
    try:
        yield disk
    finally:
        subprocess.run(["umount", "-l", str(disk)], check=False)


def test_a_full_disk_fails_runs_one_by_one_and_the_campaign_goes_on(tmp_path, small_disk):
    """h5py's errors on a full disk, and workers that crash in libhdf5: each run is tried and ends failed
    (or pending) with a message of its own, and the campaign ends non-zero with its summary."""
    sweep = tmp_path / "full.yaml"
    sweep.write_text(f"name: full\nstore: {small_disk}/store\naxes: {{n_grains: [30], velocity: [5.0, 10.0], "
                     "repeats: 4}\nnumerics: {timestep: 50.0e-12, duration: 0.3e-6, dump_interval: 0.1e-6}\n")
    proc = campaign("run", sweep, "--workers", "2", check=False)
    assert proc.returncode == 1, proc.stderr
    assert "(8/8)" in proc.stderr and "summary: " in proc.stderr
    assert "BrokenProcessPool" not in proc.stderr
    failures = [line.split("FAILED: ")[1] for line in proc.stderr.splitlines() if "FAILED: " in line]
    assert failures and not any(line.startswith("Traceback") or len(line) < 20 for line in failures), failures
    assert "Traceback" not in proc.stderr, "a worker's ignored exception is one line"


def test_a_run_held_by_a_live_process_is_not_done_and_run_says_so(tmp_path):
    """A run another live process holds is skipped: `campaign run` exits 1 naming it, not 0."""
    from dustcampaign.workflow.campaign import plan_campaign

    sweep = write_sweep(tmp_path, repeats=2)
    held = plan_campaign(sweep).run_ids[0]
    store = Store(tmp_path / "store")
    store.create()
    lock = store.lock(held)
    assert lock.acquire()  # this process: alive
    try:
        proc = campaign("run", sweep, check=False)
    finally:
        lock.release()
    assert proc.returncode == 1
    assert (f"error: 1 of 2 runs not done here, the first {held}: running in process {socket.gethostname()}:"
            f"{os.getpid()}") in proc.stderr, proc.stderr
    assert status(store.root)["done"] == 1
    campaign("run", sweep)  # free now: done, exit 0
    assert status(store.root)["done"] == 2


def test_an_early_stop_between_frames_dumps_its_final_state(tmp_path):
    """Checks every 0.25 us, frames every 0.1 us: a stop at 0.75 us (the first check past min_time, with a
    rule that is met at once) ends on a frame of 0.75 us."""
    sweep = write_sweep(tmp_path, velocities="[10.0]", repeats=1)
    sweep.write_text(sweep.read_text().replace("duration: 0.4e-6", "duration: 3.0e-6") + (
        "  early_stop: {enabled: true, check_interval: 0.25e-6, min_time: 0.6e-6, settle_time: 0.25e-6,\n"
        "               outcome_tolerance: 5.0, internal_energy_limit: 1.0e6}\n"))
    campaign("run", sweep)
    (run_id,) = Store(tmp_path / "store").done_runs()
    summary = json.loads(campaign("analyze", tmp_path / "store" / "runs" / run_id, "--json").stdout)
    assert summary["final_time"] == pytest.approx(0.75e-6, rel=1e-9) and summary["n_frames"] == 9


def test_a_campaign_reads_its_sweep_file_once(tmp_path, monkeypatch):
    """The plan reads the sweep file, once: a file edited while the campaign runs changes neither its runs nor
    the sweep its manifest records (before, the file was read three times: to plan, for the cluster options
    and for the manifest)."""
    import builtins
    import io

    from rich.console import Console

    from dustcampaign.workflow import campaign as campaign_module

    path = write_sweep(tmp_path, repeats=1)
    planned = path.read_text()
    reads = []
    real_open = builtins.open

    def counting_open(file, mode="r", *args, **kwargs):
        if isinstance(file, (str, os.PathLike)) and Path(file) == path and "r" in mode:
            reads.append(mode)
        return real_open(file, mode, *args, **kwargs)

    real_plan = campaign_module.plan_campaign

    def plan_then_edit(*args, **kwargs):
        plan = real_plan(*args, **kwargs)
        os.write(fd := os.open(path, os.O_WRONLY | os.O_TRUNC), planned.replace("[5.0]", "[7.0]").encode())
        os.close(fd)
        return plan

    monkeypatch.setattr(builtins, "open", counting_open)
    monkeypatch.setattr(io, "open", counting_open)  # Path.read_text's
    monkeypatch.setattr(campaign_module, "plan_campaign", plan_then_edit)
    console = Console(quiet=True)
    plan, results = campaign_module.run_campaign(path, campaign_module.Settings(), console)
    counts = campaign_module.conclude(plan, results, console)
    assert reads == ["rb"]
    assert "[7.0]" in path.read_text()
    store = Store(tmp_path / "store")
    assert store.manifest("t")["sweep"] == planned
    assert (counts["done"], counts["total"]) == (1, 1)
    (run_id,) = plan.run_ids
    assert json.loads((store.run_dir(run_id) / "spec.json").read_text())["spec"]["velocity"] == 5.0
