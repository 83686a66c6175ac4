"""Run records: the compact results of a finished run, small enough to keep in the repository.

A campaign's records live in `RECORDS/<campaign>/`: `campaign.json` (the sweep and the run ids it
expanded to) and `runs/<run-id>.json.gz`, one gzipped JSON file per run, at most 100 kB (and
`frames/<run-id>.h5`, the frames of the run the paper's Figs. 2-5 show: frames.py). One file a
run lets parts of a campaign, run on different machines and days, be merged by copying files; its
name is the run id, the hash of the run's spec and versions; JSON is read by any language.

A record holds `{"format", "format_version", "sha256", "record"}`; `sha256` is the digest of
`record` as canonical JSON (integrity.json_digest), checked whenever a record is read: a record
that does not match, cannot be read (or takes more than MAX_RECORD_JSON_BYTES decompressed), or does
not hold the fields of a record (record_fields.py) is damaged and is never trusted. Campaigns share
runs of one spec: each campaign's folder holds a record of every run of it, and `export` counts only
those as kept (a campaign's folder holds runs of one sweep: settings.py). `record` holds:

- `run_id`, `campaign`, `spec` (the run's fully resolved spec), `versions` (package and engine),
  `timing` (the run's timing.json);
- `summary`: the run's analysis (analysis.summary.analyze_run via summaries.run_summary: final X, N_s, N1,
  N2, fragment sizes at the end, the Table 1 balance, closure) at full precision, so the campaign
  table from records is the table from the store;
- `series`: X, N_s, N1, N2, fragment count, E_kin, E_rot, E_kin_rel at every frame (the dump cadence);
- `thermo`: every thermo column of the engine (time, energies, the work of each channel, fragment
  count) at the thermo cadence, `thermo_stride` lines apart: 1 (every line) unless the record would
  exceed 100 kB, in which case the smallest power of two that fits. The last line is always kept.
  Measured: a run of the paper's protocol (60 us, thermo every 10 ns: 6001 lines; N = 200, 20 m/s)
  keeps every line in 63 kB; the smoke runs (4 us, 401 lines) take 15-18 kB.

Series are rounded to 6 significant digits (a relative error of at most 5e-6); `summary` is exact.
"""

from __future__ import annotations

import gzip
import io
import json
import math
import zlib
from dataclasses import dataclass
from pathlib import Path

from ..errors import DustError
from ..io.atomic import gzipped_json, write_bytes_atomic, write_json_atomic
from ..io.runfile import RunFile
from .frames import export_excerpt
from .integrity import json_digest
from .record_fields import record_problem
from .settings import settings_difference
from .store import RUN_FILE, SPEC_FILE, Store, campaign_name_problem, damage, is_run_id, verify_run_dir
from .summaries import run_summary

RECORD_FORMAT = "dustcampaign-run-record"
RECORD_VERSION = 1
RECORD_SUFFIX = ".json.gz"
MANIFEST_FILE = "campaign.json"
MAX_RECORD_BYTES = 100_000
MAX_RECORD_JSON_BYTES = 100 * MAX_RECORD_BYTES  # decompressed; the paper's records take at most 0.6 MB
SIGNIFICANT_DIGITS = 6
THERMO_LEFT_OUT = ("Step", "n_atoms")  # time says when; the atom count is the spec's (RunFile names Atoms so)
TIMING_FILE = "timing.json"


class DamagedRecord(DustError):
    """A record file that cannot be read or does not match its digest."""


def _round(values: list, digits: int = SIGNIFICANT_DIGITS) -> list:
    return [None if v is None or not math.isfinite(v) else float(f"{v:.{digits}g}") for v in values]


def _every(values: list, stride: int) -> list:
    """values[::stride], and the last one always."""
    kept = values[::stride]
    if values and (len(values) - 1) % stride:
        kept.append(values[-1])
    return kept


