"""Write a run's `run.h5` from its dump, log, spec and versions (atomically, deterministically), and
stream it back frame by frame. It must not analyse physics, run the engine or hold every frame at once.

Layout (format "dustcampaign-run", version 3; SI units, each dataset with a `unit` attribute (UDUNITS
spelling: "m", "m s-1", "J"; "1" for a count or a ratio) and a `description`)::

    /                  attrs: format, format_version, spec (JSON), versions (JSON), columns (JSON list,
                       the dump's per-atom columns in order), dt, dump_file, log_file (base names)
    /atoms/id          (N,)      atom ids of the first frame, ascending: the atom axis of every array
    /atoms/home        (N,)      the aggregate each grain started in: 0 the one moving to +x, 1 the other
                                 (absent if none was given)
    /atoms/radius|mass (N,)      [m], [kg]: dumped, else the spec's material (grain_radius, density), one
                                 value for every grain; assumed constant (checked on every frame)
    /atoms/type        (N,)      LIGGGHTS atom type, when dumped
    /frames/step       (F,)      int64 timestep
    /frames/time       (F,)      step * dt [s]
    /frames/box        (F, 3, 2) box lo/hi along x, y, z [m] (an open box: it shrink-wraps the grains)
    /frames/ids        (F, N)    id on each row, -1 where that atom is absent from the frame (rows NaN)
    /frames/positions  (F, N, 3) x y z (or xu yu zu) [m]
    /frames/velocities (F, N, 3) vx vy vz [m s-1]
    /frames/omegas     (F, N, 3) omegax omegay omegaz [rad s-1]
    /frames/extra/NAME (F, N)    every other dump column: a per-grain energy channel under its channel's
                                 name (w_fn ... w_tt, e_pot, e_spring [J]; attribute dump_column: its dump
                                 name, f_dust_energy[k]), any other under its dump name
    /thermo/NAME       (T,)      the log's thermo columns (see dumps.read_thermo) under their full names
                                 (THERMO_COLUMNS: Time, e_kin, ..., n_fragments, n_atoms; attribute
                                 log_column where the log's header printed it otherwise); counts int64

Files of format version 2 (the committed stores' and records') name the per-grain channels
f_dust_energy[k] and keep the log's truncated names (n_fragme, Atoms); RunFile reads both under the
names above, so the analysis sees one layout.

The same data as H5MD 1.1 (https://nongnu.org/h5md/), whose datasets are hard links to the ones
above (nothing is stored twice)::

    /h5md                          version [1, 1], author, creator, modules/units (system SI)
    /particles/all/box             dimension 3, boundary [none, none, none] (no edges: open box)
    /particles/all/ELEMENT/{step,time,value}   position (m), velocity (m s-1), angular_velocity
                                   (rad s-1), id (fill value -1: the atom is absent) and each extra
                                   column under its name above; step and time are /frames/step and /time
    /particles/all/species         (N,) /atoms/type, or 0 for every atom when the dump has no type
    /particles/all/{mass,radius,home}   /atoms/mass (kg), /atoms/radius (m), /atoms/home
    /observables/NAME/{step,time,value} every thermo column but Step (the step of them all) and Time

Strings are HDF5 variable-length (ASCII), as MDAnalysis writes and reads them (H5MD asks for fixed
length). `dustcampaign.universe(path)` (io.universe) opens a run as an MDAnalysis Universe in these
SI units.

Determinism: no HDF5 timestamps (track_times=False), chunks fixed at one frame, no compression, JSON
with sorted keys; parsing the same inputs twice gives byte-identical files.
"""

from __future__ import annotations

import importlib.metadata
import json
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
from numpy.typing import ArrayLike

from ..channels import ENERGY_COLUMNS, POTENTIAL, SPRING, WORK_CHANNELS
from ..errors import DustError
from .atomic import atomic_path
from .dumps import (
    DumpFrame,
    dump_columns_from_log,
    read_dump,
    read_thermo,
    scan_binary_dump,
    timestep_from_log,
)

__all__ = ["FORMAT", "FORMAT_VERSION", "write_run", "RunFile", "RunFrame", "iter_frames", "check_layout",
           "spec_grain_constants", "grain_mass", "thermo_name", "extra_name"]

