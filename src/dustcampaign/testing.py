"""Synthetic inputs for the tests and the benchmarks: packed clusters, LIGGGHTS-layout binary dumps
and logs, committed runs. Helpers only: no other module of the package imports this one."""

from __future__ import annotations

import struct
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

R = 0.76e-6
DELTA0 = 0.478e-9
RHO = 2000.0
MASS = 4.0 / 3.0 * np.pi * R**3 * RHO


def random_cluster(n: int, seed: int = 0, r: float = R, overlap: float = DELTA0) -> np.ndarray:
    """A random hit-and-stick cluster of n grains: each new grain touches a random earlier one at
    centre distance 2r - overlap, in a random direction, and overlaps no other (positions (n, 3))."""
    rng = np.random.default_rng(seed)
    x = np.zeros((n, 3))
    d = 2 * r - overlap
    k = 1
    while k < n:
        j = rng.integers(k)
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        p = x[j] + d * u
        dist = np.linalg.norm(x[:k] - p, axis=1)
        dist[j] = np.inf
        if dist.min() >= d:
            x[k] = p
            k += 1
    return x - x.mean(axis=0)


def two_clusters(n: int, seed: int = 0, gap: float = 0.2e-6) -> tuple[np.ndarray, np.ndarray]:
    """Two clusters of n grains on the x axis, separated by `gap`; returns (positions, home labels)."""
    a = random_cluster(n, seed)
    b = random_cluster(n, seed + 1)
    shift = (a[:, 0].max() - b[:, 0].min()) + 2 * R + gap
    b[:, 0] += shift
    x = np.vstack([a, b])
    x -= x.mean(axis=0)
    return x, np.repeat([0, 1], n)


def binary_frame(timestep: int, data: np.ndarray, box=None, nchunks: int = 1, tilt=None) -> bytes:
    """One frame in the LIGGGHTS 3.8 binary `dump custom` layout (see dustcampaign.io.dumps)."""
    natoms, size_one = data.shape
    box = np.array([[-1e-4, 1e-4]] * 3) if box is None else np.asarray(box)
    out = [struct.pack("=qqi6i6d", timestep, natoms, 1 if tilt is not None else 0, 1, 1, 1, 1, 1, 1,
                       *box.ravel())]
    if tilt is not None:
        out.append(struct.pack("=3d", *tilt))
    out.append(struct.pack("=ii", size_one, nchunks))
    for part in np.array_split(np.ascontiguousarray(data, dtype=np.float64), nchunks):
        out.append(struct.pack("=i", part.size))
        out.append(part.tobytes())
    return b"".join(out)


def write_binary_dump(path: Path, frames: Iterable[tuple[int, np.ndarray]], nchunks: int = 1) -> Path:
    with open(path, "wb") as fh:
        for step, data in frames:
            fh.write(binary_frame(step, data, nchunks=nchunks))
    return path


def write_log(path: Path, dump_name: str, columns: Sequence[str], thermo: dict[str, np.ndarray],
              dt: float = 5e-11) -> Path:
    """A LIGGGHTS-like log echoing the dump command and holding one thermo section."""
    names = list(thermo)
    rows = np.column_stack([thermo[k] for k in names])
    lines = [
        "LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0, synthetic)",
        f"timestep {dt!r}",
        f"dump d all custom 100 {dump_name} {' '.join(columns)}",
        "Setting up run ...",
        "",
        "Memory usage per processor = 8.6 Mbytes",
        "    " + " ".join(f"{n:>14s}" for n in names),
    ]
    lines += ["    " + " ".join(f"{v:>14.17g}" for v in row) for row in rows]
    lines += ["Loop time of 0.1 on 1 procs for 100 steps with 2 atoms", ""]
    path.write_text("\n".join(lines) + "\n")
    return path


COLLISION_COLUMNS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "radius", "mass"]


