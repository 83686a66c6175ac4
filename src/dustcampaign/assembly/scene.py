"""The collision set-up: two aggregates, one under a seeded uniform random rotation, facing along x.

Geometry and kinematics only (SI units): it writes no file and runs no engine; the deck and the
data file are made from its arrays by the campaign runner (`datafile.write_data_file`).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from ..errors import DustError
from .aggregate import Aggregate

DEFAULT_GAP_RADII = 0.1  # default surface-to-surface gap, in grain radii


def random_rotations(seed: int) -> Iterator[Rotation]:
    """The uniformly random (Haar) rotations of `seed`, one after another: scipy's Rotation.random
    drawing from one numpy Generator."""
    rng = np.random.default_rng(seed)
    while True:
        yield Rotation.random(random_state=rng)


def random_rotation(seed: int) -> Rotation:
    """The first of `random_rotations(seed)`."""
    return next(random_rotations(seed))


@dataclass
class CollisionScene:
    """Grains of both aggregates: aggregate 0 (target, at -x, moving +x) then aggregate 1 (projectile)."""

    positions: np.ndarray  # (N0 + N1, 3) [m]
    velocities: np.ndarray  # (N0 + N1, 3) [m/s]
    home: np.ndarray  # (N0 + N1,) int8: 0 or 1, the aggregate each grain starts in
    ids: np.ndarray  # (N0 + N1,) int64: 1 .. N0 + N1, the engine's atom ids
    grain_radius: float
    velocity: float  # relative speed [m/s]
    impact_parameter: float  # [m], offset of the projectile's COM along +y
    gap: float  # smallest surface-to-surface distance at t = 0 [m]
    rotation_quaternion: np.ndarray  # (x, y, z, w) applied to the projectile about its COM
    target_rotation_quaternion: np.ndarray

    @property
    def n_grains(self) -> int:
        """Total grains in the scene."""
        return len(self.positions)


def _closest_offset(a: np.ndarray, b: np.ndarray, contact: float) -> float:
    """Smallest X such that b + (X, 0, 0) keeps every grain centre >= `contact` from every one of a.

    Only pairs whose (y, z) distance is below `contact` constrain X: X >= x_a - x_b + sqrt(c^2 - rho^2).
    """
    ta, tb = cKDTree(a[:, 1:]), cKDTree(b[:, 1:])
    sdm = ta.sparse_distance_matrix(tb, contact, output_type="ndarray")
    if len(sdm) == 0:  # they miss each other entirely: just put them side by side
        return float(a[:, 0].max() - b[:, 0].min() + contact)
    i, j, rho = sdm["i"], sdm["j"], sdm["v"]
    return float(np.max(a[i, 0] - b[j, 0] + np.sqrt(contact**2 - rho**2)))


def collision_setup(
    target: Aggregate,
    velocity: float,
    seed: int,
    projectile: Aggregate | None = None,
    gap: float | None = None,
    impact_parameter: float = 0.0,
    rotate_target: bool = False,
) -> CollisionScene:
    """Place `target` and a rotated copy of it (or `projectile`) for a collision at relative speed v.

    The projectile (a copy of the target unless given) is turned by `random_rotation(seed)` about its
    centre of mass (the target too, by an independent rotation, if `rotate_target`). The target moves
    along +x, the projectile along -x, with speeds chosen so that the total momentum vanishes (±v/2 for
    equal N); the projectile's COM is displaced by `impact_parameter` along +y relative to the target's,
    the system's COM is at the origin, and the two are moved together along x until the closest
    surfaces are exactly `gap` apart (default 0.1 r). Returns a CollisionScene.
    """
    projectile = target if projectile is None else projectile
    r = target.grain_radius
    if projectile.grain_radius != r:
        raise DustError("collision: projectile and target must have the same grain radius")
    if not np.isfinite(velocity) or velocity < 0:
        raise DustError(f"collision: velocity must be >= 0 m/s, got {velocity!r}")
    gap = DEFAULT_GAP_RADII * r if gap is None else float(gap)
    if not np.isfinite(gap) or gap < 0:
        raise DustError(f"collision: gap must be >= 0, got {gap!r}")
    if not np.isfinite(impact_parameter):
        raise DustError(f"collision: impact parameter must be finite, got {impact_parameter!r}")

    rotations = random_rotations(seed)
    rot = next(rotations)  # == random_rotation(seed)
    rot_t = next(rotations) if rotate_target else Rotation.identity()
    a = rot_t.apply(target.positions - target.center_of_mass)
    b = rot.apply(projectile.positions - projectile.center_of_mass)
    n0, n1 = len(a), len(b)
    b[:, 1] += impact_parameter
    x_off = _closest_offset(a, b, 2.0 * r + gap)
    b[:, 0] += x_off
    pos = np.concatenate([a, b])
    pos -= pos.mean(axis=0)  # equal grain masses: COM of the system at the origin
    m_tot = n0 + n1
    vel = np.zeros((m_tot, 3))
    vel[:n0, 0] = velocity * n1 / m_tot
    vel[n0:, 0] = -velocity * n0 / m_tot
    home = np.concatenate([np.zeros(n0, np.int8), np.ones(n1, np.int8)])
    return CollisionScene(
        positions=pos,
        velocities=vel,
        home=home,
        ids=np.arange(1, m_tot + 1, dtype=np.int64),
        grain_radius=r,
        velocity=float(velocity),
        impact_parameter=float(impact_parameter),
        gap=gap,
        rotation_quaternion=rot.as_quat(),
        target_rotation_quaternion=rot_t.as_quat(),
    )
