"""Smoothed densities of paper Eq. 18 (grains, contacts at midpoints, kinetic energy as weights) at
arbitrary points and on a plane containing the collision axis x. Arrays in, arrays out; it must not
read files, choose which energy to weigh with, or loop over grid points x grains.

Kernel: isotropic Gaussian with covariance Sigma = 4 r^2 1 (sigma = 2 r), normalised to 1 in 3-D, so
a map is a number (or energy) per m^3 on the plane. Contributions beyond `cutoff` sigma (default 5,
a 3-D mass loss of 1.5e-5) are dropped; the pairs within it come from a KD-tree.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

__all__ = ["DensityMap", "gaussian_density", "contact_midpoints", "plane_grid", "density_map"]

DEFAULT_CUTOFF = 5.0


def gaussian_density(
    points: ArrayLike,
    query: ArrayLike,
    sigma: float,
    weights: ArrayLike | None = None,
    cutoff: float = DEFAULT_CUTOFF,
) -> np.ndarray:
    """Eq. 18 at each query point: sum_i w_i exp(-|q - x_i|^2 / (2 sigma^2)) / ((2 pi)^(3/2) sigma^3).

    `points` (N, 3) are grain centres (or contact midpoints), `weights` (N,) default 1, `query` (Q, 3).
    """
    x = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    q = np.asarray(query, dtype=np.float64).reshape(-1, 3)
    w = np.ones(len(x)) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != (len(x),):
        raise ValueError(f"weights must have shape ({len(x)},), got {w.shape}")
    if sigma <= 0:
        raise ValueError("sigma must be positive")
    out = np.zeros(len(q))
    if len(x) == 0 or len(q) == 0:
        return out
    rcut = cutoff * sigma
    qtree = cKDTree(q)
    ptree = cKDTree(x)
    sdm = qtree.sparse_distance_matrix(ptree, rcut, output_type="ndarray")
    kern = np.exp(-0.5 * (sdm["v"] / sigma) ** 2) * w[sdm["j"]]
    out += np.bincount(sdm["i"], weights=kern, minlength=len(q))
    return out / ((2.0 * np.pi) ** 1.5 * sigma**3)


def contact_midpoints(positions: ArrayLike, pairs: ArrayLike) -> np.ndarray:
    """Contact points x_c = (x_i + x_j) / 2 for each pair (i, j), shape (M, 3)."""
    x = np.asarray(positions, dtype=np.float64)
    p = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return 0.5 * (x[p[:, 0]] + x[p[:, 1]])


class DensityMap:
    """A density on a regular grid of a plane: `values[iu, iv]` at origin + u[iu] e_u + v[iv] e_v."""

    def __init__(self, u: np.ndarray, v: np.ndarray, values: np.ndarray, origin: np.ndarray,
                 e_u: np.ndarray, e_v: np.ndarray) -> None:
        self.u, self.v, self.values = u, v, values
        self.origin, self.e_u, self.e_v = origin, e_u, e_v

    def integral(self) -> float:
        """The in-plane integral (trapezoid), per m: e.g. grains per metre of out-of-plane thickness."""
        trap = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz
        return float(trap(trap(self.values, self.v, axis=1), self.u))


def plane_grid(
    origin: ArrayLike,
    normal: ArrayLike,
    extent: tuple[float, float, float, float],
    shape: tuple[int, int],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Grid points of a plane through `origin` with unit `normal`: the first in-plane axis e_u is the
    collision axis x projected onto the plane; e_v = normal x e_u. `extent` = (u_min, u_max, v_min,
    v_max) relative to origin. Returns (u, v, points (nu*nv, 3), e_u, e_v)."""
    o = np.asarray(origin, dtype=np.float64)
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    ex = np.array([1.0, 0.0, 0.0])
    e_u = ex - n * (ex @ n)
    if np.linalg.norm(e_u) < 1e-12:
        raise ValueError("the plane must contain the collision axis x: normal must not be parallel to x")
    e_u /= np.linalg.norm(e_u)
    e_v = np.cross(n, e_u)
    u = np.linspace(extent[0], extent[1], shape[0])
    v = np.linspace(extent[2], extent[3], shape[1])
    uu, vv = np.meshgrid(u, v, indexing="ij")
    pts = o + uu.reshape(-1, 1) * e_u + vv.reshape(-1, 1) * e_v
    return u, v, pts, e_u, e_v


def density_map(
    points: ArrayLike,
    radius: float,
    weights: ArrayLike | None = None,
    origin: ArrayLike | None = None,
    normal: ArrayLike = (0.0, 0.0, 1.0),
    extent: tuple[float, float, float, float] | None = None,
    shape: tuple[int, int] = (200, 200),
    cutoff: float = DEFAULT_CUTOFF,
) -> DensityMap:
    """Eq. 18 (sigma = 2 r) on a plane containing the x axis.

    Default origin: the centroid of `points` (the collision axis passes through it for a central
    collision); default normal z (the x-y plane); default extent: the points' bounding box in the
    plane plus `cutoff` sigma. For grain density pass grain centres; for contact density
    `contact_midpoints`; for kinetic-energy density grain centres and per-grain energies as weights.
    """
    x = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    sigma = 2.0 * float(radius)
    o = x.mean(axis=0) if origin is None else np.asarray(origin, dtype=np.float64)
    if extent is None:
        _, _, _, e_u, e_v = plane_grid(o, normal, (0, 1, 0, 1), (2, 2))
        du, dv = (x - o) @ e_u, (x - o) @ e_v
        pad = cutoff * sigma
        if len(x):
            extent = (du.min() - pad, du.max() + pad, dv.min() - pad, dv.max() + pad)
        else:
            extent = (-pad, pad, -pad, pad)
    u, v, pts, e_u, e_v = plane_grid(o, normal, extent, shape)
    # only points within the cut-off of the plane can contribute
    nvec = np.cross(e_u, e_v)
    near = np.abs((x - o) @ nvec) <= cutoff * sigma
    w = None if weights is None else np.asarray(weights, dtype=np.float64)[near]
    vals = gaussian_density(x[near], pts, sigma, w, cutoff).reshape(shape)
    return DensityMap(u, v, vals, o, e_u, e_v)
