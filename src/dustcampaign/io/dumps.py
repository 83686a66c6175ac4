"""Read LIGGGHTS 3.8 output: `dump custom` files (binary `.bin` or text) frame by frame, and log thermo.

Plain arrays out, one frame in memory at a time; it must not write files, run the engine or analyse physics.

Binary layout of LIGGGHTS 3.8 `dump custom` (native byte order, packed, no padding), per frame::

    int64  timestep
    int64  natoms                      # atoms in this frame
    int32  triclinic                   # 0 or 1
    int32  boundary[3][2]              # 0 p, 1 f, 2 s, 3 m
    f64    xlo xhi ylo yhi zlo zhi     # 6 doubles (bounding box if triclinic)
    f64    xy xz yz                    # only if triclinic == 1
    int32  size_one                    # columns per atom
    int32  nchunks                     # one per writing MPI rank
    nchunks x { int32 n; f64 data[n] } # n = rows_in_chunk * size_one, row-major

The binary header holds no column names: they come from the `dump ... custom N FILE col...` line
that the log echoes (`dump_columns_from_log`), or from the caller.
"""

from __future__ import annotations

import re
import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import DustError

__all__ = [
    "DumpFrame",
    "read_dump",
    "read_binary_dump",
    "read_text_dump",
    "scan_binary_dump",
    "dump_columns_from_log",
    "timestep_from_log",
    "read_thermo",
]

_HEAD = struct.Struct("=qqi6i6d")  # timestep, natoms, triclinic, boundary[6], box[6]: 92 bytes
_TILT = struct.Struct("=3d")
_TAIL = struct.Struct("=ii")  # size_one, nchunks
_MAX_COLUMNS = 10_000


@dataclass
class DumpFrame:
    """One snapshot: `data` has one row per atom (sorted by id when an `id` column exists)."""

    index: int  # frame number in the file, from 0
    timestep: int
    box: np.ndarray  # (3, 2) lo/hi per axis
    columns: tuple[str, ...]
    data: np.ndarray  # (natoms, ncolumns) float64
    tilt: np.ndarray | None = None  # (xy, xz, yz) for triclinic boxes
    boundary: tuple[int, ...] = field(default=(1, 1, 1, 1, 1, 1))

    @property
    def natoms(self) -> int:
        return int(self.data.shape[0])

    def column(self, name: str) -> np.ndarray:
        """One column as a 1-D view."""
        try:
            return self.data[:, self.columns.index(name)]
        except ValueError:
            raise DustError(f"dump column {name!r} not present; columns are {list(self.columns)}") from None

    def vector(self, names: Sequence[str]) -> np.ndarray:
        """Several columns as an (natoms, len(names)) array, e.g. ("x", "y", "z")."""
        missing = [n for n in names if n not in self.columns]
        if missing:
            raise DustError(f"dump columns {missing} not present; columns are {list(self.columns)}")
        return self.data[:, [self.columns.index(n) for n in names]]


def _sort_by_id(data: np.ndarray, columns: tuple[str, ...], path: Path, frame: int) -> np.ndarray:
    if "id" not in columns:
        return data
    ids = data[:, columns.index("id")]
    order = np.argsort(ids, kind="stable")
    data = data[order]
    sids = data[:, columns.index("id")]
    if sids.size > 1 and np.any(sids[1:] == sids[:-1]):
        raise DustError(f"{path}: frame {frame} has duplicate atom ids; the dump is corrupt")
    return data


def _default_columns(size_one: int) -> tuple[str, ...]:
    return tuple(f"c{i}" for i in range(size_one))


