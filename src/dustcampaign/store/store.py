"""The content-addressed run store: STORE/runs/<run-id>/ with spec, deck, log and run.h5.

A run directory appears under its final name only by an atomic rename, so a crash never
leaves a half run that looks complete. A finished run's spec.json records the size and digest of
each of its files (integrity.py); a run whose files no longer match is damaged, and is run again.
The campaign's state is read from here, never kept elsewhere.
"""

from __future__ import annotations

import json
import os
import re
import shutil
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import DustError
from ..io.atomic import write_json_atomic
from .integrity import file_damage, json_digest, seal
from .runlock import HOST, RunLock, pid_alive

RUN_FILE = "run.h5"
SPEC_FILE = "spec.json"
FAILURE_FILE = "failure.json"
DECK_FILE = "collision.lmp"
LOG_FILE = "log.liggghts"
TMP_PREFIX = ".tmp-"
LOCK_PREFIX = ".lock-"
FILES_KEY = "files"  # in spec.json: {file name: {bytes, mtime_ns, sha256}} of a finished run
RECORD_KEY = "record_sha256"  # in spec.json: json_digest of its run id, spec and versions
# a campaign's name is a file name in the store and a directory of `campaign figures`: no path, not hidden
CAMPAIGN_NAME_PATTERN = r"[A-Za-z0-9][A-Za-z0-9_.\-]{0,99}"
# folders of a records directory beside its campaigns' (`campaign report`, `campaign table --records`)
RESERVED_NAMES = {"report": "report figures", "tables": "tables"}
RUN_ID_PATTERN = r"[0-9a-f]{16}"  # a run id: the first 16 hex digits of a SHA-256 (sweep.RunSpec.run_id)


def campaign_name_problem(name: str) -> str | None:
    """Why `name` cannot name a campaign (it names a file in the store and a directory of figures)."""
    if name in RESERVED_NAMES:
        return (f"{name!r} is not a campaign name: a records folder keeps its own {RESERVED_NAMES[name]} in "
                f"RECORDS/{name}/; choose another name")
    if re.fullmatch(CAMPAIGN_NAME_PATTERN, name):
        return None
    return (f"{name!r} is not a campaign name: use ASCII letters (A-Z, a-z), digits and '_', '-' or '.' (not "
            "first), at most 100 characters")


def is_run_id(text: object) -> bool:
    """Whether `text` can be a run id (and so names a run directory in the store, a record file)."""
    return isinstance(text, str) and re.fullmatch(RUN_ID_PATTERN, text) is not None


STATES = ("done", "failed", "pending", "damaged")


@dataclass(frozen=True)
class RunState:
    run_id: str
    state: str  # one of STATES
    reason: str = ""  # why a run is damaged


def damage(states: Iterable) -> dict[str, str]:
    """Run id -> why it is damaged, for each damaged one among `states` (a store's RunState, a record's
    RecordState; None for a run with nothing to look at)."""
    return {state.run_id: state.reason for state in states if state is not None and state.state == "damaged"}