FORMAT = "dustcampaign-run"
FORMAT_VERSION = 3  # 2: with the H5MD view; 3: full names, units and descriptions on every dataset
H5MD_VERSION = (1, 1)
CHANNEL_COLUMNS = {c.per_atom: c.engine for c in ENERGY_COLUMNS}  # the per-atom energy channels (channels.py)
_CHANNEL_WORDS = {c.engine: f"work done by the {c.label} since the start (negative: dissipated)" for c in WORK_CHANNELS} | {
    POTENTIAL.engine: "elastic and adhesive energy stored in its contacts", SPRING.engine: "energy stored in its friction springs"}

# every dataset but the thermo columns: (unit, description); the unit in UDUNITS spelling, "1" a count
DATASETS = {
    "atoms/id": ("1", "LIGGGHTS atom id of each row of every per-atom array, ascending"),
    "atoms/home": ("1", "the aggregate the grain started in: 0 the one moving to +x, 1 the one moving to -x"),
    "atoms/radius": ("m", "grain radius"),
    "atoms/mass": ("kg", "grain mass"),
    "atoms/type": ("1", "LIGGGHTS atom type"),
    "frames/step": ("1", "timestep number of the frame; time = step * dt (attribute dt of /, s)"),
    "frames/time": ("s", "time of the frame, step * dt"),
    "frames/box": ("m", "box bounds [lo, hi] along x, y, z; an open box that shrink-wraps the grains"),
    "frames/ids": ("1", "atom id on each row, -1 where the atom is absent from the frame (its rows are NaN)"),
    "frames/positions": ("m", "grain centres x, y, z"),
    "frames/velocities": ("m s-1", "grain velocities"),
    "frames/omegas": ("rad s-1", "grain angular velocities"),
}
# the thermo columns of the collision deck (liggghts_templates/collision.lmp.j2): full name -> (unit, description)
THERMO_COLUMNS = {
    "Step": ("1", "timestep number"),
    "Time": ("s", "simulated time"),
    "n_atoms": ("1", "grains still integrated (those removed as having left for good are not)"),
    "e_kin": ("J", "translational kinetic energy of the integrated grains"),
    "e_rot": ("J", "rotational kinetic energy of the integrated grains"),
    "e_pot": ("J", "elastic and adhesive energy stored in the contacts"),
    "e_spring": ("J", "energy stored in the friction springs"),
    "e_total": ("J", "e_kin + e_rot + e_pot + e_spring minus the work of the channels: constant if energy closes"),
    **{c.engine: ("J", f"work done by the {c.label} since the start (negative: dissipated)") for c in WORK_CHANNELS},
    "n_fragments": ("1", "fragments (contact-connected clusters) at the last check"),
    "n1": ("1", "grains in the largest fragment at the last check"),
    "n2": ("1", "grains in the second largest fragment at the last check"),
    "e_int1": ("J", "internal kinetic energy of the largest fragment (its rigid motion removed)"),
    "e_int2": ("J", "internal kinetic energy of the second largest fragment"),
    "n_left": ("1", "grains removed as having left for good"),
    "e_left": ("J", "kinetic energy the removed grains took with them"),
}
# the log's header names that are not the full ones: LIGGGHTS prints a thermo keyword's own name (atoms as
# Atoms) and cuts a variable's name to 8 characters (v_n_fragments as n_fragme)
LOG_THERMO_NAMES = {"Atoms": "n_atoms", "n_fragme": "n_fragments"}
_COUNT_COLUMNS = {name for name, (unit, _) in THERMO_COLUMNS.items() if unit == "1"}
# /frames datasets and their H5MD elements
_H5MD_ELEMENTS = {"positions": "position", "velocities": "velocity", "omegas": "angular_velocity", "ids": "id"}
_H5MD_CONSTANTS = ("mass", "radius", "home")

_VECTORS = {
    "positions": (("x", "y", "z"), ("xu", "yu", "zu")),
    "velocities": (("vx", "vy", "vz"),),
    "omegas": (("omegax", "omegay", "omegaz"),),
}
_CONSTANT = ("radius", "mass", "type")