# ---------------------------------------------------------------------------
# writing
# ---------------------------------------------------------------------------
def build_record(store: Store, run_id: str, campaign: str) -> dict:
    """The record of done run `run_id` of `campaign`, read from its files once every one of them is
    verified against its digest (whether or not its summary is cached)."""
    run_dir = store.run_dir(run_id)
    verify_run_dir(run_dir)
    summary = run_summary(store, run_id)
    committed = json.loads((run_dir / SPEC_FILE).read_text())
    with RunFile(run_dir / RUN_FILE) as rf:
        thermo = {name: values.tolist() for name, values in rf.thermo().items() if name not in THERMO_LEFT_OUT}
    try:
        timing = json.loads((run_dir / TIMING_FILE).read_text())
    except (OSError, ValueError):
        timing = None
    series = summary["series"]
    return {
        "run_id": run_id,
        "campaign": campaign,
        "spec": committed["spec"],
        "versions": committed["versions"],
        "timing": timing,
        "summary": {key: value for key, value in summary.items() if key not in ("series", "run")},
        "series": {key: _round(values) for key, values in series.items()},
        "thermo_full": {name: _round(values) for name, values in thermo.items()},
    }


def _sized(record: dict) -> tuple[dict, bytes]:
    """The record at the smallest thermo stride that fits MAX_RECORD_BYTES (and MAX_RECORD_JSON_BYTES once
    decompressed, as read_record takes it), and its file's bytes."""
    full = record.pop("thermo_full")
    rows = max((len(v) for v in full.values()), default=0)
    stride = 1
    while True:
        record["thermo_stride"] = stride
        record["thermo"] = {name: _every(values, stride) for name, values in full.items()}
        data = _envelope(record)
        blob = gzipped_json(data)
        if len(blob) <= MAX_RECORD_BYTES and len(gzip.decompress(blob)) <= MAX_RECORD_JSON_BYTES:
            return data, blob
        if stride >= rows:
            raise DustError(f"run {record['run_id']}: its record takes {len(blob)} bytes even without its "
                            f"thermo series, more than {MAX_RECORD_BYTES}")
        stride *= 2


def _envelope(record: dict) -> dict:
    return {"format": RECORD_FORMAT, "format_version": RECORD_VERSION, "sha256": json_digest(record),
            "record": record}


def record_path(records_dir: Path, campaign: str, run_id: str) -> Path:
    return Path(records_dir) / campaign / "runs" / f"{run_id}{RECORD_SUFFIX}"


def write_record(store: Store, run_id: str, campaign: str, records_dir: Path) -> Path:
    """Write the record of done run `run_id` atomically; return its path."""
    _, blob = _sized(build_record(store, run_id, campaign))
    return write_bytes_atomic(record_path(records_dir, campaign, run_id), blob)


def write_manifest(records_dir: Path, manifest: dict) -> None:
    """RECORDS/<campaign>/campaign.json: the campaign's name, sweep and run ids (not where it ran)."""
    kept = {key: manifest[key] for key in ("name", "run_ids", "sweep") if key in manifest}
    write_json_atomic(Path(records_dir) / kept["name"] / MANIFEST_FILE, kept)


# ---------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------
def read_record(path: Path) -> dict:
    """The record in `path` (its `record` part); DamagedRecord unless it reads, matches its digest and
    holds the fields of a run record (record_fields.py)."""
    path = Path(path)
    if not is_run_id(path.name.removesuffix(RECORD_SUFFIX)):
        raise DamagedRecord(f"{path}: not a run record's file name (<run id>{RECORD_SUFFIX})")
    try:
        data = json.loads(_decompressed(path.read_bytes(), MAX_RECORD_JSON_BYTES))
    except FileNotFoundError:
        raise DamagedRecord(f"{path}: no such record") from None
    except RecursionError:
        raise DamagedRecord(f"{path}: damaged run record, unreadable (JSON nested too deep)") from None
    except (OSError, EOFError, zlib.error, UnicodeDecodeError, ValueError) as exc:
        raise DamagedRecord(f"{path}: damaged run record, unreadable ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != RECORD_FORMAT:
        raise DamagedRecord(f"{path}: not a dustcampaign run record")
    if data.get("format_version") != RECORD_VERSION:
        raise DamagedRecord(f"{path}: run record of format version {data.get('format_version')}, "
                            f"this dustcampaign reads {RECORD_VERSION}")
    record = data.get("record")
    if not isinstance(record, dict) or data.get("sha256") != _digest(record):
        raise DamagedRecord(f"{path}: damaged run record (its content does not match its SHA-256)")
    if f"{record.get('run_id')}{RECORD_SUFFIX}" != path.name:
        raise DamagedRecord(f"{path}: holds the record of run {record.get('run_id')}, not of its file name")
    problem = record_problem(record)
    if problem:
        raise DamagedRecord(f"{path}: damaged run record ({problem})")
    return record


def _digest(record: dict) -> str | None:
    try:
        return json_digest(record)
    except RecursionError:  # nested deeper than JSON is written back
        return None


def _decompressed(blob: bytes, limit: int) -> bytes:
    """The gunzipped `blob`; ValueError if it holds more than `limit` bytes (read no further than that)."""
    with gzip.GzipFile(fileobj=io.BytesIO(blob)) as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"more than {limit} bytes once decompressed")
    return data


