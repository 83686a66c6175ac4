"""Find and launch the LIGGGHTS engine (liggghts-dust, see `engine_build`) on a deck in a work directory.

Runs processes and reports exit code and log path; it never writes or parses decks
(decks.py renders them) and never interprets results (the analysis modules do).
"""

from __future__ import annotations

import ctypes
import functools
import os
import re
import resource
import shutil
import signal
import subprocess
from dataclasses import dataclass
from pathlib import Path

from ..errors import DustError
from .native import ENGINE_NAME, engine_dir


def engine_path() -> Path:
    """The dust engine binary, liggghts-dust in `engine_build.engine_dir()`."""
    path = engine_dir() / ENGINE_NAME
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise DustError(f"no engine at {path}: run `campaign engine build`")
    return path


def stock_engine_path() -> Path:
    """Debian's stock `liggghts` binary (built-in granular models only; used by benchmarks)."""
    found = shutil.which("liggghts")
    if not found:
        raise DustError("the stock `liggghts` binary is not on PATH: run `make setup` (apt package liggghts)")
    return Path(found)


@functools.lru_cache(maxsize=8)
def _version_of(path: str, mtime_ns: int) -> str:
    try:
        out = subprocess.run([path, "--dust-version"], capture_output=True, text=True, timeout=30)
    except OSError as exc:
        raise DustError(f"engine {path} cannot be started ({exc.strerror}): rebuild it with `campaign engine build`") from None
    match = re.match(r"liggghts-dust (\S+) \(LAMMPS core ([^)]*)\)", out.stdout.strip())
    if out.returncode != 0 or not match:
        raise DustError(f"engine {path} did not report its version: rebuild it with `campaign engine build`")
    try:
        deb = subprocess.run(
            ["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True, text=True, timeout=30
        ).stdout.strip()
    except OSError:
        deb = ""
    return f"liggghts-dust-{match.group(1)}+liggghts-{deb or 'unknown'}"


def engine_version(path: Path | None = None) -> str:
    """A string that changes whenever the contact-model sources or the Debian LIGGGHTS change.

    Example: 'liggghts-dust-b5e885bfcbb4+liggghts-3.8.0+repack1-1'. Used in run ids.
    """
    path = engine_path() if path is None else Path(path)
    return _version_of(str(path), path.stat().st_mtime_ns)


@dataclass(frozen=True)
class EngineRun:
    """What one engine launch left behind."""

    returncode: int
    log_path: Path
    screen_path: Path
    workdir: Path
    cpu_time: float = 0.0  # [s] user + system time of the engine's processes (all ranks, mpirun)

    @property
    def ok(self) -> bool:
        return self.returncode == 0 and first_error(self.log_path) is None


def first_error(log_path: Path) -> str | None:
    """The first 'ERROR' line LIGGGHTS wrote to a log (or screen) file, if any."""
    try:
        text = Path(log_path).read_text(errors="replace")
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("ERROR"):
            return line.strip()
    return None


def last_line(log_path: Path) -> str | None:
    """The last non-empty line of a log, if any (what the engine did when it stopped without an ERROR)."""
    try:
        lines = [line.strip() for line in Path(log_path).read_text(errors="replace").splitlines() if line.strip()]
    except OSError:
        return None
    return lines[-1] if lines else None


def describe_exit(returncode: int) -> str:
    """'exited with code 3', or 'was killed by signal SIGKILL (9)' for a negative code."""
    if returncode >= 0:
        return f"exited with code {returncode}"
    try:
        name = signal.Signals(-returncode).name
    except ValueError:
        name = "an unknown signal"
    return f"was killed by signal {name} ({-returncode})"


class EngineTimeout(DustError):
    """The engine did not finish within the time it was given, and was killed."""


_PR_SET_PDEATHSIG = 1
try:
    _PRCTL = ctypes.CDLL(None, use_errno=True).prctl if os.uname().sysname == "Linux" else None
except (OSError, AttributeError):
    _PRCTL = None


def _end_with_starter() -> None:
    """In the engine's process before it starts: the kernel sends it SIGTERM when the process that started
    it dies, so that a worker killed outright (kill -9, the out-of-memory killer) leaves no engine running."""
    _PRCTL(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def mpirun_prefix(ranks: int) -> list[str]:
    """The mpirun words for `ranks` ranks ([] for one rank: the binary runs MPI singleton).

    Inside a Slurm job mpirun places the ranks on the job's tasks, so it must not oversubscribe them."""
    if ranks < 1:
        raise DustError(f"ranks must be >= 1, got {ranks}")
    if ranks == 1:
        return []
    mpirun = shutil.which("mpirun")
    if not mpirun:
        raise DustError("mpirun is not on PATH: run `make setup` (apt package openmpi-bin)")
    words = [mpirun] if "SLURM_JOB_ID" in os.environ else [mpirun, "--oversubscribe"]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        words.append("--allow-run-as-root")
    return words + ["-np", str(ranks)]


def run_deck(
    deck: str | Path,
    workdir: str | Path,
    ranks: int = 1,
    *,
    deck_name: str = "in.deck",
    log_name: str = "log.liggghts",
    screen_name: str = "screen.txt",
    niceness: int = 0,
    timeout: float | None = None,
    engine: Path | None = None,
) -> EngineRun:
    """Run one deck in `workdir` on `ranks` MPI ranks and wait for it.

    `deck` is the deck text, or a Path to an existing deck file. Relative paths inside the
    deck resolve against `workdir`. Returns the exit code and where the log went; the
    caller decides what a failure means (see `first_error`).
    """
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    if isinstance(deck, Path):
        deck_path = deck.resolve()
    else:
        deck_path = workdir / deck_name
        deck_path.write_text(deck)
    binary = engine_path() if engine is None else Path(engine)
    log_path = workdir / log_name
    screen_path = workdir / screen_name
    cmd = mpirun_prefix(ranks) + [str(binary), "-in", str(deck_path), "-log", log_name, "-echo", "log",
                                  "-screen", screen_name]
    if niceness:
        cmd = ["nice", "-n", str(int(niceness))] + cmd
    env = dict(os.environ)
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")  # containers without CMA
    env.setdefault("OMP_NUM_THREADS", "1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    try:
        proc = subprocess.run(cmd, cwd=workdir, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True, timeout=timeout, preexec_fn=_end_with_starter if _PRCTL else None)
    except subprocess.TimeoutExpired:
        raise EngineTimeout(f"engine run in {workdir} exceeded {timeout} s (deck {deck_path})") from None
    except OSError as exc:
        raise DustError(f"cannot start the engine {binary} ({exc.strerror}): rebuild it with `campaign engine build`") from None
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # the CPU time of the children that ended meanwhile: the engine, or mpirun and its ranks (a pool worker
    # runs one engine at a time), which oversubscribed cores do not inflate as they do wall time
    cpu_time = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if proc.stderr:
        (workdir / "stderr.txt").write_text(proc.stderr)
    return EngineRun(proc.returncode, log_path, screen_path, workdir, cpu_time)
