"""Which grains have left for good: the rule by which a collision deck with `remove_departed` takes
grains out of the integration (compute dust/fragments in native/, applied in collision.lmp.j2).

A grain has left for good when it is a fragment of its own (a monomer: no other grain within the
contact cut-off, so it holds no contact and no stored energy) and no other fragment can reach it on
straight-line motion. For another fragment g with centre of mass c_g, velocity u_g, bounding radius
R_g = max_i(|x_i - c_g| + r_i) and spread speed e_g = max_i |v_i - u_g|, the grain at c with velocity u
and radius r is out of g's reach when

    |a| > R_g + r + D   and   a.b / |a| >= e_g,     a = c - c_g,  b = u - u_g,  D = the cut-off.

Then |a + b t| >= |a| + (a.b/|a|) t >= |a| + e_g t for all t >= 0, while no grain of g gets farther
than R_g + e_g t from c_g: the gap never closes, the grain never touches anything again and its state
is final (no forces act on a free grain). The analysis counts such a grain as a fragment of one with
that state (analysis.summary), so X, N_s and the energy balance are those of a run that kept it.

`departed` is the same rule in numpy, all pairs at once, against which tests check the engine's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["departed"]


def departed(labels: ArrayLike, positions: ArrayLike, velocities: ArrayLike, radii: ArrayLike,
             masses: ArrayLike, cutoff: float) -> np.ndarray:
    """Boolean per grain: a monomer no other fragment can reach again (module docstring).

    `labels` are the fragments (analysis.fragments.fragment_labels with the same cut-off), `cutoff` the
    contact cut-off D [m]."""
    lab = np.asarray(labels, dtype=np.int64)
    x = np.asarray(positions, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    r = np.broadcast_to(np.asarray(radii, dtype=np.float64), lab.shape)
    m = np.broadcast_to(np.asarray(masses, dtype=np.float64), lab.shape)
    n_fragments = int(lab.max()) + 1 if lab.size else 0
    mass = np.bincount(lab, weights=m, minlength=n_fragments)
    centre = np.stack([np.bincount(lab, weights=m * x[:, k], minlength=n_fragments) for k in range(3)], axis=1)
    velocity = np.stack([np.bincount(lab, weights=m * v[:, k], minlength=n_fragments) for k in range(3)], axis=1)
    centre /= mass[:, None]
    velocity /= mass[:, None]
    reach = np.zeros(n_fragments)
    spread = np.zeros(n_fragments)
    np.maximum.at(reach, lab, np.linalg.norm(x - centre[lab], axis=1) + r)
    np.maximum.at(spread, lab, np.linalg.norm(v - velocity[lab], axis=1))

    sizes = np.bincount(lab, minlength=n_fragments)
    out = np.zeros(lab.shape, dtype=bool)
    for i in np.flatnonzero(sizes[lab] == 1):
        others = np.arange(n_fragments) != lab[i]
        a = x[i] - centre[others]
        b = v[i] - velocity[others]
        distance = np.linalg.norm(a, axis=1)
        receding = np.einsum("ij,ij->i", a, b) / distance
        out[i] = bool(np.all((distance > reach[others] + r[i] + cutoff) & (receding >= spread[others])))
    return out