def scan_binary_dump(path: str | Path) -> list[tuple[int, int, int]]:
    """Walk the frame headers without reading atom data: [(byte offset, timestep, natoms), ...].

    Validates every frame's structure (sizes, chunk counts, file length), so a truncated or corrupt
    file raises DustError naming the file and the frame before anything is parsed.
    """
    path = Path(path)
    out: list[tuple[int, int, int]] = []
    try:
        size = path.stat().st_size
        with open(path, "rb") as fh:
            offset = 0
            while offset < size:
                h = _read_header(fh, path, len(out), size)
                timestep, natoms, size_one, nchunks = h.timestep, h.natoms, h.size_one, h.nchunks
                pos = offset + h.nbytes
                rows = 0
                for _ in range(nchunks):
                    fh.seek(pos)
                    nb = fh.read(4)
                    if len(nb) < 4:
                        raise DustError(f"{path}: frame {len(out)} (timestep {timestep}) is truncated "
                                        f"in its chunk headers at byte {pos}")
                    (n,) = struct.unpack("=i", nb)
                    if n < 0 or n % size_one:
                        raise DustError(f"{path}: frame {len(out)} (timestep {timestep}) has a chunk of "
                                        f"{n} values, not a multiple of {size_one} columns; the dump is corrupt")
                    rows += n // size_one
                    pos += 4 + 8 * n
                if pos > size:
                    raise DustError(f"{path}: frame {len(out)} (timestep {timestep}) is truncated: needs "
                                    f"{pos - offset} bytes, file ends {size - offset} bytes after its start")
                if rows != natoms:
                    raise DustError(f"{path}: frame {len(out)} (timestep {timestep}) announces {natoms} atoms "
                                    f"but its chunks hold {rows}; the dump is corrupt")
                out.append((offset, timestep, natoms))
                offset = pos
                fh.seek(offset)
    except OSError as exc:
        raise DustError(f"cannot read dump {path}: {exc.strerror}") from None
    return out


@dataclass
class _Header:
    timestep: int
    natoms: int
    boundary: tuple[int, ...]
    box: np.ndarray
    tilt: np.ndarray | None
    size_one: int
    nchunks: int
    nbytes: int


def _read_header(fh, path: Path, frame: int, size: int) -> _Header:
    """Read and check one frame header at the current position of `fh`."""
    start = fh.tell()
    raw = fh.read(_HEAD.size)
    if len(raw) < _HEAD.size:
        raise DustError(f"{path}: frame {frame} is truncated in its header ({len(raw)} of "
                        f"{_HEAD.size} bytes at byte {start})")
    vals = _HEAD.unpack(raw)
    timestep, natoms, triclinic = vals[0], vals[1], vals[2]
    nbytes = _HEAD.size
    if triclinic not in (0, 1) or natoms < 0 or timestep < 0 or any(b not in (0, 1, 2, 3) for b in vals[3:9]):
        raise DustError(f"{path}: frame {frame} at byte {start} has an invalid header "
                        f"(timestep {timestep}, natoms {natoms}, triclinic {triclinic}); the dump is corrupt "
                        "or not a LIGGGHTS binary dump")
    tilt = None
    if triclinic:
        traw = fh.read(_TILT.size)
        if len(traw) < _TILT.size:
            raise DustError(f"{path}: frame {frame} is truncated in its header at byte {start}")
        tilt = np.array(_TILT.unpack(traw))
        nbytes += _TILT.size
    tail = fh.read(_TAIL.size)
    if len(tail) < _TAIL.size:
        raise DustError(f"{path}: frame {frame} is truncated in its header at byte {start}")
    size_one, nchunks = _TAIL.unpack(tail)
    nbytes += _TAIL.size
    if not (0 < size_one <= _MAX_COLUMNS) or nchunks < 1 or nchunks > natoms + 1_000_000:
        raise DustError(f"{path}: frame {frame} at byte {start} has an invalid header "
                        f"(size_one {size_one}, nchunks {nchunks}); the dump is corrupt")
    if start + nbytes + 4 * nchunks + 8 * natoms * size_one > size:
        raise DustError(f"{path}: frame {frame} (timestep {timestep}) is truncated: the file ends before "
                        f"its {natoms} atoms x {size_one} columns")
    box = np.array(vals[9:15], dtype=np.float64).reshape(3, 2)
    return _Header(int(timestep), int(natoms), tuple(vals[3:9]), box, tilt, size_one, nchunks, nbytes)


