"""The early stop: a run ends once its outcome, N1 and N2, has settled and cannot change by itself.

The collision deck (liggghts_templates/collision.lmp.j2) checks every `check_interval` the two
largest fragments N1, N2 (compute dust/fragments, the analysis' contact criterion) and their
internal kinetic energy E_int (below). It keeps a reference: the N1 + N2 and N1 - N2 of the last
check at which either had moved by more than `outcome_tolerance` x (all grains) from the reference
before it. The run ends at the first check, at least `min_time` in, that lies `settle_time` or more
after the reference was taken -- N_s (Eq. 17) and X (Eq. 16), which are 1 - (N1 + N2)/2N and
(N1 - N2)/2N, have both stayed within `outcome_tolerance` of their value at that time over the
whole window -- and at which each of the two largest fragments holds less than
`internal_energy_limit` x E_break (Eq. 14) per grain of internal energy: a big fragment still that
hot sheds pieces later (60 us runs at the paper's sizes lose grains from N1 until its E_int per grain
has fallen to a few E_break, benchmarks/early_stop.py). The counts are whole grains, so the deck and
this module decide alike to the last grain.

E_int is a fragment's kinetic energy in its centre-of-mass frame (translation and spin of its grains)
less that of its rigid rotation, L . Omega / 2 with L its angular momentum about the centre and
Omega = J^-1 L (J its inertia tensor, the grains solid spheres): the energy of its grains' motion
relative to one another, which alone can break its contacts.

`stop_index` replays the rule on a series of checks; benchmarks/paper_cost.py uses it to ask what a rule
would have given on runs that ran the paper's full 60 us, and tests/test_settle.py checks that the
deck stops where the replay says.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["tolerance_grains", "internal_energy", "rigid_motion", "stop_index"]


def tolerance_grains(outcome_tolerance: float, n_grains_total: int) -> float:
    """The rule's tolerance in grains: a change of N1 + N2 or N1 - N2 larger than this resets the window."""
    return outcome_tolerance * n_grains_total


def internal_energy(labels: ArrayLike, positions: ArrayLike, velocities: ArrayLike, omegas: ArrayLike,
                    radius: float | ArrayLike, mass: float | ArrayLike) -> np.ndarray:
    """E_int [J] of every fragment (index = label; labels 0 .. n-1) of one frame; `radius`, `mass` per grain or
    scalars."""
    return rigid_motion(labels, positions, velocities, omegas, radius, mass)[0]


def rigid_motion(labels: ArrayLike, positions: ArrayLike, velocities: ArrayLike, omegas: ArrayLike,
                 radius: float | ArrayLike, mass: float | ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(E_int [J], the rigid angular velocity Omega = J^-1 L [1/s]) of every fragment of one frame, as in
    `internal_energy`."""
    lab = np.asarray(labels, dtype=np.int64)
    x, v, w = (np.asarray(a, dtype=np.float64) for a in (positions, velocities, omegas))
    n_frag = int(lab.max()) + 1
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), lab.shape)
    inertia = 0.4 * m * np.broadcast_to(np.asarray(radius, dtype=np.float64), lab.shape) ** 2

    def per_fragment(values: np.ndarray) -> np.ndarray:
        return np.stack([np.bincount(lab, weights=values[:, k], minlength=n_frag) for k in range(values.shape[1])],
                        axis=1)

    mass_f = np.bincount(lab, weights=m, minlength=n_frag)
    centre = per_fragment(m[:, None] * x) / mass_f[:, None]
    velocity = per_fragment(m[:, None] * v) / mass_f[:, None]
    d, u = x - centre[lab], v - velocity[lab]
    kinetic = np.bincount(lab, weights=0.5 * m * np.einsum("ij,ij->i", u, u) + 0.5 * inertia * np.einsum("ij,ij->i", w, w),
                          minlength=n_frag)
    momentum = per_fragment(np.cross(d, m[:, None] * u) + inertia[:, None] * w)
    # J = sum m (|d|^2 1 - d d^T) + I 1 per fragment
    outer = np.einsum("i,ij,ik->ijk", m, d, d)
    diagonal = np.einsum("ijj->i", outer) + inertia
    tensor = -per_fragment(outer.reshape(-1, 9)).reshape(n_frag, 3, 3)
    tensor[:, range(3), range(3)] += np.bincount(lab, weights=diagonal, minlength=n_frag)[:, None]
    rotation = np.linalg.solve(tensor, momentum[:, :, None])[:, :, 0]
    return np.maximum(kinetic - 0.5 * np.einsum("ij,ij->i", momentum, rotation), 0.0), rotation


def stop_index(times: ArrayLike, n1: ArrayLike, n2: ArrayLike, n_grains_total: int, *, outcome_tolerance: float,
               settle_time: float, min_time: float, e_int1: ArrayLike | None = None, e_int2: ArrayLike | None = None,
               e_break: float | None = None, internal_energy_limit: float | None = None) -> int | None:
    """Index of the check at which the rule ends the run, or None if it never does within the series.

    `times` [s] are the checks (the first is the run's start, the reference's first value), `n1`, `n2` the
    two largest fragments there and `e_int1`, `e_int2` their internal energies [J] (needed with an
    `internal_energy_limit`, in units of `e_break` per grain); `n_grains_total` = 2N."""
    t = np.asarray(times, dtype=np.float64)
    if internal_energy_limit is None:
        quiet = np.ones(t.size, dtype=bool)
    else:
        per_grain = [np.asarray(e, dtype=np.float64) / (np.maximum(np.asarray(n, dtype=np.float64), 1e-300) * e_break)
                     for e, n in ((e_int1, n1), (e_int2, n2))]
        quiet = (per_grain[0] < internal_energy_limit) & (per_grain[1] < internal_energy_limit)
    total = np.asarray(n1, dtype=np.int64) + np.asarray(n2, dtype=np.int64)
    diff = np.asarray(n1, dtype=np.int64) - np.asarray(n2, dtype=np.int64)
    tol = tolerance_grains(outcome_tolerance, n_grains_total)
    ref_total, ref_diff, ref_time = total[0], diff[0], t[0]
    for k in range(1, len(t)):
        if abs(total[k] - ref_total) > tol or abs(diff[k] - ref_diff) > tol:
            ref_total, ref_diff, ref_time = total[k], diff[k], t[k]
        if t[k] - ref_time >= settle_time * (1.0 - 1e-9) and t[k] >= min_time * (1.0 - 1e-9) and quiet[k]:
            return k
    return None
