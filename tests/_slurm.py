"""A single-node Slurm for the tests: Debian's munge, slurmctld and slurmd started by hand in a folder.

Nothing is installed system-wide beyond the Debian packages, and nothing outside the folder is written:
munged listens on a socket there, the daemons keep their state, spool and logs there, and every daemon
started here is stopped when the context ends, even on failure.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

PACKAGES = ("slurmctld", "slurmd", "slurm-client", "munge")
COMMANDS = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo")
SBIN = ("/usr/sbin", "/sbin")


def missing_commands() -> list[str]:
    path = os.pathsep.join([os.environ.get("PATH", ""), *SBIN])
    return [c for c in COMMANDS if shutil.which(c, path=path) is None]


def install_slurm() -> str | None:
    """Install the Debian packages when missing; return why Slurm cannot be started here, or None."""
    if os.geteuid() != 0:
        return "a single-node Slurm needs root: slurmd runs as root, and apt-get installs the packages"
    if not missing_commands():
        return None
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    install = ["apt-get", "install", "-y", "-qq", "--no-install-recommends", *PACKAGES]
    if subprocess.run(install, env=env, capture_output=True, timeout=900).returncode != 0:  # stale package lists
        subprocess.run(["apt-get", "update", "-qq"], check=True, env=env, capture_output=True, timeout=600)
        subprocess.run(install, check=True, env=env, capture_output=True, timeout=900)
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _real_memory_mb() -> int:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal:"):
            return int(int(line.split()[1]) / 1024 * 0.8)
    raise RuntimeError("no MemTotal in /proc/meminfo")


SLURM_CONF = """\
ClusterName=dusttest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={munge_socket}
StateSaveLocation={root}/state
SlurmdSpoolDir={root}/spool
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
SlurmctldLogFile={root}/slurmctld.log
SlurmdLogFile={root}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
MailProg=/bin/true
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=2
MinJobAge=60
NodeName=localhost NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mb} State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
"""


@contextlib.contextmanager
def single_node_slurm(root: Path, timeout: float = 30.0) -> Iterator[dict[str, str]]:
    """Start munged, slurmctld and `slurmd -N localhost` under `root`; yield the environment that points
    sbatch/squeue at them (SLURM_CONF); stop every daemon on exit."""
    root.mkdir(parents=True, exist_ok=True)
    for d in ("state", "spool", "munge"):
        (root / d).mkdir(exist_ok=True)
    os.chmod(root / "munge", 0o700)
    key = root / "munge" / "munge.key"
    key.write_bytes(os.urandom(1024))
    os.chmod(key, 0o600)
    munge_socket = root / "munge" / "munge.socket"
    conf = root / "slurm.conf"
    conf.write_text(SLURM_CONF.format(root=root, munge_socket=munge_socket, ctld_port=_free_port(),
                                      slurmd_port=_free_port(), cpus=os.cpu_count() or 1,
                                      memory_mb=_real_memory_mb()))
    env = dict(os.environ, SLURM_CONF=str(conf), PATH=os.pathsep.join([os.environ.get("PATH", ""), *SBIN]))
    daemons: list[subprocess.Popen] = []

    def start(*cmd: str, log: str) -> None:
        out = open(root / log, "ab")  # the daemon keeps its own copy of the descriptor
        daemons.append(subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT,
                                        start_new_session=True))
        out.close()

    try:
        start("munged", "--foreground", "--force", f"--key-file={key}", f"--socket={munge_socket}",
              f"--pid-file={root / 'munge' / 'munged.pid'}", f"--seed-file={root / 'munge' / 'munge.seed'}",
              f"--log-file={root / 'munge' / 'munged.log'}", log="munged.out")
        _wait_for(lambda: munge_socket.exists(), timeout, "munged", root / "munged.out")
        start("slurmctld", "-D", "-i", "-f", str(conf), log="slurmctld.out")
        start("slurmd", "-D", "-N", "localhost", "-f", str(conf), log="slurmd.out")
        _wait_for(lambda: _node_idle(env), timeout, "slurmd (node localhost idle)", root / "slurmd.log")
        yield env
    finally:
        for proc in reversed(daemons):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, 15)
        for proc in reversed(daemons):
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, 9)
                proc.wait()


def _node_idle(env: dict[str, str]) -> bool:
    out = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], env=env, capture_output=True, text=True, timeout=10)
    return out.returncode == 0 and out.stdout.strip() == "idle"


def _wait_for(ready, timeout: float, what: str, log: Path) -> None:
    deadline = time.monotonic() + timeout
    while not ready():
        if time.monotonic() > deadline:
            tail = log.read_text(errors="replace")[-2000:] if log.is_file() else "(no log)"
            raise RuntimeError(f"{what} did not come up in {timeout:g} s; log {log}:\n{tail}")
        time.sleep(0.1)
