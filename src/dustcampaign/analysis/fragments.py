"""Fragments of one frame: the contact graph, its connected components (Stoddard 1978), N1, N2,
X (Eq. 16), N_s (Eq. 17), the size distribution and the outcome class. Arrays in, arrays out;
it must not read files, loop over frames or know about the engine.

The graph comes from libdustgraph.so (native/contact_graph.cpp: a cell list and union-find in C++,
built beside the engine by `campaign engine build`) or, when that is not built, from scipy's KD-tree
and csgraph, several times slower (benchmarks/analysis_speed.py times both against freud); both give
the same pairs and labels (tests/test_fragments.py runs every test on each).

Contact criterion: grains i, j are connected when |x_i - x_j| < (r_i + r_j)(1 + tol). The paper's
criterion is overlap (distance < 2r); `tol` (default 5e-4, i.e. a slack of 1e-3 r = 0.76 nm for
silica, about 1.6 delta_0) keeps contacts at the equilibrium overlap delta_0 = 0.48 nm and grains
touching within round-off, while grains that have separated by more than 1e-3 r are apart.
`tol = 0` is the strict overlap criterion.

N, "grains per aggregate": for two equal aggregates the paper's N; for unequal ones this module
uses N = (total number of grains) / 2 throughout, so X and N_s stay in [0, 1] and N1 + N2 <= 2N.
"""

from __future__ import annotations

import ctypes

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..engine.native import GRAPH_LIBRARY, engine_dir
from ..errors import DustError

__all__ = [
    "DEFAULT_TOL",
    "contact_pairs",
    "fragment_labels",
    "fragment_sizes",
    "size_distribution",
    "fragment_summary",
    "outcome_class",
]

DEFAULT_TOL = 5e-4


def contact_pairs(positions: ArrayLike, radius: float | ArrayLike, tol: float = DEFAULT_TOL) -> np.ndarray:
    """Pairs (i, j), i < j, of grains within (r_i + r_j)(1 + tol), as an (M, 2) int64 array.

    `radius` is one radius for all grains or one per grain. Rows are sorted (lexicographically).
    """
    pairs = _pairs(positions, radius, tol)
    if len(pairs):
        pairs = np.sort(pairs, axis=1)
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    return pairs


def _pairs(positions: ArrayLike, radius: float | ArrayLike, tol: float) -> np.ndarray:
    """Contact pairs, unsorted."""
    x = np.ascontiguousarray(positions, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"positions must be (N, 3), got {x.shape}")
    if tol < 0:
        raise ValueError("tol must be >= 0")
    r = np.asarray(radius, dtype=np.float64)
    if len(x) < 2:
        return np.empty((0, 2), dtype=np.int64)
    if r.ndim == 0:
        pairs = _pairs_within(x, 2.0 * float(r) * (1.0 + tol))
    else:
        if r.shape != (len(x),):
            raise ValueError(f"radius must be a scalar or have shape ({len(x)},), got {r.shape}")
        pairs = _pairs_within(x, 2.0 * float(r.max()) * (1.0 + tol))
        if len(pairs):
            d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
            pairs = pairs[d < (r[pairs[:, 0]] + r[pairs[:, 1]]) * (1.0 + tol)]
    return np.asarray(pairs, dtype=np.int64).reshape(-1, 2)


def _load_native() -> ctypes.CDLL | None:
    """libdustgraph.so of the engine directory (built by `campaign engine build`), or None when it has not
    been built."""
    path = engine_dir() / GRAPH_LIBRARY
    if not path.is_file():
        return None
    try:
        lib = ctypes.CDLL(str(path))
        lib.dust_contact_pairs, lib.dust_components  # noqa: B018 (both symbols must be there)
    except (OSError, AttributeError) as exc:
        raise DustError(f"{path} cannot be used ({exc}): rebuild it with `campaign engine build`") from None
    ptr = ctypes.c_void_p
    lib.dust_contact_pairs.argtypes = [ctypes.c_int64, ptr, ctypes.c_double, ctypes.c_int64, ptr]
    lib.dust_contact_pairs.restype = ctypes.c_int64
    lib.dust_components.argtypes = [ctypes.c_int64, ctypes.c_int64, ptr, ptr]
    lib.dust_components.restype = ctypes.c_int64
    return lib


_NATIVE = _load_native()
BACKEND = "native" if _NATIVE is not None else "kdtree"  # which implementation this process uses


def _pairs_within(x: np.ndarray, cutoff: float) -> np.ndarray:
    """All pairs closer than `cutoff`: the native cell list when built, else scipy's KD-tree."""
    if _NATIVE is not None:
        capacity = 4 * len(x)
        while True:
            out = np.empty((capacity, 2), dtype=np.int64)
            found = _NATIVE.dust_contact_pairs(len(x), x.ctypes.data, cutoff, capacity, out.ctypes.data)
            if found <= capacity:
                break
            capacity = found
        if found >= 0:
            return out[:found]
        # -1: a non-finite coordinate (the tree raises ValueError) or a frame spanning more than
        # 2^21 cut-offs (grains flung across metres, which the tree copes with)
    return cKDTree(x, balanced_tree=False, compact_nodes=False).query_pairs(cutoff, output_type="ndarray")


def _components(n: int, pairs: np.ndarray) -> np.ndarray:
    """Connected components (raw labels) of the graph on n grains with edges `pairs`."""
    if _NATIVE is not None:
        edges = np.ascontiguousarray(pairs, dtype=np.int64)
        labels = np.empty(n, dtype=np.int64)
        _NATIVE.dust_components(n, len(edges), edges.ctypes.data, labels.ctypes.data)
        return labels
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    return connected_components(graph, directed=False)[1]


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
        pairs = _pairs(x, radius, tol)
    if n == 0:
        return np.empty(0, dtype=np.int64)
    return _canonical(_components(n, pairs))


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
