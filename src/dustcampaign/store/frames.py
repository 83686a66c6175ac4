"""Frame excerpts: a few frames of one run of a campaign, kept beside its records, so that the paper's
Figs. 2-5 (snapshots; grain, contact and kinetic-energy density) can be drawn from results/ alone.

`RECORDS/<campaign>/frames/<run-id>.h5` holds the frames of the campaign's figure run nearest
EXCERPT_TIMES (and its last frame), in run.h5's layout (io.runfile), so that RunFile, the snapshots
and the density maps read it as they read a run.h5. It keeps positions, velocities and angular
velocities as float32 (a relative rounding of 6e-8: about 1e-12 m at the box's 1e-4 m, a thousandth
of the contact tolerance), the atoms' ids, home aggregate, radius and mass, and no per-atom energy
columns and no thermo (the run's record has the thermo); datasets gzip-compressed; its `sha256` attribute
is the digest of every dataset's values, checked (with its layout, and by reading every dataset) before
it is drawn from: an excerpt that fails is damaged, never drawn from, and `campaign export` writes it again.

The figure run is the first of FIGURE_SETS the campaign holds, at its highest damping and lowest
orientation seed: the paper's Figs. 2-5 show N = 3750 at 10 m/s and A_orig. Measured: that run's
excerpt (7500 grains, 8 frames) takes about 1.6 MB.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import h5py
import numpy as np

from ..errors import DustError
from ..io.atomic import atomic_path
from ..io.runfile import RunFile, check_layout
from .store import RUN_FILE, SPEC_FILE, Store

__all__ = ["FIGURE_SETS", "EXCERPT_TIMES", "figure_run", "excerpt_dir", "write_excerpt", "excerpt_problem",
           "campaign_excerpt", "export_excerpt"]

# the sets whose run the figures show, in order of preference: the paper's Figs. 2-5, then Table 1's set
FIGURE_SETS = ({"n_grains": 3750, "velocity": 10.0, "damping_ratio": 1.0},
               {"n_grains": 1250, "velocity": 20.0, "damping_ratio": 1.0},
               {"n_grains": 1250, "velocity": 20.0})
# Fig. 2 (a-e: 0, 2, 4, 10, 50 us) and Figs. 3-5 (0, 1, 2, 3, 10 us) [s after the first frame]
EXCERPT_TIMES = (0.0, 1e-6, 2e-6, 3e-6, 4e-6, 10e-6, 50e-6)
FRAMES_DIR = "frames"
_ATTRS = ("format", "format_version", "spec", "versions", "columns", "dt", "dump_file", "log_file")
_VECTORS = ("positions", "velocities", "omegas")
DIGEST_ATTR = "sha256"  # of the excerpt's datasets (_datasets_digest); excerpts written before it have none


def figure_run(runs: Mapping[str, Mapping]) -> str | None:
    """The figure run among `runs` ({run id: its spec, or any mapping with n_grains, velocity,
    damping_ratio and orientation_seed}): in the first of FIGURE_SETS that has one, the run of the
    highest damping and lowest orientation seed; None if no set has one."""
    for wanted in FIGURE_SETS:
        match = [(-float(s["damping_ratio"]), int(s["orientation_seed"]), run_id) for run_id, s in runs.items()
                 if all(np.isclose(float(s[key]), value) for key, value in wanted.items())]
        if match:
            return min(match)[2]
    return None


def excerpt_dir(records_dir: str | Path, campaign: str) -> Path:
    return Path(records_dir) / campaign / FRAMES_DIR


def _excerpt_frames(times: np.ndarray, wanted: Sequence[float]) -> list[int]:
    """The frames nearest each wanted time within the run, and the last frame; sorted, once each."""
    t = times - times[0]
    chosen = {int(np.argmin(np.abs(t - w))) for w in wanted if w <= t[-1]}
    return sorted(chosen | {len(t) - 1})


def write_excerpt(run_h5: str | Path, out_path: str | Path, times: Sequence[float] = EXCERPT_TIMES) -> Path:
    """Write the excerpt of run.h5 `run_h5` (the frames nearest `times`, see the module docstring) to
    `out_path`, atomically."""
    out_path = Path(out_path)
    with RunFile(run_h5) as rf, atomic_path(out_path) as tmp, h5py.File(tmp, "w") as out:
        src = rf.h5
        for name in _ATTRS:
            if name in src.attrs:
                out.attrs[name] = src.attrs[name]
        out.attrs["excerpt_of"] = f"{Path(run_h5).parent.name}/{Path(run_h5).name}"
        keep = _excerpt_frames(rf.times, times)
        out.attrs["excerpt_frames"] = np.array(keep, dtype=np.int64)
        atoms = out.create_group("atoms")
        for name, values in src["atoms"].items():
            atoms.create_dataset(name, data=values[()], track_times=False)
        frames = out.create_group("frames")
        for name in ("step", "time", "box"):
            frames.create_dataset(name, data=src["frames"][name][keep], track_times=False)
        options = {"compression": "gzip", "shuffle": True, "track_times": False}
        frames.create_dataset("ids", data=src["frames/ids"][keep].astype(np.int32), **options)
        for name in _VECTORS:
            if name in src["frames"]:
                frames.create_dataset(name, data=src["frames"][name][keep].astype(np.float32), **options)
        out.create_group("thermo")
        out.attrs[DIGEST_ATTR] = _datasets_digest(out)
    return out_path


def _datasets_digest(h5: h5py.File) -> str:
    """SHA-256 of every dataset of `h5`, by name: its name, dtype, shape and values (all of them read)."""
    names: list[str] = []
    h5.visititems(lambda name, item: names.append(name) if isinstance(item, h5py.Dataset) else None)
    digest = hashlib.sha256()
    for name in sorted(names):
        values = np.ascontiguousarray(h5[name][()])
        digest.update(f"{name}:{values.dtype.str}:{values.shape};".encode())
        digest.update(values.tobytes())
    return digest.hexdigest()


def excerpt_problem(path: str | Path) -> str | None:
    """Why the frame excerpt in `path` cannot be drawn from (missing, truncated, a dataset unreadable or
    off its layout, its values not those of its digest), naming the file; None if it can."""
    try:
        check_layout(path)
        with h5py.File(path, "r") as h5:
            digest, expected = _datasets_digest(h5), h5.attrs.get(DIGEST_ATTR)
    except DustError as exc:
        return str(exc)
    except (OSError, RuntimeError, ValueError, KeyError, TypeError) as exc:  # h5py's errors for a damaged chunk
        return f"{path}: damaged frame excerpt, unreadable ({exc})"
    if expected is not None and expected != digest:
        return f"{path}: damaged frame excerpt (its frames do not match its SHA-256)"
    return None


def campaign_excerpt(records_dir: str | Path, campaign: str) -> tuple[tuple[str, Path] | None, list[str]]:
    """((run id, path) of the campaign's frame excerpt in records_dir, or None if it has no usable one,
    why each other excerpt there cannot be used: excerpt_problem)."""
    found, problems = None, []
    for path in sorted(excerpt_dir(records_dir, campaign).glob("*.h5")):
        problem = excerpt_problem(path)
        if problem:
            problems.append(problem)
        elif found is None:
            found = (path.stem, path)
    return found, problems


def export_excerpt(store: Store, campaign: str, run_ids: Sequence[str], records_dir: str | Path) -> Path | None:
    """Write the excerpt of the figure run among the done runs `run_ids` of `campaign` unless a
    sound one (excerpt_problem) is there, and remove excerpts of other runs; returns its path, or None if no done
    run is in FIGURE_SETS."""
    specs = {}
    for run_id in dict.fromkeys(run_ids):
        if store.inspect(run_id).state == "done":
            specs[run_id] = json.loads((store.run_dir(run_id) / SPEC_FILE).read_text())["spec"]
    run_id = figure_run(specs)
    if run_id is None:
        return None
    folder = excerpt_dir(records_dir, campaign)
    path = folder / f"{run_id}.h5"
    if excerpt_problem(path):  # absent or damaged
        write_excerpt(store.run_dir(run_id) / RUN_FILE, path)
    for other in folder.glob("*.h5"):
        if other != path:
            other.unlink()
    return path
