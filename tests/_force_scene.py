"""The fixed scene of the force regression test (tests/test_force_regression.py) and its variants.

A jittered FCC block of 192 silica grains, each touching up to 12 others at overlaps around δ0 (a
fifth of them slightly larger, so that unequal radii and masses meet), sheared at ±1 m/s with 0.3 m/s
of random motion (some contacts break, most hold) and random spins of 2e7 rad/s (the sliding and
rolling springs slip within the window; a tenth of the grains spin at 3e8 rad/s, which makes the
twisting springs slip too).
It runs 40 steps of 50 ps and dumps forces, torques and, with energy on, the seven energy columns
at steps 0 (setup's recomputation: the loop's UPDATE = 0 path), 20 and 40.

Each physics variant runs with the energy channels off, on with thermo only at the dump steps (the
loop's ENERGY = 1 path between them) and on with thermo every step (ENERGY = 2 throughout).

The scene (tests/data/force_scene.data) and the reference (tests/data/force_reference.npz) are
written by tests/data/make_force_reference.py; run it only when the physics is meant to change.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dustcampaign.assembly.datafile import write_data_file
from dustcampaign.engine import launch as engine
from dustcampaign.engine.decks import render_deck
from dustcampaign.io.dumps import read_binary_dump
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import SILICA

DATA = Path(__file__).parent / "data"
SCENE_FILE = DATA / "force_scene.data"
REFERENCE_FILE = DATA / "force_reference.npz"

MATERIAL = SILICA.with_factor(0.5)  # the campaigns' default reading of Y
DT = 50e-12
STEPS = 40
DUMP_EVERY = 20
FORCE_COLUMNS = ("fx", "fy", "fz", "tqx", "tqy", "tqz")
ENERGY_COLUMNS = tuple(f"f_dust_energy[{k}]" for k in range(1, 8))

# physics variant -> contact_params keywords (static springs, elastic reset and all channels unless said)
VARIANTS = {
    "static_elastic": {"spring_reset": "elastic"},
    "static_total": {"spring_reset": "total"},
    "kinetic": {"friction": "kinetic"},
    "static_sliding_only": {"spring_reset": "elastic", "rolling": False, "twisting": False,
                            "tangential_youngs_factor": 1.5, "spring_damping": 0.5 * MATERIAL.damping_a_orig},
    "kinetic_no_sliding": {"friction": "kinetic", "sliding": False, "kinetic_reg": 4.0,
                           "damping_a": 0.5 * MATERIAL.damping_a_orig},
    # the readings added later (their reference arrays were added beside the ones above, which stayed)
    "static_history": {"spring_reset": "history"},
    "cdt_static_sliding": {"rolling_twisting_friction": "cdt"},
    "cdt_kinetic_sliding": {"friction": "kinetic", "rolling_twisting_friction": "cdt"},
    "critical_springs": {"sliding_stiffness": "critical", "twisting_stiffness": "critical"},
    "stiffness_factors": {"sliding_stiffness_factor": 5.0, "twisting_stiffness_factor": 3.0, "spring_reset": "total"},
}
# energy setting -> (energy channels on, thermo interval in steps)
ENERGY_SETTINGS = {"off": (False, STEPS), "sparse": (True, STEPS), "every_step": (True, 1)}


def make_scene(path: Path = SCENE_FILE, seed: int = 11) -> Path:
    """Write the scene's data file (the committed one is the reference's input: do not rewrite it
    unless the reference is rewritten too)."""
    rng = np.random.default_rng(seed)
    r = MATERIAL.grain_radius
    lattice = np.sqrt(2.0) * (2.0 * r - MATERIAL.equilibrium_overlap)  # nearest neighbours at 2r - δ0
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    cells = np.array([[i, j, k] for i in range(4) for j in range(4) for k in range(3)], dtype=float)
    pos = ((cells[:, None, :] + basis[None, :, :]).reshape(-1, 3)) * lattice
    pos += rng.normal(scale=0.2 * MATERIAL.equilibrium_overlap, size=pos.shape)
    pos -= pos.mean(axis=0)
    n = len(pos)
    radius = np.where(rng.random(n) < 0.2, r * (1.0 + 3e-4), r)
    height = np.abs(pos[:, 2]).max()
    vel = rng.normal(scale=0.3, size=(n, 3))
    vel[:, 0] += 1.0 * pos[:, 2] / height
    omega = rng.normal(scale=2e7, size=(n, 3))
    fast = rng.random(n) < 0.1
    omega[fast] = rng.normal(scale=3e8, size=(int(fast.sum()), 3))
    return write_data_file(path, pos, radius, MATERIAL.density, velocities=vel, omegas=omega)


def contact(variant: str, energy: bool) -> dict:
    return contact_params(MATERIAL, **{"energy": energy, **VARIANTS[variant]})


def run_variant(variant: str, setting: str, workdir: Path) -> dict[str, np.ndarray]:
    """The scene with one physics variant and energy setting (see `run_scene`)."""
    energy, thermo_every = ENERGY_SETTINGS[setting]
    return run_scene(contact(variant, energy), thermo_every, Path(workdir) / f"{variant}-{setting}")


def run_scene(contact: dict, thermo_every: int, workdir: Path, skin: float = 0.3, ranks: int = 1,
              engine_binary: Path | None = None, split: str | None = None) -> dict[str, np.ndarray]:
    """Run the scene (neighbour skin in grain radii, on `ranks` MPI ranks): {"steps": (frames,),
    "forces": (frames, N, 6) [, "energy": (frames, N, 7) with energy on]}, rows by atom id. `split`: deck
    commands between two runs of half the steps each (the first frame of a step dumped twice is kept)."""
    params = {"data_file": SCENE_FILE, "skin": skin * MATERIAL.grain_radius, "dt": DT, "steps": STEPS,
              "thermo_every": thermo_every, "dump_file": None, "contact": contact, "builtin": None,
              "force_dump": Path("forces.bin"), "force_every": DUMP_EVERY}
    deck = render_deck("cluster_scene.j2", params)
    if split is not None:
        deck = deck.replace(f"run             {STEPS}", f"run             {STEPS // 2}\n{split}\nrun             {STEPS // 2}")
    run = engine.run_deck(deck, workdir, ranks=ranks, engine=engine_binary)
    if not run.ok:
        raise RuntimeError(f"{workdir.name}: {engine.first_error(run.log_path) or run.returncode}")
    columns = ("id",) + FORCE_COLUMNS + (ENERGY_COLUMNS if contact["energy"] else ())
    frames, steps = [], set()
    for frame in read_binary_dump(workdir / "forces.bin", columns):  # a step dumped twice: its first frame
        if frame.timestep not in steps:
            steps.add(frame.timestep)
            frames.append(frame)
    out = {"steps": np.array([frame.timestep for frame in frames]),
           "forces": np.stack([frame.vector(FORCE_COLUMNS) for frame in frames])}
    if contact["energy"]:
        out["energy"] = np.stack([frame.vector(ENERGY_COLUMNS) for frame in frames])
    return out


def write_reference(workdir: Path, path: Path = REFERENCE_FILE, only_new: bool = False) -> Path:
    """Run every physics variant once with energy on (sparse thermo) and keep its forces, torques and
    energy columns; `only_new`: keep the arrays `path` holds and run only the variants it lacks."""
    arrays = {}
    if only_new:
        with np.load(path) as old:
            arrays = {key: old[key] for key in old.files}
    for variant in VARIANTS:
        if f"{variant}/forces" in arrays:
            continue
        result = run_variant(variant, "sparse", workdir)
        arrays[f"{variant}/steps"] = result["steps"]
        arrays[f"{variant}/forces"] = result["forces"]
        arrays[f"{variant}/energy"] = result["energy"]
    np.savez_compressed(path, **arrays)
    return path