@dataclass(frozen=True)
class RecordState:
    run_id: str
    state: str  # "done" (a valid record) or "damaged"
    reason: str = ""
    path: Path | None = None
    spec: dict | None = None  # a valid record's


class Records:
    """A directory of campaigns' records (RECORDS/<campaign>/runs/*.json.gz); a run source (source.py) of
    its campaigns."""

    held = "run records"  # what a campaign without any has none of (`campaign figures`)

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.where = str(root)  # as given: messages name it so
        self._states: dict[tuple[str, str | None], RecordState | None] = {}
        self._paths: dict[str, dict[str, Path]] = {}

    def campaign_names(self) -> list[str]:
        """The campaigns here: the folders with a campaign.json or runs/ named as a campaign may be."""
        return sorted(name for name in self._campaign_folders() if not campaign_name_problem(name))

    def misnamed(self) -> dict[str, str]:
        """Folder -> why it cannot be a campaign's, for each other folder that looks like one (not read)."""
        return {name: campaign_name_problem(name) for name in sorted(self._campaign_folders())
                if campaign_name_problem(name)}

    def _campaign_folders(self) -> list[str]:
        if not self.root.is_dir():
            return []
        return [p.name for p in self.root.iterdir() if (p / MANIFEST_FILE).is_file() or (p / "runs").is_dir()]

    def manifest(self, name: str) -> dict | None:
        """Campaign `name`'s campaign.json; None if it has none or it is damaged (manifest_problem)."""
        return self._manifest(name)[0]

    def manifest_problem(self, name: str) -> str | None:
        """Why campaign `name`'s campaign.json cannot be read, or None."""
        return self._manifest(name)[1]

    def _manifest(self, name: str) -> tuple[dict | None, str | None]:
        path = self.root / name / MANIFEST_FILE
        try:
            manifest = json.loads(path.read_text())
        except FileNotFoundError:
            return None, None
        except RecursionError:
            return None, f"{path}: damaged campaign record (JSON nested too deep)"
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            return None, f"{path}: damaged campaign record ({exc})"
        ids = manifest.get("run_ids") if isinstance(manifest, dict) else None
        if not isinstance(ids, list):
            return None, f"{path}: damaged campaign record (no list of run ids)"
        wrong = [run_id for run_id in ids if not is_run_id(run_id)]
        if wrong:
            return None, f"{path}: damaged campaign record ({repr(wrong[0])[:60]} is not a run id)"
        return manifest, None

    def damaged_manifests(self) -> dict[str, str]:
        """Campaign name -> why its campaign.json cannot be read, for each damaged one."""
        found = {name: self.manifest_problem(name) for name in self.campaign_names()}
        return {name: problem for name, problem in found.items() if problem}

    def paths(self, name: str) -> dict[str, Path]:
        """Run id -> record file of campaign `name` (as the directory was when first asked)."""
        if name not in self._paths:
            runs = self.root / name / "runs"
            found = sorted(runs.glob(f"*{RECORD_SUFFIX}")) if runs.is_dir() else []
            self._paths[name] = {p.name[:-len(RECORD_SUFFIX)]: p for p in found if not p.name.startswith(".")}
        return self._paths[name]

    def run_ids(self, name: str) -> list[str]:
        """The campaign's runs: those its manifest names, then any other it has a record of."""
        manifest = self.manifest(name) or {}
        return list(dict.fromkeys([*manifest.get("run_ids", []), *self.paths(name)]))

    def inspect(self, run_id: str, campaign: str | None = None) -> RecordState | None:
        """The state of the record of run `run_id` in the folder of `campaign`, or (default) of any
        campaign, a valid one first; None if there is none."""
        key = (run_id, campaign)
        if key not in self._states:
            found = None
            for name in self.campaign_names() if campaign is None else [campaign]:
                path = self.paths(name).get(run_id)
                if path is None:
                    continue
                try:
                    found = RecordState(run_id, "done", path=path, spec=read_record(path)["spec"])
                    break
                except DamagedRecord as exc:
                    found = found or RecordState(run_id, "damaged", str(exc), path)
            self._states[key] = found
        return self._states[key]

    def is_done(self, run_id: str, campaign: str | None = None) -> bool:
        """Whether run `run_id` has a valid record in the folder of `campaign` (default: of any campaign)."""
        state = self.inspect(run_id, campaign)
        return state is not None and state.state == "done"

    def forget(self, run_id: str) -> None:
        """Look at the record of `run_id` afresh next time (it was just written)."""
        self._states = {key: state for key, state in self._states.items() if key[0] != run_id}
        self._paths.clear()

    # ---- as a run source (source.py) ------------------------------------------
    @property
    def tables_dir(self) -> Path:
        return self.root / "tables"

    def places(self) -> list[str]:
        return [self.where]

    def state(self, run_id: str) -> str:
        """done with a valid record, damaged with only damaged ones, else pending (as `status` counts)."""
        return "done" if self.is_done(run_id) else "damaged" if self.inspect(run_id) else "pending"

    def export(self, name: str) -> None:
        """Nothing: without a store there are no runs to write the records of."""

    def check(self, need_campaigns: bool = False) -> None:
        """DustError if no campaign has records here (whether or not `need_campaigns`)."""
        if not self.campaign_names():
            raise DustError(f"{self.where}: no run records here (`campaign export STORE --to {self.where}`)")

    def check_found(self, results: list[dict], skipped: dict[str, str]) -> None:
        """DustError (exit code 1) if none of the records read (`results`; `skipped` the damaged) is valid."""
        if not results:
            raise DustError(f"{self.where}: no valid run record here" + (f" ({len(skipped)} damaged)" if skipped else "")
                            + f"; `campaign export STORE --to {self.where}` writes them", exit_code=1)

    def warnings(self) -> list[str]:
        """What a reading command says before it reads: the folders that look like a campaign's and cannot be."""
        return [f"{self.root / name}: {problem}; its records are not read" for name, problem in self.misnamed().items()]

    def notes(self) -> list[str]:
        """What `campaign status` says of what it cannot count: misnamed folders, damaged records, damaged
        manifests."""
        return [*self.warnings(), *(f"record of {run_id}: {reason}" for run_id, reason in self.damaged().items()),
                *(f"{problem}; only the runs it holds records of are counted"
                  for problem in self.damaged_manifests().values())]

    def status(self, run_ids: list[str] | None = None) -> dict[str, int]:
        """Store.status counts from the records alone (module-level `status`)."""
        return status(self.root, None, run_ids)

    def damaged(self, run_ids: list[str] | None = None) -> dict[str, str]:
        """Run id -> why, for every record here (default) or of `run_ids` that has no valid copy."""
        if run_ids is None:
            run_ids = [run_id for name in self.campaign_names() for run_id in self.paths(name)]
        return damage(self.inspect(run_id) for run_id in run_ids)

    def finished(self, name: str) -> tuple[list[dict], dict[str, str]]:
        """(the valid records of campaign `name`, run id -> why, for each damaged one), as
        source.ResultSource.finished gives them (run_dir None: no run directory here)."""
        loaded, skipped = campaign_records(self.root, name)
        return [{**record, "run_dir": None} for record in loaded], skipped