def _json(obj: object) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def thermo_name(log_name: str) -> str:
    """The full name of a thermo column as the log's header prints it (n_fragme: n_fragments)."""
    return LOG_THERMO_NAMES.get(log_name, log_name)


def extra_name(dump_column: str) -> str:
    """The name of a per-atom dump column in run.h5: an energy channel's (w_fn, e_pot, ...) for
    f_dust_energy[k], else the dump's own."""
    return CHANNEL_COLUMNS.get(dump_column, dump_column)


def grain_mass(radius, density: float):
    """The mass of a sphere of `radius` [m] (a number or an array) and `density` [kg m-3], 4/3 pi r^3 rho [kg]."""
    return 4.0 / 3.0 * np.pi * radius**3 * density


def spec_grain_constants(spec: Mapping, n: int) -> tuple[np.ndarray, np.ndarray] | None:
    """(radius [m], mass [kg]) of each of `n` grains from a spec's material (grain_radius, density), or
    None; the mass as the analysis computes it from the radius (grain_mass), to the last bit."""
    material = spec.get("material") if isinstance(spec.get("material"), Mapping) else {}
    if "grain_radius" not in material or "density" not in material:
        return None
    radius = np.full(n, float(material["grain_radius"]))
    return radius, grain_mass(radius, float(material["density"]))


def _describe(dataset: h5py.Dataset, unit: str | None, description: str, **more: str) -> None:
    if unit is not None:
        dataset.attrs["unit"] = unit
    dataset.attrs["description"] = description
    for key, value in more.items():
        dataset.attrs[key] = value


def _thermo_values(name: str, values: np.ndarray) -> np.ndarray:
    """A count column as int64 when every value is a whole number (a column some sections lack stays float)."""
    if name in _COUNT_COLUMNS and len(values) and np.all(np.isfinite(values)) and np.all(values == np.rint(values)):
        return np.rint(values).astype(np.int64)
    return values


def _resolve_dt(dt: float | None, thermo: Mapping[str, np.ndarray], log_path: Path | None) -> float:
    if dt is not None:
        return float(dt)
    lower = {k.lower(): k for k in thermo}
    if "dt" in lower and len(thermo[lower["dt"]]):
        return float(thermo[lower["dt"]][-1])
    if "time" in lower and "step" in lower and len(thermo[lower["step"]]) > 1:
        s, t = thermo[lower["step"]], thermo[lower["time"]]
        return float((t[-1] - t[0]) / (s[-1] - s[0]))
    if log_path is not None:
        value = timestep_from_log(log_path)
        if value is not None:
            return value
    raise DustError(f"cannot tell the timestep of the run: give dt, or echo a numeric 'timestep' command "
                    f"into the log {log_path}")


