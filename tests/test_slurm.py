"""`campaign run --executor slurm` against a real single-node Slurm started on this machine for the tests.

As root the Debian packages are installed when missing (CI); elsewhere without them the tests are skipped.
"""

import json
import subprocess
from pathlib import Path

import h5py
import numpy as np
import pytest

from _slurm import install_slurm, single_node_slurm
from dustcampaign.store.store import Store
from test_campaign import (
    campaign,
    campaign_in_background,
    hanging_engine_env,
    status,
    wait_until,
    write_sweep,
)

pytestmark = [pytest.mark.slurm, pytest.mark.engine]

SLURM_OPTIONS = ("--executor", "slurm", "--memory", "1GB", "--walltime", "00:05:00")


@pytest.fixture(scope="module")
def slurm_env(tmp_path_factory):
    """The environment in which sbatch and squeue talk to the test's own Slurm."""
    reason = install_slurm()
    if reason:
        pytest.skip(reason)
    with single_node_slurm(tmp_path_factory.mktemp("slurm")) as env:
        yield env


def final_positions(store: Store, run_id: str) -> np.ndarray:
    with h5py.File(store.run_dir(run_id) / "run.h5", "r") as h5:
        return h5["frames/positions"][-1]


def job_outputs(store: Store) -> list[str]:
    return sorted(p.name for p in (store.root / "slurm").glob("*.out"))


def test_campaign_on_slurm_jobs_matches_the_local_executor(tmp_path, slurm_env):
    local, cluster = Store(tmp_path / "local" / "store"), Store(tmp_path / "cluster" / "store")
    for store in (local, cluster):
        store.root.parent.mkdir()
        write_sweep(store.root.parent, repeats=4)
    campaign("run", local.root.parent / "t.yaml", "--workers", "2")
    campaign("run", "t.yaml", *SLURM_OPTIONS, "--jobs", "2", env=slurm_env, cwd=cluster.root.parent)
    assert status(cluster.root) == {"done": 4, "failed": 0, "pending": 0, "damaged": 0, "total": 4, "running": 0}
    assert cluster.done_runs() == local.done_runs()
    for run_id in local.done_runs():
        assert np.array_equal(final_positions(cluster, run_id), final_positions(local, run_id))
        timing = json.loads((cluster.run_dir(run_id) / "timing.json").read_text())
        assert timing["simulated_time"] == json.loads((local.run_dir(run_id) / "timing.json").read_text())[
            "simulated_time"]
    script = (cluster.root / "slurm" / "worker-job.sh").read_text()
    assert "#SBATCH --ntasks=1\n" in script and "#SBATCH -t 00:05:00\n" in script
    assert "export DUSTCAMPAIGN_DEADLINE=$(( $(date +%s) + 270 ))" in script  # 5 min less 10 %
    assert len(job_outputs(cluster)) == 2, "two jobs for four runs"
    queue = subprocess.run(["squeue", "-h", "-o", "%i %j"], env=slurm_env, capture_output=True, text=True)
    assert "dustcampaign" not in queue.stdout, "the jobs end with the campaign"


def test_a_job_lost_mid_run_is_replaced_and_its_run_carried_out(tmp_path, slurm_env):
    """scancel of the only job while its run is in the engine: the run goes back to the scheduler and
    a new job, submitted in its place, carries it out."""
    store = Store(tmp_path / "store")
    hung = tmp_path / "hung"  # the first collision run hangs, and leaves this file
    env = hanging_engine_env(tmp_path, slurm_env, DUSTCAMPAIGN_TEST_HANG_ONCE=str(hung),
                             DASK_DISTRIBUTED__DEPLOY__LOST_WORKER_TIMEOUT="1s")
    with campaign_in_background("run", write_sweep(tmp_path, repeats=1), *SLURM_OPTIONS, "--jobs", "1",
                                env=env) as run:
        wait_until(hung.exists, what="the first run in the engine")
        subprocess.run(["scancel", "--name", "dustcampaign"], env=slurm_env, check=True)
        _, stderr = run.communicate(timeout=120)
    assert run.returncode == 0, stderr
    (run_id,) = store.done_runs()
    assert json.loads((store.run_dir(run_id) / "timing.json").read_text())["simulated_time"] > 0
    assert len(job_outputs(store)) == 2, "the cancelled job and the one in its place"


def test_mpi_ranks_are_the_tasks_of_a_job(tmp_path, slurm_env):
    """Two ranks need two Slurm tasks: mpirun does not oversubscribe inside a job."""
    store = Store(tmp_path / "store")
    campaign("run", write_sweep(tmp_path, repeats=1), *SLURM_OPTIONS, "--jobs", "3", "--mpi-ranks", "2",
             env=slurm_env)
    (run_id,) = store.done_runs()
    assert json.loads((store.run_dir(run_id) / "timing.json").read_text())["mpi_ranks"] == 2
    assert "2 by 1 by 1 MPI processor grid" in (store.run_dir(run_id) / "log.liggghts").read_text()
    assert "#SBATCH --ntasks=2\n" in (store.root / "slurm" / "worker-job.sh").read_text()
    assert len(job_outputs(store)) == 1, "one job for one run, however many --jobs allows"


def test_a_job_slurm_rejects_is_one_clear_error(tmp_path, slurm_env):
    proc = campaign("run", write_sweep(tmp_path, repeats=1), *SLURM_OPTIONS, "--partition", "nosuch",
                    env=slurm_env, check=False)
    assert proc.returncode == 2
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("error: Slurm rejects the worker job ") and "invalid partition" in last.lower()
    assert "--partition" in last


def test_a_worker_that_cannot_start_is_one_clear_error(tmp_path, slurm_env):
    """A job whose worker exits at once (here dask-jobqueue starts it with /bin/false for Python, as a node
    without the package would fail) is an error naming the job's error file, not a wait for ever."""
    env = dict(slurm_env, DASK_JOBQUEUE__SLURM__PYTHON="/bin/false")
    proc = campaign("run", write_sweep(tmp_path, repeats=1), *SLURM_OPTIONS, env=env, check=False)
    assert proc.returncode == 2
    last = proc.stderr.strip().splitlines()[-1]
    assert "ended before its Dask worker reached the scheduler: see " in last
    err_file = last.split("see ", 1)[1].split(" (", 1)[0]
    assert err_file.startswith(str(tmp_path / "store" / "slurm" / "dustcampaign-")) and Path(err_file).is_file()
    assert status(tmp_path / "store") == {"done": 0, "failed": 0, "pending": 1, "damaged": 0, "total": 1, "running": 0}
