"""Which fragments have left for good: the rule by which a collision deck with `remove_departed` takes
fragments out of the integration (compute dust/fragments in native/, applied in collision.lmp.j2).

A fragment f has left for good when

- it is smaller than the second largest fragment (the largest two, which decide X and N_s, never leave,
  nor does any fragment as large as the second);
- its internal energy (analysis.settle.rigid_motion) is at most `departure_energy` (the deck passes
  one contact's E_break: it cannot break up, so its size is final; a monomer's is 0);
- no other fragment g can reach it on straight-line motion. With centres of mass c, velocities u,
  bounding radii R = max_i(|x_i - c| + r_i) and spread speeds e = max_i |v_i - u - Omega x (x_i - c)|
  (Omega the rigid angular velocity, analysis.settle.rigid_motion: a rigid turn moves no grain away from
  the centre, so e bounds how fast any grain does),

      min over t >= 0 of  |a + b t| - (e_f + e_g) t  >  R_f + R_g + D,     a = c_f - c_g,  b = u_f - u_g,

  D the contact cut-off (`closest_gap`). As long as no grain moves faster relative to its fragment than
  the fastest does now, the grains of each stay within R + e t of its centre, and no grain of f comes
  within D of a grain of g again.

Such a fragment keeps its size, and the analysis counts it with the state of the last frame that held
it (analysis.summary), so X, N_s and the fragment sizes are those of a run that kept it. What its
grains would still dissipate inside it is less than `departure_energy` each, and stays in the balance
as kinetic and stored energy instead (for monomers, exactly nothing).

`departed` is the same rule in numpy, all pairs at once, against which tests check the engine's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .settle import rigid_motion

__all__ = ["departed", "closest_gap"]


def departed(labels: ArrayLike, positions: ArrayLike, velocities: ArrayLike, omegas: ArrayLike,
             radii: ArrayLike | float, masses: ArrayLike | float, cutoff: float,
             departure_energy: float = 0.0) -> np.ndarray:
    """Boolean per grain: its fragment has left for good (module docstring).

    `labels` are the fragments 0 .. n-1 (analysis.fragments.fragment_labels with the same cut-off),
    `cutoff` the contact cut-off D [m], `departure_energy` [J]."""
    lab = np.asarray(labels, dtype=np.int64)
    x = np.asarray(positions, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    r = np.broadcast_to(np.asarray(radii, dtype=np.float64), lab.shape)
    m = np.broadcast_to(np.asarray(masses, dtype=np.float64), lab.shape)
    if lab.size == 0:
        return np.zeros(0, dtype=bool)
    n_fragments = int(lab.max()) + 1
    sizes = np.bincount(lab, minlength=n_fragments)
    mass = np.bincount(lab, weights=m, minlength=n_fragments)
    centre = np.stack([np.bincount(lab, weights=m * x[:, k], minlength=n_fragments) for k in range(3)], axis=1)
    velocity = np.stack([np.bincount(lab, weights=m * v[:, k], minlength=n_fragments) for k in range(3)], axis=1)
    centre /= mass[:, None]
    velocity /= mass[:, None]
    e_int, turn = rigid_motion(lab, x, v, omegas, r, m)
    d = x - centre[lab]
    reach = np.zeros(n_fragments)
    spread = np.zeros(n_fragments)
    np.maximum.at(reach, lab, np.linalg.norm(d, axis=1) + r)
    np.maximum.at(spread, lab, np.linalg.norm(v - velocity[lab] - np.cross(turn[lab], d), axis=1))
    e_int[sizes == 1] = 0.0  # a grain on its own has none (round-off aside)

    second = np.sort(sizes)[-2] if n_fragments > 1 else 0
    spread_sum = spread[:, None] + spread[None, :]
    leaving = np.zeros(n_fragments, dtype=bool)
    for f in np.flatnonzero((sizes < second) & (e_int <= departure_energy)):
        others = np.arange(n_fragments) != f
        gap = closest_gap(centre[f] - centre[others], velocity[f] - velocity[others], spread_sum[f, others])
        leaving[f] = bool(np.all(gap > reach[f] + reach[others] + cutoff))
    return leaving[lab]


def closest_gap(a: ArrayLike, b: ArrayLike, s: ArrayLike) -> np.ndarray:
    """min over t >= 0 of |a + b t| - s t, row by row (-inf where s >= |b| > 0: the spheres grow faster than
    their centres part). The function is convex in t, so its minimum lies at t = max(0, t*), where its
    derivative vanishes: t* = (-a.b + s sqrt((|b|^2 |a|^2 - (a.b)^2) / (|b|^2 - s^2))) / |b|^2."""
    a, b = np.atleast_2d(np.asarray(a, dtype=np.float64)), np.atleast_2d(np.asarray(b, dtype=np.float64))
    s = np.broadcast_to(np.asarray(s, dtype=np.float64), a.shape[:1])
    aa, ab, bb = (np.einsum("ij,ij->i", p, q) for p, q in ((a, a), (a, b), (b, b)))
    gap = np.full(aa.shape, -np.inf)
    still = (bb == 0.0) & (s == 0.0)
    gap[still] = np.sqrt(aa[still])
    parting = bb > s * s
    aa, ab, bb, sp = aa[parting], ab[parting], bb[parting], s[parting]
    t = np.maximum(0.0, (-ab + sp * np.sqrt(np.maximum(0.0, bb * aa - ab * ab) / (bb - sp * sp))) / bb)
    gap[parting] = np.sqrt(np.maximum(0.0, aa + 2.0 * ab * t + bb * t * t)) - sp * t
    return gap
