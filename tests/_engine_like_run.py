"""A tiny run's dump and log with the columns and thermo names the collision deck gives the engine
(liggghts_templates/collision.lmp.j2): no radius or mass in the dump, the per-grain channels as
f_dust_energy[1..6], and the log's header names Atoms and n_fragme (LIGGGHTS cuts v_n_fragments to 8
characters). tests/data/run_format2.h5 is this run as the run.h5 writer of format 2 wrote it
(tests/data/make_run_format2.py), to check that files of that format read as the new ones do."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dustcampaign.channels import ENERGY_COLUMNS
from dustcampaign.testing import MASS, R, two_clusters, write_binary_dump, write_log

DUMP_COLUMNS = ["id", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz",
                *(c.per_atom for c in ENERGY_COLUMNS[:6])]
SPEC = {"material": {"grain_radius": R, "density": 2000.0, "name": "silica"}, "n_grains": 10, "velocity": 10.0}
VERSIONS = {"code": "format2-fixture", "engine": "synthetic"}
DT = 5e-11


def write_inputs(workdir: Path) -> tuple[Path, Path, np.ndarray]:
    """(dump, log, home) of two clusters of 10 grains whose speed decays, 60/40 into w_fn and w_fs, over
    four frames; one cluster scatters at the last frame."""
    x0, home = two_clusters(10, seed=5)
    n = len(x0)
    sign = np.where(home == 0, 1.0, -1.0)
    rng = np.random.default_rng(7)
    e0 = 0.5 * MASS * n * 5.0**2
    frames, rows = [], []
    for k, step in enumerate(range(0, 8001, 2000)):
        speed = 5.0 * np.exp(-step * DT / 1e-7)
        x = x0 + (rng.normal(scale=3 * R, size=x0.shape) * (home == 1)[:, None] if k == 4 else 0.0)
        v = np.zeros((n, 3))
        v[:, 0] = sign * speed
        lost = e0 - 0.5 * MASS * n * speed**2
        per_grain = np.column_stack([np.full(n, -0.6 * lost / n), np.full(n, -0.4 * lost / n), np.zeros((n, 3)),
                                     np.full(n, -1e-19)])
        frames.append((step, np.column_stack([np.arange(1, n + 1), x, v, np.zeros((n, 3)), per_grain])))
        n1, n2, fragments = (10, 10, 2) if k < 4 else (10, 1, 11)
        rows.append([step, step * DT, n, e0 - lost, 0.0, -1e-19 * n, -0.6 * lost, -0.4 * lost, 0.0, 0.0, 0.0,
                     0.0, e0, fragments, n1, n2, 0.0, 0.0])
    names = ["Step", "Time", "Atoms", "e_kin", "e_rot", "e_pot", "w_fn", "w_fs", "w_tr", "w_ts", "w_tt", "e_spring",
             "e_total", "n_fragme", "n1", "n2", "e_int1", "e_int2"]
    thermo = {name: np.array([row[i] for row in rows], dtype=float) for i, name in enumerate(names)}
    workdir.mkdir(parents=True, exist_ok=True)
    dump = write_binary_dump(workdir / "frames.bin", frames)
    log = write_log(workdir / "log.liggghts", "frames.bin", DUMP_COLUMNS, thermo, DT)
    return dump, log, home
