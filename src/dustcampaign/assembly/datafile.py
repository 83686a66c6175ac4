"""Write (and read back) LIGGGHTS data files for `atom_style granular` (= LAMMPS `sphere`).

Text I/O only, full-precision floats (repr), SI units; it must not decide physics (box size
policy aside) and never runs the engine.

Layout written:

    LIGGGHTS data file (dustcampaign)

    <N> atoms
    1 atom types

    <xlo> <xhi> xlo xhi
    <ylo> <yhi> ylo yhi
    <zlo> <zhi> zlo zhi

    Atoms

    <id> <type> <diameter> <density> <x> <y> <z>
    ...

    Velocities

    <id> <vx> <vy> <vz> <wx> <wy> <wz>
    ...
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import DustError

HEADER = "LIGGGHTS data file (dustcampaign)"
# Default box: the grains' bounding box grown by this many grain radii on every side.
DEFAULT_PAD_RADII = 4.0


def _f(x: float) -> str:
    """Full-precision float text (round-trips exactly)."""
    return repr(float(x))


def _per_grain(value, n: int, name: str) -> np.ndarray:
    """A scalar or (n,) array as a checked (n,) float array of positive values."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0")
    return arr


def default_box(positions: np.ndarray, radius, pad_radii: float = DEFAULT_PAD_RADII) -> np.ndarray:
    """(3, 2) box [[xlo, xhi], ...]: bounding box of the grains plus `pad_radii` max radii each side."""
    pad = (1.0 + pad_radii) * float(np.max(radius))
    return np.stack([positions.min(axis=0) - pad, positions.max(axis=0) + pad], axis=1)


def write_data_file(
    path: str | Path,
    positions: np.ndarray,
    radius,
    density,
    velocities: np.ndarray | None = None,
    omegas: np.ndarray | None = None,
    box: np.ndarray | None = None,
    types: np.ndarray | None = None,
) -> Path:
    """Write a granular data file; ids are 1..N in row order. radius/density: scalar or per grain.

    A Velocities section is written when `velocities` or `omegas` is given (the other is zero).
    `box` is (3, 2) [[lo, hi], ...]; by default the bounding box padded by 4 radii (see `default_box`).
    """
    pos = np.asarray(positions, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) == 0:
        raise ValueError(f"positions must have shape (N, 3) with N >= 1, got {pos.shape}")
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions must be finite")
    n = len(pos)
    rad = _per_grain(radius, n, "radius")
    rho = _per_grain(density, n, "density")
    typ = np.ones(n, dtype=np.int64) if types is None else np.asarray(types, dtype=np.int64)
    if typ.shape != (n,) or typ.min() < 1:
        raise ValueError("types must have shape (N,) and be >= 1")
    box = default_box(pos, rad) if box is None else np.asarray(box, dtype=float)
    if box.shape != (3, 2) or np.any(box[:, 1] <= box[:, 0]):
        raise ValueError(f"box must be (3, 2) with lo < hi, got {box!r}")
    if np.any(pos < box[:, 0]) or np.any(pos > box[:, 1]):
        raise ValueError("some grains lie outside the box")
    vel = om = None
    if velocities is not None or omegas is not None:
        vel = np.zeros((n, 3)) if velocities is None else np.asarray(velocities, dtype=float)
        om = np.zeros((n, 3)) if omegas is None else np.asarray(omegas, dtype=float)
        if vel.shape != (n, 3) or om.shape != (n, 3):
            raise ValueError("velocities and omegas must have shape (N, 3)")

    lines = [HEADER, "", f"{n} atoms", f"{int(typ.max())} atom types", ""]
    for (lo, hi), ax in zip(box, "xyz", strict=True):
        lines.append(f"{_f(lo)} {_f(hi)} {ax}lo {ax}hi")
    lines += ["", "Atoms", ""]
    for i in range(n):
        x, y, z = pos[i]
        lines.append(f"{i + 1} {typ[i]} {_f(2.0 * rad[i])} {_f(rho[i])} {_f(x)} {_f(y)} {_f(z)}")
    if vel is not None:
        lines += ["", "Velocities", ""]
        for i in range(n):
            v, w = vel[i], om[i]
            lines.append(f"{i + 1} " + " ".join(_f(c) for c in (*v, *w)))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n")
    return path


def read_data_file(path: str | Path) -> dict:
    """Parse a file written by `write_data_file` (the subset of the format it writes).

    Returns ids, types, radius, density, positions, velocities, omegas (None if absent) and box,
    rows sorted by id. DustError for a missing or malformed file.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise DustError(f"{path}: cannot read data file ({exc.strerror})") from None
    lines = [ln.split("#", 1)[0].strip() for ln in text.splitlines()[1:]]
    n_atoms = None
    box = np.zeros((3, 2))
    sections: dict[str, list[list[str]]] = {}
    current = None
    for ln in lines:
        if not ln:
            continue
        words = ln.split()
        if ln in ("Atoms", "Velocities") or ln.startswith("Atoms "):
            current = words[0]
            sections[current] = []
        elif current is None:
            if len(words) == 2 and words[1] == "atoms":
                n_atoms = int(words[0])
            elif len(words) == 4 and words[2][1:] == "lo" and words[3][1:] == "hi":
                box["xyz".index(words[2][0])] = [float(words[0]), float(words[1])]
        else:
            sections[current].append(words)
    if n_atoms is None or "Atoms" not in sections or len(sections["Atoms"]) != n_atoms:
        raise DustError(f"{path}: not a granular data file with a complete Atoms section")
    try:
        atoms = np.array([[float(w) for w in row[:7]] for row in sections["Atoms"]])
        order = np.argsort(atoms[:, 0])
        atoms = atoms[order]
        out = {
            "ids": atoms[:, 0].astype(np.int64),
            "types": atoms[:, 1].astype(np.int64),
            "radius": atoms[:, 2] / 2.0,
            "density": atoms[:, 3],
            "positions": atoms[:, 4:7],
            "velocities": None,
            "omegas": None,
            "box": box,
        }
        if "Velocities" in sections:
            v = np.array([[float(w) for w in row[:7]] for row in sections["Velocities"]])
            v = v[np.argsort(v[:, 0])]
            if len(v) != n_atoms or not np.array_equal(v[:, 0].astype(np.int64), out["ids"]):
                raise DustError(f"{path}: Velocities section does not match the Atoms section")
            out["velocities"], out["omegas"] = v[:, 1:4], v[:, 4:7]
    except (ValueError, IndexError):
        raise DustError(f"{path}: malformed line in a data section") from None
    if not math.isfinite(float(np.sum(out["positions"]))):
        raise DustError(f"{path}: non-finite positions")
    return out