class _Writer:
    """Lays out the frame datasets once the first frame is known."""

    def __init__(self, h5: h5py.File, first: DumpFrame, home: np.ndarray | None, dt: float,
                 dump_path: Path, n_frames: int = 0, grains: Mapping | None = None) -> None:
        self.h5, self.dt, self.dump_path = h5, dt, dump_path
        cols = first.columns
        if "id" not in cols:
            raise DustError(f"{dump_path}: the dump has no 'id' column; run.h5 needs atom ids (columns {list(cols)})")
        self.ids = first.column("id").astype(np.int64)
        n = len(self.ids)
        self.vectors: dict[str, list[int]] = {}
        used = {"id"}
        for name, options in _VECTORS.items():
            for names in options:
                if all(c in cols for c in names):
                    self.vectors[name] = [cols.index(c) for c in names]
                    used.update(names)
                    break
        if "positions" not in self.vectors:
            raise DustError(f"{dump_path}: the dump has no x y z (or xu yu zu) columns (columns {list(cols)})")
        self.constant = {c: cols.index(c) for c in _CONSTANT if c in cols}
        used.update(self.constant)
        self.extra = {c: i for i, c in enumerate(cols) if c not in used}
        atoms = h5.create_group("atoms")
        self._ds(atoms, "id", data=self.ids)
        if home is not None:
            if home.shape != (n,):
                raise DustError(f"home-aggregate labels have shape {home.shape}, the dump's first frame has "
                                f"{n} atoms; give one label per atom in ascending id order")
            self._ds(atoms, "home", data=home.astype(np.int64))
        self.const_values = {}
        for c, i in self.constant.items():
            vals = first.data[:, i]
            self.const_values[c] = vals.copy()
            self._ds(atoms, c, data=vals.astype(np.int64) if c == "type" else vals)
        from_spec = spec_grain_constants(grains, n) if grains is not None else None
        if from_spec is not None:  # the spec's grain radius and mass, where the dump has none
            for c, values in zip(("radius", "mass"), from_spec, strict=True):
                if c not in atoms:
                    self._ds(atoms, c, data=values)
        g = h5.create_group("frames")
        self.g = g
        f = n_frames  # datasets start at the scanned frame count and grow only if more frames come
        ds = self.datasets = {}
        ds["step"] = self._ds(g, "step", shape=(f,), maxshape=(None,), dtype=np.int64, chunks=(1024,))
        ds["time"] = self._ds(g, "time", shape=(f,), maxshape=(None,), dtype=np.float64, chunks=(1024,))
        ds["box"] = self._ds(g, "box", shape=(f, 3, 2), maxshape=(None, 3, 2), dtype=np.float64,
                             chunks=(1024, 3, 2))
        ds["ids"] = self._ds(g, "ids", shape=(f, n), maxshape=(None, n), dtype=np.int64, chunks=(1, n),
                             fillvalue=-1)
        for name in self.vectors:
            ds[name] = self._ds(g, name, shape=(f, n, 3), maxshape=(None, n, 3), dtype=np.float64,
                                chunks=(1, n, 3))
        if self.extra:
            ge = g.create_group("extra")
            for c in self.extra:
                ds["extra/" + c] = self._ds(ge, extra_name(c), shape=(f, n), maxshape=(None, n), dtype=np.float64,
                                            chunks=(1, n))
        self.count = 0

    @staticmethod
    def _ds(group: h5py.Group, name: str, **kw) -> h5py.Dataset:
        return group.create_dataset(name, track_times=False, **kw)

    def add(self, fr: DumpFrame) -> None:
        n = len(self.ids)
        ids = fr.column("id").astype(np.int64)
        rows = np.searchsorted(self.ids, ids)
        rows_c = np.minimum(rows, n - 1)
        if np.any(self.ids[rows_c] != ids):
            bad = ids[self.ids[rows_c] != ids][:5].tolist()
            raise DustError(f"{self.dump_path}: frame {fr.index} (timestep {fr.timestep}) has atom ids {bad} "
                            "absent from the first frame; run.h5 supports atoms leaving, not appearing")
        full = len(ids) == n
        if full:
            data = fr.data
        else:
            data = np.full((n, fr.data.shape[1]), np.nan)
            data[rows] = fr.data
        row_ids = np.full(n, -1, dtype=np.int64)
        row_ids[rows] = ids
        for c, i in self.constant.items():
            ref = self.const_values[c][rows]
            if not np.array_equal(fr.data[:, i], ref):
                raise DustError(f"{self.dump_path}: column '{c}' changes in frame {fr.index}; run.h5 assumes "
                                "constant radius, mass and type")
        k = self.count
        ds = self.datasets
        if k >= ds["step"].shape[0]:
            for d in ds.values():
                d.resize(k + 1, axis=0)
        ds["step"][k] = fr.timestep
        ds["time"][k] = fr.timestep * self.dt
        ds["box"][k] = fr.box
        ds["ids"][k] = row_ids
        for name, idx in self.vectors.items():
            ds[name][k] = data[:, idx]
        for c, i in self.extra.items():
            ds["extra/" + c][k] = data[:, i]
        self.count += 1

    def finish(self) -> None:
        """Shrink the datasets if fewer frames came than were scanned (cannot happen for a valid file)."""
        if self.count != self.datasets["step"].shape[0]:
            for d in self.datasets.values():
                d.resize(self.count, axis=0)


