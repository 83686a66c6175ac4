"""Energies of grains and the energy channels: kinetic (also relative to the home aggregate), rotational,
cumulative work and smoothed power per channel, and the Table 1 balance. Arrays in, numbers out;
it must not read files or know where the arrays come from.

Sign convention (project-wide): a channel holds the cumulative work done by that force or torque on
the grains, so a dissipating channel is negative, as in the paper's Table 1a; E_diss = -sum(channels);
E_fin = E_kin + E_rot + E_diss; the closure error is (E_kin + E_rot + E_pot + E_diss - E0) / E0 with
E0 the same total (kinetic + rotational + stored elastic/adhesive potential + E_diss) at the start.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ndtr

from ..channels import CHANNELS  # paper Eqs. 20-21, Table 1 order

__all__ = [
    "CHANNELS",
    "POWER_SMOOTHING_S",
    "translational_energy",
    "relative_translational_energy",
    "rotational_energy",
    "grain_energy",
    "cumulative_work",
    "smoothed_power",
    "value_at",
    "energy_balance",
]

POWER_SMOOTHING_S = 15e-9  # Gaussian width of Fig. 10


def _masses(m: float | ArrayLike, n: int) -> np.ndarray:
    m = np.asarray(m, dtype=np.float64)
    return np.broadcast_to(m, (n,)) if m.ndim == 0 else m


def translational_energy(velocities: ArrayLike, masses: float | ArrayLike) -> np.ndarray:
    """Per-grain translational kinetic energy m v^2 / 2, shape (N,). Sum it for the total."""
    v = np.asarray(velocities, dtype=np.float64)
    return 0.5 * _masses(masses, len(v)) * np.einsum("ij,ij->i", v, v)


def relative_translational_energy(
    velocities: ArrayLike, masses: float | ArrayLike, labels: ArrayLike
) -> np.ndarray:
    """Per-grain kinetic energy relative to the centre-of-mass velocity of the grain's group.

    `labels` is the home aggregate of each grain (any non-negative ints); the paper uses this for the
    kinetic-energy density. A rigid translation of each group gives exactly zero.
    """
    v = np.asarray(velocities, dtype=np.float64)
    lab = np.asarray(labels, dtype=np.int64)
    m = _masses(masses, len(v))
    mass_sum = np.bincount(lab, weights=m)
    safe = np.where(mass_sum > 0, mass_sum, 1.0)
    vcm = np.stack([np.bincount(lab, weights=m * v[:, k], minlength=len(mass_sum)) for k in range(3)], axis=1)
    vcm /= safe[:, None]
    dv = v - vcm[lab]
    return 0.5 * m * np.einsum("ij,ij->i", dv, dv)


def rotational_energy(omegas: ArrayLike, masses: float | ArrayLike, radii: float | ArrayLike) -> np.ndarray:
    """Per-grain rotational energy I w^2 / 2 of a solid sphere, I = (2/5) m r^2, shape (N,)."""
    w = np.asarray(omegas, dtype=np.float64)
    n = len(w)
    inertia = 0.4 * _masses(masses, n) * _masses(radii, n) ** 2
    return 0.5 * inertia * np.einsum("ij,ij->i", w, w)


def grain_energy(
    velocities: ArrayLike, omegas: ArrayLike, masses: float | ArrayLike, radii: float | ArrayLike,
    labels: ArrayLike,
) -> np.ndarray:
    """E_i of the paper's kinetic-energy density (Sect. 2.3): translational energy relative to the
    home aggregate's centre of mass plus rotational energy, per grain."""
    return relative_translational_energy(velocities, masses, labels) + rotational_energy(omegas, masses, radii)


def cumulative_work(times: ArrayLike, power: ArrayLike) -> np.ndarray:
    """Cumulative work W(t) = integral of P from times[0] (trapezoidal; any sampling), W[0] = 0.

    `power` may be (T,) or (T, k) for k channels.
    """
    t = np.asarray(times, dtype=np.float64)
    p = np.asarray(power, dtype=np.float64)
    dt = np.diff(t).reshape((-1,) + (1,) * (p.ndim - 1))
    inc = 0.5 * (p[1:] + p[:-1]) * dt
    return np.concatenate([np.zeros((1,) + p.shape[1:]), np.cumsum(inc, axis=0)])


