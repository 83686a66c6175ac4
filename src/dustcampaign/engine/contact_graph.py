"""Which grains touch: the contact pairs of a frame and the connected components of that graph.

Contact criterion: grains i, j are in contact when |x_i - x_j| < (r_i + r_j)(1 + tol). The paper's
criterion is overlap (distance < 2r); `tol` (default 5e-4, i.e. a slack of 1e-3 r = 0.76 nm for
silica, about 1.6 delta_0) keeps contacts at the equilibrium overlap delta_0 = 0.48 nm and grains
touching within round-off, while grains that have separated by more than 1e-3 r are apart.
`tol = 0` is the strict overlap criterion. The aggregate builder (assembly/aggregate.py) and the
fragments (analysis/fragments.py) both take their graph from here.

The graph comes from libdustgraph.so (native/contact_graph.cpp: a cell list and union-find in C++,
built beside the engine by `campaign engine build`) or, when that is not built, from scipy's KD-tree
and csgraph, several times slower (benchmarks/analysis_speed.py times both against freud); both give
the same pairs and labels (tests/test_fragments.py runs every test on each). Arrays in, arrays out.
"""

from __future__ import annotations

import ctypes

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from ..errors import DustError
from .native import GRAPH_LIBRARY, engine_dir

DEFAULT_TOL = 5e-4


def contact_pairs(positions: ArrayLike, radius: float | ArrayLike, tol: float = DEFAULT_TOL) -> np.ndarray:
    """Pairs (i, j), i < j, of grains within (r_i + r_j)(1 + tol), as an (M, 2) int64 array.

    `radius` is one radius for all grains or one per grain. Rows are sorted (lexicographically).
    """
    pairs = unsorted_pairs(positions, radius, tol)
    if len(pairs):
        pairs = np.sort(pairs, axis=1)
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]
    return pairs


def unsorted_pairs(positions: ArrayLike, radius: float | ArrayLike, tol: float = DEFAULT_TOL) -> np.ndarray:
    """The pairs of `contact_pairs` in no particular order (each row i, j in either order)."""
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


def components(n: int, pairs: np.ndarray) -> np.ndarray:
    """Connected components of the graph on n grains with edges `pairs`: a label per grain (labels
    are not canonical: two grains share one exactly when they are in one component)."""
    if _NATIVE is not None:
        edges = np.ascontiguousarray(pairs, dtype=np.int64)
        labels = np.empty(n, dtype=np.int64)
        _NATIVE.dust_components(n, len(edges), edges.ctypes.data, labels.ctypes.data)
        return labels
    graph = coo_matrix((np.ones(len(pairs), dtype=np.int8), (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    return connected_components(graph, directed=False)[1]