def write_run(
    out_path: str | Path,
    dump_path: str | Path,
    log_path: str | Path | None,
    spec: Mapping,
    versions: Mapping,
    home: ArrayLike | None,
    *,
    columns: Sequence[str] | None = None,
    dt: float | None = None,
) -> Path:
    """Parse `dump_path` (+ the thermo of `log_path`) into `out_path` (normally RUN_DIR/run.h5).

    `columns`: the dump's per-atom columns; default: from the dump command echoed in the log (binary)
    or the dump's own header (text). `home`: home aggregate of each atom in ascending id order.
    `dt`: timestep [s]; default from the thermo (dt or time column) or the log's `timestep` command.
    Where the dump has no radius or mass column, /atoms gets those of the spec's material
    (spec_grain_constants), if it has one.
    The file appears under its name only when complete: it is written to a temporary file in the same
    directory and renamed; on any error the temporary file is removed and nothing named `out_path`
    is created. Errors in the inputs raise DustError naming the file (and frame).
    """
    out_path = Path(out_path)
    dump_path = Path(dump_path)
    log = Path(log_path) if log_path is not None else None
    thermo = read_thermo(log) if log is not None else {}
    if columns is None and dump_path.name.endswith(".bin"):
        if log is None:
            raise DustError(f"{dump_path}: a binary dump has no column names; give the log or the columns")
        columns = dump_columns_from_log(log, dump_path)
    step_dt = _resolve_dt(dt, thermo, log)
    # a binary dump is checked end to end (headers and sizes) before anything is written
    n_frames = len(scan_binary_dump(dump_path)) if dump_path.name.endswith(".bin") else 0
    home_arr = None if home is None else np.asarray(home)
    with atomic_path(out_path, fsync=True) as tmp:
        with h5py.File(tmp, "w") as h5:
            h5.attrs["format"] = FORMAT
            h5.attrs["format_version"] = FORMAT_VERSION
            h5.attrs["spec"] = _json(dict(spec))
            h5.attrs["versions"] = _json(dict(versions))
            h5.attrs["dt"] = step_dt
            h5.attrs["dump_file"] = dump_path.name
            h5.attrs["log_file"] = log.name if log is not None else ""
            writer = None
            for fr in read_dump(dump_path, columns):
                if writer is None:
                    h5.attrs["columns"] = _json(list(fr.columns))
                    writer = _Writer(h5, fr, home_arr, step_dt, dump_path, n_frames, spec)
                writer.add(fr)
            if writer is None:
                raise DustError(f"{dump_path}: the dump holds no frame")
            writer.finish()
            gt = h5.create_group("thermo")
            for log_name, values in thermo.items():
                name = thermo_name(log_name)
                ds = gt.create_dataset(name, data=_thermo_values(name, values), track_times=False)
                unit, description = THERMO_COLUMNS.get(name, (None, "a thermo column of the log"))
                _describe(ds, unit, description, **({"log_column": log_name} if log_name != name else {}))
            _describe_frames(h5, writer.extra)
            _write_h5md(h5, step_dt)
    return out_path


def _describe_frames(h5: h5py.File, extra: Mapping[str, int]) -> None:
    """Units and descriptions of /atoms and /frames (DATASETS), and of each extra column."""
    for name, (unit, description) in DATASETS.items():
        if name in h5:
            _describe(h5[name], unit, description)
    for column in extra:
        name = extra_name(column)
        if name in _CHANNEL_WORDS:
            _describe(h5[f"frames/extra/{name}"], "J", f"per grain, its half of each of its contacts': {_CHANNEL_WORDS[name]}",
                      dump_column=column)
        else:
            _describe(h5[f"frames/extra/{name}"], None, "a per-atom column of the dump", dump_column=column)