# ---------------------------------------------------------------------------
# export, status, table
# ---------------------------------------------------------------------------
def export_campaign(store: Store, name: str, records_dir: Path, frames: bool = True) -> dict:
    """Write the record of every done run of campaign `name` that has no valid record in the campaign's
    own folder yet (RECORDS/<name>/runs/: from the store, else a copy of the valid record another campaign
    there holds of it, as campaigns share runs of one spec), the campaign's manifest, and the frame excerpt
    of its figure run (frames.py; not with `frames` False). DustError, before anything is written, if that folder holds runs of
    another sweep (other settings: settings.py) than the store's campaign. Returns {"written", "kept",
    "skipped": [(run id, why)], "frames": the excerpt's path or None}."""
    records = Records(records_dir)
    manifest = store.manifest(name)
    run_ids = list(dict.fromkeys(manifest["run_ids"]))
    _refuse_another_sweep(records, name, store, run_ids)
    write_manifest(records_dir, manifest)
    out: dict[str, list] = {"written": [], "kept": [], "skipped": []}
    for run_id in run_ids:
        if records.is_done(run_id, name):
            out["kept"].append(run_id)
            continue
        state, elsewhere = store.inspect(run_id), records.inspect(run_id)
        try:
            if state.state == "done":
                write_record(store, run_id, name, records_dir)
            elif elsewhere is not None and elsewhere.state == "done":
                copy_record(elsewhere.path, name, records_dir)
            else:
                if state.state == "damaged":
                    out["skipped"].append((run_id, state.reason))
                continue
            records.forget(run_id)
            out["written"].append(run_id)
        except DustError as exc:
            out["skipped"].append((run_id, str(exc)))
    out["frames"] = export_excerpt(store, name, run_ids, records_dir) if frames else None
    return out


