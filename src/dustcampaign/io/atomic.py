"""Writing a file atomically: it appears under its name complete, or not at all.

Every file the package writes that another process or a later run reads (run.h5, spec.json, the
aggregates, the campaign table, records, figures and their Markdown and JSON) goes through here:
written to a temporary file beside its target (unique to the writer, with the mode a plain open
gives), then renamed onto it; on any error the temporary file is removed. It knows no format.
"""

from __future__ import annotations

import gzip
import json
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def _file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _naming_target(exc: OSError, path: Path) -> OSError:
    """`exc` as about `path` when it names a temporary file of `path` or no file (a full disk while
    writing): the user asked for `path`, and the temporary file is gone once the error is reported."""
    temporary = os.path.abspath(path.parent / f".{path.name}.")
    if exc.filename is not None and not os.path.abspath(exc.filename).startswith(temporary):
        return exc
    return OSError(exc.errno, exc.strerror or " ".join(str(exc).split()), str(path))


@contextmanager
def atomic_path(path: str | Path, fsync: bool = False) -> Iterator[Path]:
    """A temporary path beside `path` (.NAME.XXXX.tmp) to write to; renamed onto `path` when the
    block ends, removed if it raises. With `fsync`, its bytes reach the disk before the rename.
    The parent directory is created when missing. An OSError about the temporary file, or about no
    file, is raised as one about `path`."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise _naming_target(exc, path) from None
    os.close(fd)
    tmp = Path(name)
    try:
        os.chmod(tmp, _file_mode())  # mkstemp makes 0600
        yield tmp
        if fsync:
            with open(tmp, "rb+") as fh:
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        raise _naming_target(exc, path) from exc
    finally:
        tmp.unlink(missing_ok=True)


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text_atomic(path: str | Path, text: str) -> Path:
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def gzipped_json(data: object) -> bytes:
    """Compact JSON with sorted keys, gzipped with no time stamp: the same data give the same bytes."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return gzip.compress(text.encode(), compresslevel=9, mtime=0)


def write_json_atomic(path: str | Path, data: object, compress: bool = False) -> Path:
    """JSON (indented, keys sorted) written atomically; `compress`: `gzipped_json`."""
    if compress:
        return write_bytes_atomic(path, gzipped_json(data))
    return write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True))