def _write_h5md(h5: h5py.File, dt: float) -> None:
    """The H5MD view of a written run.h5 (see the module's docstring): hard links and attributes, and
    small datasets only where H5MD needs what the file does not hold (species, observables' step)."""
    meta = h5.create_group("h5md")
    meta.attrs["version"] = np.array(H5MD_VERSION, dtype=np.int32)
    meta.create_group("author").attrs["name"] = "unknown"  # dustcampaign does not know who ran it
    creator = meta.create_group("creator")
    creator.attrs["name"] = "dustcampaign"
    creator.attrs["version"] = _package_version()
    units = meta.create_group("modules").create_group("units")
    units.attrs["version"] = np.array((1, 0), dtype=np.int32)
    units.attrs["system"] = "SI"

    frames, atoms = h5["frames"], h5["atoms"]
    particles = h5.create_group("particles").create_group("all")
    box = particles.create_group("box")
    box.attrs["dimension"] = np.int32(3)
    box.attrs["boundary"] = ["none"] * 3
    elements = {name: _H5MD_ELEMENTS[name] for name in _H5MD_ELEMENTS if name in frames}
    elements.update({f"extra/{name}": name for name in frames.get("extra", ())})
    for name, element in elements.items():
        group = particles.create_group(element)
        group["step"], group["time"], group["value"] = frames["step"], frames["time"], frames[name]
    if "type" in atoms:
        particles["species"] = atoms["type"]
    else:
        species = particles.create_dataset("species", data=np.zeros(len(atoms["id"]), dtype=np.int32),
                                           track_times=False)
        _describe(species, "1", "every grain of one species (the dump has no type)")
    for name in _H5MD_CONSTANTS:
        if name in atoms:
            particles[name] = atoms[name]

    thermo = h5["thermo"]
    if "Step" not in thermo:
        return
    observables = h5.create_group("observables")
    step = time = None
    for name in thermo:
        if name in ("Step", "Time"):
            continue
        group = observables.create_group(name)
        if step is None:
            step = group.create_dataset("step", data=np.rint(thermo["Step"][()]).astype(np.int64),
                                        track_times=False)
            time = group.create_dataset("time", data=step[()] * dt, track_times=False)
            _describe(step, "1", "timestep number of each thermo line")
            _describe(time, "s", "time of each thermo line, step * dt")
        else:
            group["step"], group["time"] = step, time
        group["value"] = thermo[name]


def _package_version() -> str:
    try:
        return importlib.metadata.version("dustcampaign")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


# ---------------------------------------------------------------------------
# reading
# ---------------------------------------------------------------------------
@dataclass
class RunFrame:
    """One frame of run.h5; rows follow RunFile.ids (NaN and id -1 where an atom is absent)."""

    index: int
    step: int
    time: float
    ids: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray | None
    omegas: np.ndarray | None
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def present(self) -> np.ndarray:
        return self.ids >= 0


class RunFile:
    """Read access to run.h5; use as a context manager. Frames are read one at a time. Files of every
    format version read the same: thermo columns and extra per-atom columns under their full names
    (thermo_name, extra_name), whatever names the file stores them under."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self.h5 = h5py.File(self.path, "r")
        except (OSError, FileNotFoundError) as exc:
            raise DustError(f"cannot open {self.path}: {exc}; is it a run.h5 written by dustcampaign?") from None
        if self.h5.attrs.get("format") != FORMAT:
            self.h5.close()
            raise DustError(f"{self.path} is not a dustcampaign run file (attribute format != {FORMAT!r})")

    def __enter__(self) -> RunFile:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self.h5.close()

    @property
    def spec(self) -> dict:
        return json.loads(self.h5.attrs["spec"])

    @property
    def versions(self) -> dict:
        return json.loads(self.h5.attrs["versions"])

    @property
    def columns(self) -> list[str]:
        return json.loads(self.h5.attrs["columns"])

    @property
    def dt(self) -> float:
        return float(self.h5.attrs["dt"])

    @property
    def n_frames(self) -> int:
        return int(self.h5["frames/step"].shape[0])

    @property
    def ids(self) -> np.ndarray:
        return self.h5["atoms/id"][()]

    def atoms(self, name: str) -> np.ndarray | None:
        """A per-atom constant (home, radius, mass, type) or None if the file has none."""
        key = f"atoms/{name}"
        return self.h5[key][()] if key in self.h5 else None

    def _stored_extra(self) -> dict[str, str]:
        """Full name (extra_name) -> the name the file stores the extra column under."""
        return {extra_name(c): c for c in self.h5["frames/extra"]} if "frames/extra" in self.h5 else {}

    @property
    def times(self) -> np.ndarray:
        return self.h5["frames/time"][()]

    @property
    def steps(self) -> np.ndarray:
        return self.h5["frames/step"][()]

    @property
    def extra_names(self) -> list[str]:
        """The extra per-atom columns, by full name (w_fn ... e_pot for the energy channels)."""
        return sorted(self._stored_extra())

    def thermo(self) -> dict[str, np.ndarray]:
        """The thermo columns by full name (Time, e_kin, ..., n_fragments, n_atoms), in the file's order."""
        return {thermo_name(k): v[()] for k, v in self.h5["thermo"].items()}

    def frame(self, i: int, extra: Sequence[str] | None = None) -> RunFrame:
        """Frame `i`; `extra` selects extra columns by full name, or by their dump name (default all)."""
        g = self.h5["frames"]
        stored = self._stored_extra()
        names = sorted(stored) if extra is None else list(extra)
        return RunFrame(
            index=i,
            step=int(g["step"][i]),
            time=float(g["time"][i]),
            ids=g["ids"][i],
            positions=g["positions"][i],
            velocities=g["velocities"][i] if "velocities" in g else None,
            omegas=g["omegas"][i] if "omegas" in g else None,
            extra={n: g["extra"][stored.get(extra_name(n), n)][i] for n in names},
        )

    def frames(self, extra: Sequence[str] | None = None) -> Iterator[RunFrame]:
        for i in range(self.n_frames):
            yield self.frame(i, extra)