def copy_record(path: Path, campaign: str, records_dir: Path) -> Path:
    """Write the valid record in `path` (of another campaign) as campaign `campaign`'s, atomically."""
    record = {**read_record(path), "campaign": campaign}
    return write_bytes_atomic(record_path(records_dir, campaign, record["run_id"]), gzipped_json(_envelope(record)))


def _refuse_another_sweep(records: Records, name: str, store: Store, run_ids: list[str]) -> None:
    """DustError if campaign `name`'s folder in `records` holds a valid record whose sweep settings are
    not those of the store's done runs `run_ids` of it."""
    done = next((run_id for run_id in run_ids if store.state(run_id) == "done"), None)
    if done is None:
        return
    ours = json.loads((store.run_dir(done) / SPEC_FILE).read_text())["spec"]
    for run_id in records.paths(name):
        state = records.inspect(run_id, name)
        difference = settings_difference(state.spec, ours) if state.state == "done" else None
        if difference:
            key, theirs, mine = difference
            raise DustError(f"{records.root / name}: campaign {name!r} there is another sweep's ({key} {theirs!r} "
                            f"in its record {run_id}, {mine!r} in {store.root}); export this one under another "
                            "name or to another folder")


def status(records_dir: Path, store: Store | None = None, run_ids: list[str] | None = None) -> dict[str, int]:
    """Store.status counts in which a run with a valid record counts as done (whatever the store
    says, with or without a store). The runs: `run_ids`, else every campaign of the store and of the
    records (a damaged campaign.json names none: Records.damaged_manifests). Without a store a run is
    damaged if its only record is, else pending."""
    records = Records(records_dir)
    if run_ids is None:
        run_ids = []
        if store is not None and store.root.is_dir():
            run_ids.extend(store.campaign_run_ids())
        for name in records.campaign_names():
            run_ids.extend(records.run_ids(name))
    run_ids = list(dict.fromkeys(run_ids))
    counts = {"done": 0, "failed": 0, "pending": 0, "damaged": 0}
    for run_id in run_ids:
        if records.is_done(run_id):
            counts["done"] += 1
        elif store is not None and store.root.is_dir() and is_run_id(run_id):
            counts[store.state(run_id)] += 1
        else:
            counts["damaged" if records.inspect(run_id) else "pending"] += 1
    counts["total"] = len(run_ids)
    counts["running"] = store.running(run_ids) if store is not None else 0
    return counts


def campaign_records(records_dir: Path, name: str) -> tuple[list[dict], dict[str, str]]:
    """(the valid records of campaign `name`, run id -> why, for each damaged one)."""
    loaded, skipped = [], {}
    for run_id, path in Records(records_dir).paths(name).items():
        try:
            loaded.append(read_record(path))
        except DamagedRecord as exc:
            skipped[run_id] = str(exc)
    return loaded, skipped
