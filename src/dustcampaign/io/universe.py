"""A run's run.h5 as an MDAnalysis Universe, in one call: `universe(path)`.

MDAnalysis reads H5MD trajectories but not a topology from them, and its unit table knows neither metres
nor seconds, so `MDAnalysis.Universe("run.h5")` fails. `universe` builds the topology from /atoms (ids,
radii, masses, the home aggregate of each grain as its residue and segment: 0 or 1) and reads the frames
with MDAnalysis' own H5MD reader, subclassed here with SI units added to its table (MDAnalysis itself is
left as it is) and without conversion: positions in m, velocities in m/s, time in s, masses in kg, radii
in m, whatever names MDAnalysis gives its units (its analyses that assume Å and ps need a factor). Rows
of grains absent from a frame (removed as having left for good) are NaN, as in run.h5.

MDAnalysis is an optional dependency (`pip install 'dustcampaign[mdanalysis]'`).
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np

from ..errors import DustError
from .runfile import RunFile, spec_grain_constants

# the units of run.h5 (io.runfile), as MDAnalysis' H5MD reader looks them up: name in file -> its name
_SI_UNITS = {"length": {"m": "m"}, "velocity": {"m s-1": "m/s"}, "time": {"s": "s"}, "force": {"N": "N"}}


@functools.cache
def _reader_class():
    from MDAnalysis.coordinates.H5MD import H5MDReader

    class RunH5Reader(H5MDReader):
        """MDAnalysis' H5MD reader with run.h5's SI units in its unit table (no conversion is done)."""

        format = "DUSTCAMPAIGN-RUN"  # never guessed from a file name: `universe` names this class itself
        _unit_translation = {kind: {**table, **_SI_UNITS.get(kind, {})}
                             for kind, table in H5MDReader._unit_translation.items()}

    return RunH5Reader


def universe(path: str | Path):
    """The MDAnalysis Universe of a run: `path` is a run directory (holding run.h5) or a run.h5 file.

    Atoms follow /atoms/id; each has `radii` [m] and `masses` [kg] and, with home labels, the residue and
    segment of its home aggregate (`u.select_atoms("resid 1")`: the grains that started in aggregate 0).
    The trajectory is read lazily, frame by frame, in SI units (`convert_units=False`)."""
    try:
        import MDAnalysis as mda
    except ImportError:
        raise DustError("universe() needs MDAnalysis: pip install 'dustcampaign[mdanalysis]'") from None
    path = Path(path)
    run_h5 = path / "run.h5" if path.is_dir() else path
    with RunFile(run_h5) as rf:
        ids = rf.ids
        radius, mass, home = rf.atoms("radius"), rf.atoms("mass"), rf.atoms("home")
        n = len(ids)
        from_spec = spec_grain_constants(rf.spec, n)  # run files of format 2 hold no radius or mass
    if radius is None and from_spec is not None:
        radius = from_spec[0]
    if mass is None and from_spec is not None:
        mass = from_spec[1]
    groups = home.astype(np.int64) if home is not None else np.zeros(n, dtype=np.int64)
    n_groups = int(groups.max()) + 1 if n else 1
    u = mda.Universe.empty(n, n_residues=n_groups, n_segments=n_groups, atom_resindex=groups,
                           residue_segindex=np.arange(n_groups), trajectory=False)
    u.add_TopologyAttr("ids", ids)
    u.add_TopologyAttr("resids", np.arange(1, n_groups + 1))
    u.add_TopologyAttr("segids", [f"home{k}" for k in range(n_groups)])
    u.add_TopologyAttr("types", ["grain"] * n)
    if radius is not None:
        u.add_TopologyAttr("radii", radius)
    if mass is not None:
        u.add_TopologyAttr("masses", mass)
    u.load_new(str(run_h5), format=_reader_class(), convert_units=False)
    return u