def smoothed_power(
    times: ArrayLike,
    work: ArrayLike,
    sigma: float = POWER_SMOOTHING_S,
    at: ArrayLike | None = None,
    cutoff: float = 6.0,
) -> np.ndarray:
    """Power P = dW/dt of a cumulative-work series, smoothed with a Gaussian of width `sigma`.

    W is taken piecewise linear between samples, so P is piecewise constant, and the result is the
    exact Gaussian convolution of that P, for any (non-uniform) sampling. Near the ends the kernel is
    renormalised to the part inside [t_0, t_end], so a constant power stays exact there too. In the
    interior a signal W = sin(w t) gives w cos(w t) exp(-w^2 sigma^2 / 2), the Gaussian's
    transfer function. Evaluated at `at` (default: the sample times). Cost O(len(at) x samples within
    `cutoff` sigma).
    """
    t = np.asarray(times, dtype=np.float64)
    w = np.asarray(work, dtype=np.float64)
    if t.ndim != 1 or w.shape != t.shape or len(t) < 2:
        raise ValueError("times and work must be 1-D of equal length >= 2")
    if np.any(np.diff(t) <= 0):
        raise ValueError("times must increase strictly")
    if sigma <= 0:
        raise ValueError("sigma must be positive")
    q = t if at is None else np.atleast_1d(np.asarray(at, dtype=np.float64))
    p = np.diff(w) / np.diff(t)  # power on each interval [t_k, t_k+1]
    # sum_k p_k [Phi(a_k) - Phi(a_k+1)] = sum_k Phi(a_k) (p_k - p_k-1), with p_-1 = p_K = 0.
    dp = np.diff(np.concatenate([[0.0], p, [0.0]]))  # jump at each knot t_k, k = 0..K
    lo = np.searchsorted(t, q - cutoff * sigma, side="left")
    hi = np.searchsorted(t, q + cutoff * sigma, side="right")
    csum = np.concatenate([[0.0], np.cumsum(dp)])  # csum[k] = sum_{j<k} dp_j
    num = csum[lo].copy()  # knots far to the left: Phi = 1
    width = int((hi - lo).max()) if len(q) else 0
    for j in range(width):
        k = lo + j
        ok = k < hi
        kk = np.where(ok, k, 0)
        num += np.where(ok, dp[kk] * ndtr((q - t[kk]) / sigma), 0.0)
    den = ndtr((q - t[0]) / sigma) - ndtr((q - t[-1]) / sigma)
    return num / den


def value_at(times: ArrayLike, values: ArrayLike, time: float) -> float:
    """Linear interpolation of a sampled series at `time` (which must lie within the samples)."""
    t = np.asarray(times, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    if len(t) == 0:
        raise ValueError("empty series")
    if time < t[0] - 1e-15 * abs(t[0]) or time > t[-1] + 1e-15 * abs(t[-1]):
        raise ValueError(f"time {time:g} s lies outside the samples [{t[0]:g}, {t[-1]:g}] s")
    return float(np.interp(time, t, v))


def energy_balance(
    channels: Mapping[str, float],
    e_kin: float,
    e_rot: float,
    e_pot: float,
    e0: float,
    collision_energy: float | None = None,
) -> dict[str, float]:
    """The Table 1 balance at one time, in joules.

    `channels` maps f_n, f_s, t_r, t_s, t_t to the cumulative work at that time (negative =
    dissipated); `e_kin`, `e_rot`, `e_pot` are the grains' translational, rotational and stored
    potential energies at that time; `e0` is the total at the start, E_kin + E_rot + E_pot + E_diss
    there (E_diss(0) = -sum of the channels at the start, normally 0). `collision_energy` (the paper's E, the kinetic energy at
    the start) defaults to e0. Returns the five channels, `sum`, E, E_kin, E_rot, E_pot, E_diss,
    E_fin (= E_kin + E_rot + E_diss, as in the paper) and `closure_error`.
    """
    missing = [c for c in CHANNELS if c not in channels]
    if missing:
        raise ValueError(f"channels {missing} missing")
    total = float(sum(float(channels[c]) for c in CHANNELS))
    e_diss = -total
    out = {c: float(channels[c]) for c in CHANNELS}
    out.update(
        {
            "sum": total,
            "E": float(e0 if collision_energy is None else collision_energy),
            "E0": float(e0),
            "E_kin": float(e_kin),
            "E_rot": float(e_rot),
            "E_pot": float(e_pot),
            "E_diss": e_diss,
            "E_fin": float(e_kin + e_rot + e_diss),
            "closure_error": float((e_kin + e_rot + e_pot + e_diss - e0) / e0) if e0 != 0 else float("nan"),
        }
    )
    return out