def read_binary_dump(path: str | Path, columns: Sequence[str] | None = None) -> Iterator[DumpFrame]:
    """Yield the frames of a LIGGGHTS binary `dump custom` file one at a time.

    `columns` names the per-atom columns in dump order (from the deck or `dump_columns_from_log`);
    without it they are called c0, c1, ... and rows are left in file order. With an `id` column the
    rows of each frame are sorted by id. Truncation or corruption raises DustError naming file and frame.
    """
    path = Path(path)
    cols = tuple(columns) if columns is not None else None
    try:
        size = path.stat().st_size
        fh = open(path, "rb")
    except OSError as exc:
        raise DustError(f"cannot read dump {path}: {exc.strerror}") from None
    with fh:
        frame = 0
        while fh.tell() < size:
            h = _read_header(fh, path, frame, size)
            timestep, natoms, size_one, nchunks = h.timestep, h.natoms, h.size_one, h.nchunks
            if cols is None:
                cols = _default_columns(size_one)
            elif len(cols) != size_one:
                raise DustError(f"{path}: frame {frame} has {size_one} columns per atom but {len(cols)} "
                                f"names were given ({list(cols)}); pass the columns of this dump command")
            data = np.empty((natoms, size_one), dtype=np.float64)
            row = 0
            for _ in range(nchunks):
                nb = fh.read(4)
                if len(nb) < 4:
                    raise DustError(f"{path}: frame {frame} (timestep {timestep}) is truncated in a chunk header")
                (n,) = struct.unpack("=i", nb)
                if n < 0 or n % size_one or row + n // size_one > natoms:
                    raise DustError(f"{path}: frame {frame} (timestep {timestep}) has a chunk of {n} values "
                                    f"that does not fit {natoms} atoms x {size_one} columns; the dump is corrupt")
                chunk = np.fromfile(fh, dtype=np.float64, count=n)
                if chunk.size < n:
                    raise DustError(f"{path}: frame {frame} (timestep {timestep}) is truncated: "
                                    f"{chunk.size} of {n} values in a chunk")
                k = n // size_one
                data[row:row + k] = chunk.reshape(k, size_one)
                row += k
            if row != natoms:
                raise DustError(f"{path}: frame {frame} (timestep {timestep}) announces {natoms} atoms but "
                                f"holds {row}; the dump is corrupt")
            data = _sort_by_id(data, cols, path, frame)
            yield DumpFrame(frame, timestep, h.box, cols, data, h.tilt, h.boundary)
            frame += 1


def read_text_dump(path: str | Path, columns: Sequence[str] | None = None) -> Iterator[DumpFrame]:
    """Yield the frames of a text `dump custom` file (column names from its ITEM: ATOMS line)."""
    path = Path(path)
    try:
        fh = open(path)
    except OSError as exc:
        raise DustError(f"cannot read dump {path}: {exc.strerror}") from None
    with fh:
        frame = 0
        while True:
            line = fh.readline()
            if not line:
                return
            if not line.strip():
                continue
            try:
                if not line.startswith("ITEM: TIMESTEP"):
                    raise ValueError("expected ITEM: TIMESTEP")
                timestep = int(fh.readline())
                if not fh.readline().startswith("ITEM: NUMBER OF ATOMS"):
                    raise ValueError("expected ITEM: NUMBER OF ATOMS")
                natoms = int(fh.readline())
                bline = fh.readline()
                if not bline.startswith("ITEM: BOX BOUNDS"):
                    raise ValueError("expected ITEM: BOX BOUNDS")
                rows = [fh.readline().split() for _ in range(3)]
                box = np.array([[float(r[0]), float(r[1])] for r in rows])
                tilt = np.array([float(r[2]) for r in rows]) if len(rows[0]) > 2 else None
                aline = fh.readline()
                if not aline.startswith("ITEM: ATOMS"):
                    raise ValueError("expected ITEM: ATOMS")
                cols = tuple(columns) if columns is not None else tuple(aline.split()[2:])
                text = "".join(fh.readline() for _ in range(natoms))
                data = np.fromstring(text, sep=" ", dtype=np.float64) if natoms else np.empty(0)
                if data.size != natoms * len(cols):
                    raise ValueError(f"expected {natoms} x {len(cols)} values, found {data.size}")
                data = data.reshape(natoms, len(cols))
            except (ValueError, IndexError) as exc:
                raise DustError(f"{path}: frame {frame} is truncated or corrupt ({exc})") from None
            yield DumpFrame(frame, timestep, box, cols, _sort_by_id(data, cols, path, frame), tilt)
            frame += 1


def read_dump(path: str | Path, columns: Sequence[str] | None = None) -> Iterator[DumpFrame]:
    """Yield frames of a dump: binary if the name ends in `.bin` (as LIGGGHTS decides), else text."""
    path = Path(path)
    if path.name.endswith(".bin"):
        return read_binary_dump(path, columns)
    return read_text_dump(path, columns)


# ---------------------------------------------------------------------------
# log files
# ---------------------------------------------------------------------------
_DUMP_CMD = re.compile(r"^\s*dump\s+(\S+)\s+(\S+)\s+custom\s+(\S+)\s+(\S+)\s+(.+?)\s*$")


