"""Fragments of one frame: the contact graph, its connected components (Stoddard 1978), N1, N2,
X (Eq. 16), N_s (Eq. 17), the size distribution and the outcome class. Arrays in, arrays out;
it must not read files, loop over frames or know about the engine.

The contact graph and its components come from engine/contact_graph.py (libdustgraph.so, or scipy
when that is not built), with its contact criterion |x_i - x_j| < (r_i + r_j)(1 + tol) and its
default tolerance.

N, "grains per aggregate": for two equal aggregates the paper's N; for unequal ones this module
uses N = (total number of grains) / 2 throughout, so X and N_s stay in [0, 1] and N1 + N2 <= 2N.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ..engine.contact_graph import DEFAULT_TOL, components, contact_pairs, unsorted_pairs

__all__ = [
    "DEFAULT_TOL",
    "contact_pairs",
    "fragment_labels",
    "fragment_sizes",
    "size_distribution",
    "fragment_summary",
    "outcome_class",
]

def fragment_labels(
    positions: ArrayLike, radius: float | ArrayLike, tol: float = DEFAULT_TOL, pairs: np.ndarray | None = None
) -> np.ndarray:
    """Fragment label of each grain: connected components of the contact graph.

    Labels are canonical: 0 is the largest fragment, then by decreasing size; ties are broken by the
    smallest grain index in the fragment. Give `pairs` to reuse a contact list.
    """
    x = np.asarray(positions, dtype=np.float64)
    n = len(x)
    if pairs is None:
        pairs = unsorted_pairs(x, radius, tol)
    if n == 0:
        return np.empty(0, dtype=np.int64)
    return _canonical(components(n, pairs))


def _canonical(raw: np.ndarray) -> np.ndarray:
    sizes = np.bincount(raw)
    first = np.full(len(sizes), len(raw), dtype=np.int64)
    np.minimum.at(first, raw, np.arange(len(raw)))
    order = np.lexsort((first, -sizes))  # by size desc, then first member
    new = np.empty_like(order)
    new[order] = np.arange(len(order))
    return new[raw].astype(np.int64)


def fragment_sizes(labels: ArrayLike, weights: ArrayLike | None = None) -> np.ndarray:
    """Size of every fragment, largest first (grain counts, or summed `weights` such as masses)."""
    lab = np.asarray(labels, dtype=np.int64)
    if lab.size == 0:
        return np.empty(0)
    sizes = np.bincount(lab, weights=None if weights is None else np.asarray(weights, dtype=np.float64))
    return np.sort(sizes[sizes > 0])[::-1]


def size_distribution(labels: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Fragment-size distribution: (sizes s ascending, number of fragments with s grains)."""
    sizes = fragment_sizes(labels).astype(np.int64)
    s, counts = np.unique(sizes, return_counts=True)
    return s, counts


def fragment_summary(labels: ArrayLike, n_per_aggregate: float | None = None) -> dict:
    """N1, N2 (two largest fragments, grains), X (Eq. 16), N_s (Eq. 17) and the size distribution.

    `n_per_aggregate` is N; default total/2 (see the module docstring).
    """
    lab = np.asarray(labels)
    sizes = fragment_sizes(lab).astype(np.int64)
    n = float(n_per_aggregate) if n_per_aggregate is not None else lab.size / 2.0
    if n <= 0:
        raise ValueError("n_per_aggregate must be positive")
    n1 = int(sizes[0]) if len(sizes) > 0 else 0
    n2 = int(sizes[1]) if len(sizes) > 1 else 0
    s, counts = size_distribution(lab)
    return {
        "N1": n1,
        "N2": n2,
        "N": n,
        "X": (n1 - n2) / (2.0 * n),
        "Ns": 1.0 - (n1 + n2) / (2.0 * n),
        "n_fragments": int(len(sizes)),
        "size_distribution": {"size": s.tolist(), "count": counts.tolist()},
    }


def outcome_class(m1: float, m2: float, aggregate_mass: float) -> str:
    """'fusion' if the largest fragment holds > 150 % of one aggregate's mass; 'sliding' if the two
    largest each hold > 75 %; otherwise 'fragmentation'. With equal grains the masses may be grain
    counts; for unequal aggregates `aggregate_mass` is the mean, total/2."""
    if aggregate_mass <= 0:
        raise ValueError("aggregate_mass must be positive")
    if m1 > 1.5 * aggregate_mass:
        return "fusion"
    if m1 > 0.75 * aggregate_mass and m2 > 0.75 * aggregate_mass:
        return "sliding"
    return "fragmentation"
