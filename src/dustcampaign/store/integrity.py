"""A finished run's files against the record made when it was committed: size, modification time
and SHA-256 of each file, and the layout of its run.h5 (runfile.check_layout).

`seal` makes the record; `file_damage` says why a run directory no longer matches it. The quick
check (every state query: `campaign status`, `run`, `table`) compares sizes and times, hashes only
the files whose time changed, and opens run.h5; the full check (before run.h5 is analysed) hashes
every file. It knows nothing of the store's other files or of campaigns.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path

from ..errors import DustError
from ..io.runfile import check_layout

_CHUNK = 1 << 20


def file_digest(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(_CHUNK):
            digest.update(block)
    return digest.hexdigest()


def json_digest(data: object) -> str:
    """SHA-256 of `data` as canonical JSON (sorted keys, no spaces)."""
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def seal(run_dir: Path, run_file: str, exclude: Iterable[str] = ()) -> dict[str, dict]:
    """Check run_dir/run_file's layout and return the record of every file in run_dir (but `exclude`):
    {name: {"bytes", "mtime_ns", "sha256"}}. DustError if run_file is not a readable run file."""
    check_layout(run_dir / run_file)
    skip = set(exclude)
    record = {}
    for path in sorted(run_dir.iterdir()):
        if path.is_file() and path.name not in skip:
            stat = path.stat()
            record[path.name] = {"bytes": stat.st_size, "mtime_ns": stat.st_mtime_ns, "sha256": file_digest(path)}
    return record


def file_damage(run_dir: Path, record: dict, run_file: str, full: bool) -> str | None:
    """The first way run_dir differs from `record` (a file missing, resized or of another digest;
    run_file unreadable), or None. With `full`, every digest is compared; otherwise only those of
    files whose modification time is not the recorded one."""
    for name, expected in sorted(record.items()):
        path = run_dir / name
        try:
            stat = path.stat()
            if stat.st_size != expected["bytes"]:
                return f"{name} has {stat.st_size} bytes, {expected['bytes']} when committed"
            if (full or stat.st_mtime_ns != expected["mtime_ns"]) and file_digest(path) != expected["sha256"]:
                return f"{name} differs from what was committed (SHA-256)"
        except FileNotFoundError:
            return f"{name} is missing"
        except OSError as exc:
            return f"{name} is unreadable ({exc.strerror})"
        except (KeyError, TypeError):
            return f"the record of {name} is damaged"
    try:
        check_layout(run_dir / run_file)
    except DustError as exc:
        return str(exc)
    return None
