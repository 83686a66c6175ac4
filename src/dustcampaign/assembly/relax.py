"""Relax a built aggregate in the liggghts-dust engine (damped, until the kinetic energy is negligible).

It renders liggghts_templates/relax.lmp.j2 and runs it through `engine.run_deck`; it must not change
which grains touch which: a relaxation that breaks or makes contacts, or leaves overlaps away from
delta_0, is reported as a DustError rather than stored.

Protocol (`relax_spec` holds every number, so the cache key changes when any of them does): the grains
start at rest where the builder put them (touching grains at 2r - delta_0, i.e. at the force-free
equilibrium of Eq. 6); they are integrated with the full contact model (static friction, A = A_orig)
plus a global viscous drag `fix viscous` of time constant `damping_time`, for `min_steps`, then in
blocks of `block_steps` until the kinetic energy (translational + rotational) falls below
`ke_tol_per_grain_ebreak` * N * E_break, for at most `max_blocks` blocks. Afterwards every contact's
overlap must lie within `overlap_tolerance` * delta_0 of delta_0.
"""

from __future__ import annotations

import math
import re
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..engine.decks import render_deck
from ..engine.launch import engine_version, first_error, run_deck
from ..errors import DustError
from ..io.dumps import read_binary_dump
from ..model.contact_model import contact_params
from .aggregate import Aggregate, find_contacts
from .datafile import write_data_file

RELAX_PROTOCOL = "viscous-ke-v1"
DEFAULTS = {
    "dt": 50e-12,  # [s], the paper's step
    "damping_time": 10e-9,  # m / gamma of fix viscous [s], ~13 Rayleigh times
    "min_steps": 2000,
    "block_steps": 1000,
    "max_blocks": 200,
    "ke_tol_per_grain_ebreak": 1e-6,  # stop when E_kin + E_rot < this * N * E_break
    "overlap_tolerance": 0.01,  # |delta - delta_0| <= this * delta_0 for every contact afterwards
    "skin_in_r": 0.3,  # neighbour skin [grain radii]
    "box_pad_in_r": 10.0,  # box = bounding box + this many radii each side
}
DUMP_COLUMNS = ("id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz")


def relax_spec(**options) -> dict:
    """The relaxation protocol and engine that determine a relaxed aggregate (part of its cache key).

    Options override `DEFAULTS`; unknown names are an error. Needs the engine (for its version).
    """
    unknown = sorted(set(options) - set(DEFAULTS))
    if unknown:
        raise DustError(f"relax: unknown option '{unknown[0]}' (known: {', '.join(DEFAULTS)})")
    params = {**DEFAULTS, **{k: float(v) if isinstance(DEFAULTS[k], float) else int(v) for k, v in options.items()}}
    return {"protocol": RELAX_PROTOCOL, **params, "engine": engine_version()}


def relax_aggregate(agg: Aggregate, workdir: str | Path | None = None, niceness: int = 0, **options) -> Aggregate:
    """Relax `agg` in liggghts-dust and return the relaxed copy (relaxed=True, relax_info filled).

    `workdir` keeps the deck, data file, log and dump (a temporary directory otherwise).
    DustError if the engine fails, the kinetic energy does not settle, or contacts change.
    """
    spec = relax_spec(**options)
    if workdir is None:
        with tempfile.TemporaryDirectory(prefix="dust-relax-") as tmp:
            return _relax_in(agg, Path(tmp), spec, niceness)
    return _relax_in(agg, Path(workdir), spec, niceness)


_FINAL = re.compile(r"^dustcampaign relax: step (\d+) kinetic energy (\S+) J\s*$", re.M)


def _final_state(log_path: Path) -> tuple[int, float]:
    """(steps, kinetic energy [J]) from the deck's closing `print` line; (-1, nan) if absent."""
    try:
        match = _FINAL.search(Path(log_path).read_text(errors="replace"))
    except OSError:
        match = None
    if not match:
        return -1, math.nan
    return int(match.group(1)), float(match.group(2))


def _relax_in(agg: Aggregate, workdir: Path, spec: dict, niceness: int) -> Aggregate:
    """Write data file and deck into workdir, run the engine, read and check the relaxed grains."""
    mat = agg.material
    r = mat.grain_radius
    workdir.mkdir(parents=True, exist_ok=True)
    pos = agg.positions
    pad = spec["box_pad_in_r"] * r
    box = np.stack([pos.min(axis=0) - pad, pos.max(axis=0) + pad], axis=1)
    write_data_file(workdir / "aggregate.data", pos, r, mat.density, box=box)
    ke_tol = spec["ke_tol_per_grain_ebreak"] * agg.n_grains * mat.e_break
    params = {
        "data_file": Path("aggregate.data"),
        "dump_file": Path("relaxed.bin"),
        "skin": spec["skin_in_r"] * r,
        "contact": contact_params(mat, energy=False),
        "dt": spec["dt"],
        "viscous": mat.grain_mass / spec["damping_time"],
        "min_steps": spec["min_steps"],
        "block_steps": spec["block_steps"],
        "max_blocks": spec["max_blocks"],
        "ke_tol": ke_tol,
    }
    deck = render_deck("relax.lmp.j2", params)
    run = run_deck(deck, workdir, deck_name="relax.lmp", niceness=niceness)
    if not run.ok:
        err = first_error(run.log_path) or first_error(run.screen_path) or f"exit code {run.returncode}"
        raise DustError(f"relax: the engine failed in {workdir}: {err}")
    frames = list(read_binary_dump(workdir / "relaxed.bin", DUMP_COLUMNS))
    if len(frames) != 1 or frames[0].natoms != agg.n_grains:
        raise DustError(f"relax: {workdir}/relaxed.bin does not hold one frame of {agg.n_grains} grains")
    new_pos = frames[0].vector(("x", "y", "z")).copy()
    steps, ke = _final_state(run.log_path)
    if not ke < ke_tol:
        raise DustError(
            f"relax: kinetic energy {ke:.3g} J still above {ke_tol:.3g} J after {steps} steps "
            f"(log {run.log_path}); raise max_blocks or damping"
        )
    before, _ = find_contacts(pos, r)
    after, overlaps = find_contacts(new_pos, r)
    if not np.array_equal(before, after):
        raise DustError(
            f"relax: contacts changed during relaxation ({len(before)} before, {len(after)} after; "
            f"log {run.log_path})"
        )
    delta0 = mat.equilibrium_overlap
    dev = float(np.max(np.abs(overlaps - delta0))) if len(overlaps) else 0.0
    if dev > spec["overlap_tolerance"] * delta0:
        raise DustError(
            f"relax: an overlap sits {dev:.3g} m away from delta_0 = {delta0:.3g} m after relaxation "
            f"(tolerance {spec['overlap_tolerance']} delta_0; log {run.log_path})"
        )
    info = {
        **spec,
        "steps": steps,
        "final_kinetic_energy_J": ke,
        "kinetic_energy_tolerance_J": ke_tol,
        "max_overlap_deviation_m": dev,
        "max_displacement_m": float(np.max(np.linalg.norm(new_pos - pos, axis=1))),
    }
    return replace(agg, positions=new_pos, relaxed=True, relax_info=info, path=None)