def _read_log_lines(log_path: Path) -> list[str]:
    try:
        return log_path.read_text(errors="replace").splitlines()
    except OSError as exc:
        raise DustError(f"cannot read log {log_path}: {exc.strerror}") from None


def dump_columns_from_log(log_path: str | Path, dump_name: str | Path) -> tuple[str, ...]:
    """The per-atom columns of the `dump ... custom` command writing `dump_name`, as echoed in the log.

    The last matching command wins; the match is on the file's base name. DustError if none is found.
    """
    log_path = Path(log_path)
    base = Path(dump_name).name
    found: tuple[str, ...] | None = None
    for line in _read_log_lines(log_path):
        m = _DUMP_CMD.match(line)
        if m and Path(m.group(4)).name == base and "${" not in line and "$(" not in line:
            found = tuple(m.group(5).split("#")[0].split())
    if found is None:
        raise DustError(f"{log_path}: no 'dump ID group custom N {base} ...' command echoed; "
                        "pass the dump's column names explicitly")
    return found


def timestep_from_log(log_path: str | Path) -> float | None:
    """The value of the last numeric `timestep` command echoed in the log, or None."""
    value = None
    for line in _read_log_lines(Path(log_path)):
        parts = line.split()
        if len(parts) == 2 and parts[0] == "timestep":
            try:
                value = float(parts[1])
            except ValueError:
                continue
    return value


def _is_header(parts: list[str]) -> bool:
    return bool(parts) and not any(_is_number(p) for p in parts)


def _is_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def _unique_header(header: list[str]) -> list[str]:
    """LIGGGHTS prints c_ID[k] as the bare ID (8 chars at most): number repeated names name[1], name[2], ..."""
    counts = {n: header.count(n) for n in header}
    seen: dict[str, int] = {}
    out = []
    for n in header:
        if counts[n] > 1:
            seen[n] = seen.get(n, 0) + 1
            out.append(f"{n}[{seen[n]}]")
        else:
            out.append(n)
    return out


def read_thermo(log_path: str | Path, last_run: bool = False) -> dict[str, np.ndarray]:
    """The thermo sections of a LIGGGHTS log as {column name: float64 array}, runs concatenated
    (with `last_run`, the section of the last `run` alone).

    A section is the header line after "Memory usage per processor" up to "Loop time of"; lines in
    between that are not numeric rows of the right width (warnings) are skipped. When a run starts at
    the step where the previous one ended, the earlier of the two rows is dropped. Columns missing from some
    sections are NaN there. Only the default one-line thermo format is understood.
    """
    log_path = Path(log_path)
    lines = _read_log_lines(log_path)
    sections: list[tuple[list[str], list[str]]] = []
    i = 0
    while i < len(lines):
        if lines[i].startswith("Memory usage per processor"):
            j = i + 1
            while j < len(lines) and not lines[j].split():
                j += 1
            if j >= len(lines):
                break
            header = lines[j].split()
            if not _is_header(header):
                i = j
                continue
            header = _unique_header(header)
            rows: list[str] = []
            k = j + 1
            while k < len(lines) and not lines[k].startswith("Loop time of"):
                parts = lines[k].split()
                if len(parts) == len(header) and all(_is_number(p) for p in parts):
                    rows.append(lines[k])
                k += 1
            sections.append((header, rows))
            i = k
        else:
            i += 1
    if last_run:
        sections = sections[-1:]
    names: list[str] = []
    for header, _ in sections:
        for n in header:
            if n not in names:
                names.append(n)
    blocks: list[dict[str, np.ndarray]] = []
    step_key = next((n for n in names if n.lower() == "step"), None)
    last_step = None
    for header, rows in sections:
        arr = np.loadtxt(rows, dtype=np.float64, ndmin=2) if rows else np.empty((0, len(header)))
        block = {n: arr[:, header.index(n)] if n in header else np.full(len(arr), np.nan) for n in names}
        if step_key is not None and len(arr) and last_step is not None and block[step_key][0] == last_step:
            # a run starting where the last ended repeats that step: keep the newer row (LIGGGHTS's
            # first `run` can print channel sums of 0 at step 0; the next run's line is right)
            for prev in reversed(blocks):
                if len(prev[step_key]):
                    for n in names:
                        prev[n] = prev[n][:-1]
                    break
        if step_key is not None and len(block[step_key]):
            last_step = block[step_key][-1]
        blocks.append(block)
    return {n: np.concatenate([b[n] for b in blocks]) if blocks else np.empty(0) for n in names}