def iter_frames(path: str | Path, extra: Sequence[str] | None = None) -> Iterator[RunFrame]:
    """Stream the frames of a run.h5, one in memory at a time."""
    with RunFile(path) as rf:
        yield from rf.frames(extra)


def check_layout(path: str | Path) -> None:
    """Open a run.h5 and check that it holds the layout above: its JSON attributes parse and every
    dataset has the shape the frame count F, atom count N and thermo length T give it. Reads no data;
    DustError naming the file and the first dataset that is off."""
    with RunFile(path) as rf:
        try:
            _check_layout(rf.h5)
        except DustError as exc:
            raise DustError(f"{rf.path}: {exc}") from None
        except (OSError, KeyError, ValueError, TypeError) as exc:  # h5py's errors for a damaged file
            raise DustError(f"{rf.path}: unreadable ({exc})") from None


def _check_layout(h5: h5py.File) -> None:
    for attr in ("spec", "versions", "columns"):
        json.loads(h5.attrs[attr])

    def shape(name: str) -> tuple[int, ...]:
        item = h5.get(name)
        if not isinstance(item, h5py.Dataset):
            raise DustError(f"no dataset {name}")
        return item.shape

    def expect(name: str, wanted: tuple[int, ...]) -> None:
        if shape(name) != wanted:
            raise DustError(f"dataset {name} has shape {shape(name)}, expected {wanted}")

    atom_axis, frame_axis = shape("atoms/id"), shape("frames/step")
    if len(atom_axis) != 1 or len(frame_axis) != 1 or frame_axis[0] == 0:
        raise DustError(f"no atom axis or no frame (atoms/id {atom_axis}, frames/step {frame_axis})")
    (n,), (f,) = atom_axis, frame_axis
    for name in ("home", "radius", "mass", "type"):
        if f"atoms/{name}" in h5:
            expect(f"atoms/{name}", (n,))
    expect("frames/time", (f,))
    expect("frames/box", (f, 3, 2))
    expect("frames/ids", (f, n))
    expect("frames/positions", (f, n, 3))
    for name in ("velocities", "omegas"):
        if f"frames/{name}" in h5:
            expect(f"frames/{name}", (f, n, 3))
    for name in h5["frames/extra"] if "frames/extra" in h5 else ():
        expect(f"frames/extra/{name}", (f, n))
    if not isinstance(h5.get("thermo"), h5py.Group):
        raise DustError("no thermo group")
    lengths = {shape(f"thermo/{name}") for name in h5["thermo"]}
    if len(lengths) > 1 or any(len(s) != 1 for s in lengths):
        raise DustError(f"thermo columns of shapes {sorted(lengths)}, expected one length")
