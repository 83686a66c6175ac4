"""The Slurm jobs of a campaign: a dask_jobqueue.SLURMCluster whose every job is one Dask worker.

A job asks for `mpi_ranks` tasks of one core each, and its worker carries out one run at a time, the
engine launched with mpirun on the job's tasks. The job script exports the job's deadline (its
walltime less a margin) for the run to stop by and be recorded as failed before Slurm kills the job.
Only the cluster is made, and its jobs watched for workers that never start, here; executors.py
schedules the runs on it.
"""

from __future__ import annotations

import getpass
import shutil
import subprocess
import time
from pathlib import Path

from ..errors import DustError
from .deadline import DEADLINE_ENV
from .sweep import Cluster

JOB_SCRIPT = "worker-job.sh"
JOB_NAME = "dustcampaign"
JOB_CHECK_SECONDS = 5.0  # how often squeue is asked whether jobs whose worker has not come yet still exist


def deadline_margin(walltime_seconds: int) -> float:
    """Seconds before the walltime at which a run is stopped: time to record it before Slurm's kill."""
    return min(60.0, 0.1 * walltime_seconds)


def slurm_cluster(options: Cluster, log_dir: Path):
    """A SLURMCluster (no job submitted yet) for `options`; its job script is checked with
    `sbatch --test-only` first, so a job Slurm would reject is one clear error, not a silent wait."""
    try:
        from dask_jobqueue import SLURMCluster
    except ImportError:
        raise DustError("--executor slurm needs dask-jobqueue: pip install 'dustcampaign[slurm]'") from None
    if shutil.which("sbatch") is None:
        raise DustError("--executor slurm needs Slurm's sbatch on PATH: run `campaign run` on the cluster's "
                        "login node (or use --executor local)")
    log_dir.mkdir(parents=True, exist_ok=True)
    run_seconds = int(options.walltime_seconds - deadline_margin(options.walltime_seconds))
    cluster = SLURMCluster(
        cores=1,  # one run at a time; its MPI ranks are the job's tasks
        processes=1,
        memory=options.memory,
        walltime=options.walltime,
        queue=options.partition,
        job_name=JOB_NAME,
        log_directory=str(log_dir),
        job_directives_skip=["-n 1"],  # dask-jobqueue's one task: --ntasks below instead
        job_extra_directives=[f"--ntasks={options.mpi_ranks}"],
        job_script_prologue=[f"export {DEADLINE_ENV}=$(( $(date +%s) + {run_seconds} ))"],
        scheduler_options={"dashboard_address": ":0"},  # a free port: login nodes are shared
    )
    try:
        check_job_script(cluster.job_script(), log_dir / JOB_SCRIPT)
    except BaseException:
        cluster.close()
        raise
    return cluster


def check_job_script(script: str, path: Path) -> None:
    """Write the worker's job script to `path` and ask Slurm whether it would take it."""
    path.write_text(script)
    proc = subprocess.run(["sbatch", "--test-only", str(path)], capture_output=True, text=True, timeout=60)
    if proc.returncode != 0:
        reason = (proc.stderr.strip().splitlines() or ["no reason given"])[-1]
        raise DustError(f"Slurm rejects the worker job {path} ({reason}): fix --partition, --walltime, --memory "
                        "or --mpi-ranks (or the sweep's cluster: block)")


class JobWatch:
    """Notices a job Slurm no longer has whose worker never reached the scheduler: a worker that could
    not start (no such Python on the node, dustcampaign not installed there), which would otherwise
    leave the campaign waiting for ever."""

    def __init__(self, cluster, log_dir: Path) -> None:
        self.cluster = cluster
        self.log_dir = log_dir
        self.connected: set[str] = set()  # workers that reached the scheduler, still there or not
        self.next_check = time.monotonic() + JOB_CHECK_SECONDS

    def check(self) -> None:
        """Raise a DustError naming the job's error file if such a job exists (squeue at most every
        JOB_CHECK_SECONDS)."""
        self.connected |= {w["name"] for w in self.cluster.scheduler_info.get("workers", {}).values()}
        if time.monotonic() < self.next_check:
            return
        self.next_check = time.monotonic() + JOB_CHECK_SECONDS
        waiting = {job.job_id for name, job in self.cluster.workers.items()
                   if name not in self.connected and job.job_id}
        if not waiting:
            return
        squeue = subprocess.run(["squeue", "-h", "-o", "%i", "-u", getpass.getuser()], capture_output=True,
                                text=True, timeout=60)
        if squeue.returncode != 0:  # slurmctld busy: look again next time
            return
        gone = sorted(waiting - set(squeue.stdout.split()))
        if gone:
            raise DustError(f"Slurm job {gone[0]} ended before its Dask worker reached the scheduler: see "
                            f"{self.log_dir / f'{JOB_NAME}-{gone[0]}.err'} (the nodes need the Python that runs "
                            "`campaign`, with dustcampaign installed)")