class Store:
    """A directory of runs and cached aggregates; a run source (source.py) of its campaigns."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.where = str(root)  # as given: messages name it so

    @property
    def runs_dir(self) -> Path:
        return self.root / "runs"

    @property
    def aggregates_dir(self) -> Path:
        return self.root / "aggregates"

    @property
    def campaigns_dir(self) -> Path:
        return self.root / "campaigns"


    def create(self) -> None:
        for d in (self.runs_dir, self.aggregates_dir, self.campaigns_dir):
            d.mkdir(parents=True, exist_ok=True)

    def run_dir(self, run_id: str) -> Path:
        return self.runs_dir / run_id

    def lock(self, run_id: str) -> RunLock:
        """The lock a worker holds while it carries out run `run_id` (runlock.py)."""
        return RunLock(self.runs_dir / f"{LOCK_PREFIX}{run_id}")

    # ---- state -------------------------------------------------------------
    def inspect(self, run_id: str) -> RunState:
        """The run's state from its directory; a finished run's files are checked against its record
        (sizes, and digests of any file modified since; run.h5's layout)."""
        d = self.run_dir(run_id)
        if (d / RUN_FILE).exists():
            reason = run_damage(d, full=False)
            return RunState(run_id, "damaged", reason) if reason else RunState(run_id, "done")
        if (d / FAILURE_FILE).is_file():
            return RunState(run_id, "failed")
        if d.is_dir():
            return RunState(run_id, "damaged", f"{RUN_FILE} and {FAILURE_FILE} are both missing")
        return RunState(run_id, "pending")

    def state(self, run_id: str) -> str:
        return self.inspect(run_id).state

    def failure(self, run_id: str) -> dict:
        """The failure record of a failed run (a placeholder if the record itself is unreadable)."""
        path = self.run_dir(run_id) / FAILURE_FILE
        try:
            failure = json.loads(path.read_text())
            if isinstance(failure, dict) and isinstance(failure.get("message"), str):
                return failure
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            pass
        return {"run_id": run_id, "exit_code": None, "message": f"{path} is unreadable", "log_tail": []}

    def done_runs(self) -> list[str]:
        if not self.runs_dir.is_dir():
            return []
        return sorted(p.name for p in self.runs_dir.iterdir()
                      if not p.name.startswith(".") and self.state(p.name) == "done")

    # ---- atomic run directories ----------------------------------------------
    def scratch_dir(self, run_id: str) -> Path:
        """A fresh private working directory for one attempt at a run."""
        d = self.runs_dir / f"{TMP_PREFIX}{run_id}-{HOST}-{os.getpid()}"
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
        return d

    def commit(self, scratch: Path, run_id: str) -> Path:
        """Move a finished (or failed) scratch directory to its final name in one rename. A finished
        one (it holds run.h5) is checked first and its files' digests recorded in its spec.json."""
        if (scratch / RUN_FILE).exists():
            spec_path = scratch / SPEC_FILE
            record = json.loads(spec_path.read_text())
            record[FILES_KEY] = seal(scratch, RUN_FILE, exclude=(SPEC_FILE,))
            record[RECORD_KEY] = _record_digest(record)
            write_json_atomic(spec_path, record)
        final = self.run_dir(run_id)
        if final.exists():  # an earlier failure (or a damaged run) being retried
            if self.state(run_id) == "done":
                shutil.rmtree(scratch)
                return final
            shutil.rmtree(final)
        os.replace(scratch, final)
        return final

    def running(self, run_ids: Iterable[str]) -> int:
        """How many of run_ids a process holds the lock of now: on this host a live one; on another
        host any (only that host can tell whether its process still lives)."""
        if not self.runs_dir.is_dir():
            return 0
        owners = [self.lock(run_id).holder() for run_id in set(run_ids)]
        return sum(owner is not None and owner.alive for owner in owners)

    def clean_stale_scratch(self) -> int:
        """Remove scratch directories of processes on this host that no longer live; never another
        host's, whose processes may be running them on a shared file system."""
        if not self.runs_dir.is_dir():
            return 0
        removed = 0
        for d in self.runs_dir.glob(f"{TMP_PREFIX}*"):
            _run_id, _, owner = d.name[len(TMP_PREFIX):].partition("-")  # "<run-id>-<host>-<pid>"
            host, _, pid = owner.rpartition("-")
            if host == HOST and pid.isdigit() and not pid_alive(int(pid)):
                shutil.rmtree(d, ignore_errors=True)
                removed += 1
        return removed

    # ---- campaigns -----------------------------------------------------------
    def manifest_path(self, name: str) -> Path:
        return self.campaigns_dir / f"{name}.json"

    def record_campaign(self, name: str, run_ids: Iterable[str], sweep_text: str, sweep_path: Path) -> None:
        """Remember which runs a sweep expanded to (the list, not their state). A campaign of the same
        name from another sweep file is refused: it would replace that campaign's runs in the store."""
        self.create()
        sweep_path = str(Path(sweep_path).resolve())
        path = self.manifest_path(name)
        if path.exists():
            try:
                recorded = self.manifest(name).get("sweep_path", sweep_path)
            except DustError:
                recorded = sweep_path  # a damaged manifest is rewritten
            if recorded != sweep_path:
                raise DustError(f"{sweep_path}: key 'name': campaign {name!r} is already recorded in {self.root} "
                                f"from {recorded}; give this sweep another name or another store (or delete {path} "
                                "if that file was moved here)")
        manifest = {"name": name, "run_ids": list(run_ids), "sweep": sweep_text, "sweep_path": sweep_path}
        write_json_atomic(path, manifest)

    def manifest(self, name: str) -> dict:
        """Campaign `name`'s manifest; DustError if it is missing or damaged."""
        if campaign_name_problem(name):
            raise DustError(f"{self.root}: {campaign_name_problem(name)}")
        path = self.manifest_path(name)
        try:
            manifest = json.loads(path.read_text())
        except FileNotFoundError:
            known = ", ".join(self.campaign_names()) or "none"
            raise DustError(f"{self.root}: no campaign {name!r} in this store (recorded: {known})") from None
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise DustError(f"{path}: damaged campaign record ({exc}); `campaign run` of its sweep "
                            "writes it again") from None
        ids = manifest.get("run_ids") if isinstance(manifest, dict) else None
        if not (isinstance(ids, list) and all(isinstance(i, str) and i.isalnum() for i in ids)):
            raise DustError(f"{path}: damaged campaign record (no list of run ids); `campaign run` of its sweep "
                            "writes it again")
        return manifest

    def campaign_names(self) -> list[str]:
        """Names of the campaigns recorded in this store, sorted (files that cannot be one are ignored)."""
        if not self.campaigns_dir.is_dir():
            return []
        return sorted(p.stem for p in self.campaigns_dir.glob("*.json") if not campaign_name_problem(p.stem))

    def campaign_run_ids(self, name: str | None = None) -> list[str]:
        """The runs campaign `name` expanded to (default: of every readable campaign), without repeats."""
        names = self.campaign_names() if name is None else [name]
        ids: list[str] = []
        for campaign in names:
            try:
                ids.extend(self.manifest(campaign)["run_ids"])
            except DustError:
                if name is not None:
                    raise
        return list(dict.fromkeys(ids))

    def damaged_campaigns(self) -> dict[str, str]:
        """Campaign name -> why its manifest cannot be read, for every unreadable one."""
        problems = {}
        for name in self.campaign_names():
            try:
                self.manifest(name)
            except DustError as exc:
                problems[name] = str(exc)
        return problems

    def status(self, run_ids: Iterable[str] | None = None) -> dict[str, int]:
        """Counts of done / failed / pending / damaged runs among `run_ids` (default: every recorded
        campaign), their total, and how many of them are running now."""
        if run_ids is None:
            if not self.root.is_dir():
                raise DustError(f"{self.root}: no store here (run `campaign run SWEEP` first)")
            run_ids = self.campaign_run_ids()
        run_ids = list(dict.fromkeys(run_ids))
        counts = dict.fromkeys(STATES, 0)
        for run_id in run_ids:
            counts[self.state(run_id)] += 1
        counts["total"] = len(run_ids)
        counts["running"] = self.running(run_ids)
        return counts

    def damaged(self, run_ids: Iterable[str] | None = None) -> dict[str, str]:
        """Run id -> why it is damaged, for each damaged run among run_ids (default: of every readable
        campaign; none without a store)."""
        if run_ids is None:
            run_ids = self.campaign_run_ids() if self.root.is_dir() else []
        return damage(self.inspect(run_id) for run_id in dict.fromkeys(run_ids))

    # ---- as a run source (source.py) ------------------------------------------
    def places(self) -> list[str]:
        return [self.where]

    def export(self, name: str) -> None:
        """Nothing: a store keeps its runs where they ran."""

    def notes(self) -> list[str]:
        """What `campaign status` cannot count: the campaigns whose manifest is unreadable."""
        return [f"{problem}; its runs are not counted" for problem in self.damaged_campaigns().values()]


def verify_run_dir(path: Path) -> None:
    """DustError unless every file of the finished run in `path` (a run directory, or a file in one)
    has the digest recorded when it was committed; a failed run is one, said to be failed. A directory
    without spec.json (a run.h5 made outside a store) has no record to check."""
    run_dir = path if path.is_dir() else path.parent
    if (run_dir / FAILURE_FILE).is_file() and not (run_dir / RUN_FILE).exists():
        message = Store(run_dir.parent.parent).failure(run_dir.name)["message"]  # STORE/runs/<id>
        raise DustError(f"{run_dir}: a failed run, with no {RUN_FILE} ({(message.splitlines() or ['no message'])[0]}); "
                        "`campaign run SWEEP --retry-failed` runs it again")
    if (run_dir / SPEC_FILE).exists():
        reason = run_damage(run_dir, full=True)
        if reason:
            raise DustError(f"{run_dir}: damaged run ({reason}); `campaign run SWEEP` runs it again")


def run_damage(run_dir: Path, full: bool) -> str | None:
    """Why the finished run in run_dir is not what was committed, or None if it is. `full` compares
    every file's digest; otherwise only those of files whose size or time changed since."""
    try:
        record = json.loads((run_dir / SPEC_FILE).read_text())
    except FileNotFoundError:
        return f"{SPEC_FILE} is missing"
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        return f"{SPEC_FILE} is unreadable ({exc})"
    files = record.get(FILES_KEY) if isinstance(record, dict) else None
    if not isinstance(files, dict) or RUN_FILE not in files:
        return f"{SPEC_FILE} records no digest of its files (committed by an older dustcampaign)"
    if record.get(RECORD_KEY) != _record_digest(record):
        return f"{SPEC_FILE} differs from what was committed (its spec or versions)"
    return file_damage(run_dir, files, RUN_FILE, full=full)


def _record_digest(record: dict) -> str:
    return json_digest({key: record.get(key) for key in ("run_id", "spec", "versions")})