def write_collision_run(workdir: Path, run_h5: Path, spec: dict, versions: dict, seed: int = 3, n_frames: int = 11,
                        every: int = 4000, thermo_every: int = 200, channels: bool = True, dt: float = 5e-11,
                        left_after: float | None = None) -> Path:
    """run.h5 of two clusters of spec["n_grains"] grains approaching at spec["velocity"], their speed
    decaying as exp(-t/tau); the lost kinetic energy goes 60/40 into w_fn and w_fs (thermo every
    thermo_every steps), so the balance closes; one cluster scatters after 1 us. Dump and log in workdir.
    With `left_after` [s], the thermo books 30 % of the kinetic energy after that time as taken by
    deleted grains (e_left, n_left 5), as the deck does when it removes departed grains (the frames
    keep every grain)."""
    from dustcampaign.io.runfile import write_run

    x0, home = two_clusters(spec["n_grains"], seed=seed)
    n = len(x0)
    ids = np.arange(1, n + 1)
    sign = np.where(home == 0, 1.0, -1.0)
    tau = 1e-6
    v0 = spec["velocity"]
    e0 = 0.5 * MASS * n * (v0 / 2) ** 2
    rng = np.random.default_rng(seed - 2)
    frames = []
    for k in range(n_frames):
        step = k * every
        t = step * dt
        v = np.zeros((n, 3))
        v[:, 0] = sign * v0 / 2 * np.exp(-t / tau)
        v += rng.normal(scale=0.1, size=(n, 3)) * (t > 0)  # some motion relative to the home aggregate
        x = x0.copy()
        if t > 1e-6:
            x[home == 1] += rng.normal(scale=5 * R, size=(int((home == 1).sum()), 3))
        data = np.column_stack([ids, np.ones(n), x, v, np.zeros((n, 3)), np.full(n, R), np.full(n, MASS)])
        frames.append((step, data))
    steps = np.arange(0, (n_frames - 1) * every + 1, thermo_every)
    ke = e0 * np.exp(-2 * steps * dt / tau)
    lost = e0 - ke
    th = {"Step": steps.astype(float), "Time": steps * dt, "e_kin": ke, "e_rot": np.zeros_like(ke), "e_pot": np.full_like(ke, -1e-16)}
    if left_after is not None:
        gone = steps * dt > left_after
        th.update({"e_kin": np.where(gone, 0.7 * ke, ke), "e_left": np.where(gone, 0.3 * ke, 0.0),
                   "n_left": np.where(gone, 5.0, 0.0)})
    if channels:
        th.update({"w_fn": -0.6 * lost, "w_fs": -0.4 * lost, "w_tr": 0 * ke, "w_ts": 0 * ke, "w_tt": 0 * ke})
    workdir.mkdir(parents=True, exist_ok=True)
    dump = write_binary_dump(workdir / "dump.bin", frames)
    log = write_log(workdir / "log.liggghts", "dump.bin", COLLISION_COLUMNS, th, dt)
    return write_run(run_h5, dump, log, spec, versions, home)


VERSIONS = {"engine": "synthetic", "code": "test"}


def run_spec(n_grains: int = 20, velocity: float = 10.0, seed: int = 0):
    """A RunSpec of silica at the default numerics."""
    from dustcampaign.model.materials import SILICA
    from dustcampaign.workflow.sweep import Numerics, RunSpec

    return RunSpec(sweep="synthetic", material=SILICA.to_dict(), n_grains=n_grains, filling_factor=0.28,
                   aggregate_seed=0, velocity=velocity, damping_ratio=1.0, orientation_seed=seed,
                   impact_parameter=0.0, numerics=Numerics())


def committed_run(store, n_grains: int = 20, velocity: float = 10.0, seed: int = 0, spec=None,
                  versions: dict = VERSIONS, timing: dict | None = None) -> str:
    """A finished run in `store` as the runner leaves it (spec.json, run.h5 of write_collision_run, a
    log, and `timing` as its timing.json if given), committed under its run id; returns the id.
    `spec` (a RunSpec) replaces the one of n_grains, velocity and seed."""
    from dustcampaign.io.atomic import write_json_atomic
    from dustcampaign.store.store import SPEC_FILE

    spec = run_spec(n_grains, velocity, seed) if spec is None else spec
    run_id = spec.run_id(versions)
    store.create()
    scratch = store.scratch_dir(run_id)
    spec_json = spec.model_dump(mode="json")
    write_json_atomic(scratch / SPEC_FILE, {"run_id": run_id, "spec": spec_json, "versions": versions})
    if timing is not None:
        write_json_atomic(scratch / "timing.json", timing)
    write_collision_run(scratch, scratch / "run.h5", spec_json, versions, seed=seed + 3)
    (scratch / "dump.bin").unlink()
    store.commit(scratch, run_id)
    return run_id
