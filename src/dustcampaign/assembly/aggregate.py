"""Build, store, cache and measure porous dust aggregates (paper §2.3, after Ringl et al. 2012).

Pure geometry and HDF5 I/O: it never runs the engine itself (relaxation is `relax.py`, the cache
of built and relaxed aggregates `cache.py`) and never writes a file whose bytes depend on anything
but the aggregate's own parameters.

The construction (builder "ringl2012", version `BUILDER_VERSION`)
-----------------------------------------------------------------
The aggregate fills a sphere of radius R = r (N/phi)^(1/3) centred at the origin: every grain
*centre* lies inside it, so the centre number density is N / (4/3 pi R^3) and the grain volume
fraction away from the surface is phi. Grain 0 sits at the origin. Grain k = 1 .. N-1 is placed
as follows.

1. Local filling factor. For a point c it is

       phi_loc(c) = [v + sum_j V_lens(r, 3r, |c - x_j|)] / V_lens(3r, R, |c|),

   the grain volume inside the sphere of radius 3r about c (the grain that sits or would sit at
   c counted in full, v = 4/3 pi r^3, the others by the exact sphere-sphere lens volume) divided
   by the part of that 3r-sphere that lies inside the construction sphere (so a grain near the
   surface is not seen as empty because of the vacuum outside). phi_loc is kept up to date for
   every grain (an incremental update of the neighbours within 4r of each new grain).
2. Anchor. The grain of smallest phi_loc that is not yet *saturated* is the anchor a.
3. Candidates. 9 positions c_m = x_a + (2r - delta_0) u_m with u_m uniformly random unit
   vectors, i.e. touching the anchor at the equilibrium overlap delta_0. A candidate is rejected
   if its centre lies outside R or if it lies closer than 2r to any other grain (it would touch
   or overlap a second grain). The surviving candidate of smallest phi_loc(c_m) is taken.
4. Fallback. If all 9 candidates are rejected, the anchor is marked saturated (never chosen again
   as an anchor) and the grain is attached to a uniformly random grain instead, again with 9
   random directions per try and the same rejection rule (first surviving candidate), for at most
   `MAX_FALLBACK_TRIES` random grains; beyond that the filling factor cannot be reached and a
   DustError is raised.

5. Uniformity. With N >= `UNIFORMITY_MIN_N` the filling factor measured in 0.8 R about the centre
   of mass must lie within `UNIFORMITY_TOLERANCE` of phi, else DustError. Chains cannot be
   sparser than ~2/27 at the 3r scale, so at small phi (<~ 0.1) the centre gets too dense; at
   phi >~ 0.45 free contact positions run out (measured for N = 1250, 3 seeds: ratio measured/phi
   1.16 at 0.1, 1.02 at 0.2, 0.98 at 0.28, 0.92 at 0.4).

Hence every grain touches exactly one earlier grain: the contact graph is a tree with N - 1
contacts at overlap delta_0 (the paper finds N_c ~ N after relaxation). Neighbour search uses a
scipy cKDTree rebuilt every `_REBUILD_EVERY` grains plus a brute-force check of the grains added
since, so a build costs O(N log N) tree work plus O(N) small vectorised steps.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np
from scipy.spatial import cKDTree

from ..engine.code_digest import run_code_digest
from ..engine.contact_graph import components, contact_pairs
from ..errors import DustError
from ..io.atomic import atomic_path
from ..model.materials import SILICA, Material, material_from_dict

BUILDER = "ringl2012"
BUILDER_VERSION = 1
FORMAT = "dustcampaign.aggregate"
FORMAT_VERSION = 1

N_CANDIDATES = 9  # candidates per anchor; all 9 rejected -> attach to a random grain (paper §2.3)
LOCAL_SPHERE = 3.0  # the local filling factor is measured in a sphere of LOCAL_SPHERE * r
MAX_FALLBACK_TRIES = 2000  # random grains tried for one new grain before giving up on phi
MAX_FILLING_FACTOR = 0.74  # close packing; phi must lie in (0, 0.74)
MEASURE_FRACTION = 0.8  # the measured filling factor uses a sphere of 0.8 R about the COM
# Uniformity check after a build: with at least UNIFORMITY_MIN_N grains the filling factor measured
# in 0.8 R must be within UNIFORMITY_TOLERANCE (relative) of phi, else phi counts as not reached.
UNIFORMITY_MIN_N = 500
UNIFORMITY_TOLERANCE = 0.2
_REBUILD_EVERY = 128
_K_NEIGHBOURS = 96

# Fixed HDF5 settings so that two writes of the same aggregate give the same bytes.
_H5_LIBVER = ("earliest", "v110")


# ---------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------
def lens_volume(d, a: float, b: float):
    """Volume of the intersection of two spheres of radii a, b whose centres are d apart (vectorised)."""
    d = np.asarray(d, dtype=float)
    a, b = float(a), float(b)
    small = min(a, b)
    inside = d <= abs(a - b)
    apart = d >= a + b
    dd = np.where(inside | apart, 1.0, d)
    v = np.pi * (a + b - dd) ** 2 * (dd**2 + 2.0 * dd * (a + b) - 3.0 * (a - b) ** 2) / (12.0 * dd)
    v = np.where(inside, 4.0 / 3.0 * np.pi * small**3, v)
    return np.where(apart, 0.0, v)


def random_unit_vectors(rng: np.random.Generator, n: int) -> np.ndarray:
    """n unit vectors uniformly distributed on the sphere (normalised Gaussians)."""
    u = rng.standard_normal((n, 3))
    norm = np.linalg.norm(u, axis=1, keepdims=True)
    while np.any(norm < 1e-12):  # practically never; keeps the division safe
        bad = norm[:, 0] < 1e-12
        u[bad] = rng.standard_normal((int(bad.sum()), 3))
        norm = np.linalg.norm(u, axis=1, keepdims=True)
    return u / norm


class _GrowingCloud:
    """Points added one at a time, with radius queries: a cKDTree plus a brute-force buffer."""

    def __init__(self, n_max: int, rebuild_every: int = _REBUILD_EVERY) -> None:
        """Room for n_max points; the tree is rebuilt every `rebuild_every` additions."""
        self.x = np.zeros((n_max, 3))
        self.n = 0
        self.tree: cKDTree | None = None
        self.n_tree = 0
        self.rebuild_every = rebuild_every

    def add(self, p: np.ndarray) -> None:
        """Append point p; rebuild the tree when the buffer is full."""
        self.x[self.n] = p
        self.n += 1
        if self.n - self.n_tree >= self.rebuild_every:
            self.tree = cKDTree(self.x[: self.n])
            self.n_tree = self.n

    def neighbours(self, q: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """Indices and distances of all points within `radius` of each row of q.

        Returns (idx, dist) of shape (len(q), K); missing entries have dist = inf, idx = -1.
        """
        parts_i, parts_d = [], []
        if self.tree is not None:
            k = _K_NEIGHBOURS
            while True:
                d, i = self.tree.query(q, k=min(k, self.n_tree), distance_upper_bound=radius)
                d = d.reshape(len(q), -1)
                i = i.reshape(len(q), -1)
                if k >= self.n_tree or not np.isfinite(d[:, -1]).any():
                    break
                k *= 2
            i = np.where(np.isfinite(d), i, -1)
            parts_i.append(i)
            parts_d.append(d)
        if self.n > self.n_tree:
            buf = self.x[self.n_tree : self.n]
            d = np.linalg.norm(q[:, None, :] - buf[None, :, :], axis=2)
            i = np.broadcast_to(np.arange(self.n_tree, self.n), d.shape)
            far = d > radius
            parts_d.append(np.where(far, np.inf, d))
            parts_i.append(np.where(far, -1, i))
        return np.concatenate(parts_i, axis=1), np.concatenate(parts_d, axis=1)


# ---------------------------------------------------------------------------
# the builder
# ---------------------------------------------------------------------------
def check_build_parameters(n_grains: int, filling_factor: float) -> None:
    """Raise DustError for N < 2 or phi outside (0, 0.74)."""
    if isinstance(n_grains, bool) or not isinstance(n_grains, (int, np.integer)):
        raise DustError(f"aggregate: N must be an integer, got {n_grains!r}")
    if n_grains < 2:
        raise DustError(f"aggregate: N must be at least 2 grains, got {n_grains}")
    phi = float(filling_factor)
    if not math.isfinite(phi) or not 0.0 < phi < MAX_FILLING_FACTOR:
        raise DustError(
            f"aggregate: filling factor phi must lie in (0, {MAX_FILLING_FACTOR}), got {filling_factor!r}"
        )


@dataclass
class BuildStats:
    """Counters of one build: how often the paper's 9-rejection fallback was needed."""

    saturated_anchors: int = 0
    fallback_tries: int = 0

    def to_dict(self) -> dict:
        """Plain dict for the file's build_stats_json."""
        return {"saturated_anchors": self.saturated_anchors, "fallback_tries": self.fallback_tries}


def build_positions(
    n_grains: int,
    filling_factor: float = 0.28,
    seed: int = 0,
    material: Material = SILICA,
    stats: BuildStats | None = None,
) -> np.ndarray:
    """Grain centres (N, 3) [m] of the paper's aggregate; deterministic for (N, phi, seed, material).

    The construction sphere is centred at the origin; see the module docstring for the algorithm.
    Raises DustError for bad N or phi, or when phi cannot be reached.
    """
    check_build_parameters(n_grains, filling_factor)
    stats = stats if stats is not None else BuildStats()
    rng = np.random.default_rng(seed)
    r = material.grain_radius
    big_r = material.aggregate_radius(n_grains, filling_factor)
    d_contact = 2.0 * r - material.equilibrium_overlap
    if d_contact > big_r:  # grain 0 sits at the centre, so grain 1 would lie outside R
        raise DustError(
            f"aggregate: phi = {filling_factor} cannot be reached with N = {n_grains} grains: the "
            f"construction radius R = r (N/phi)^(1/3) = {big_r / r:.3g} r is below the contact distance "
            "2r - delta_0; use more grains or a lower filling factor"
        )
    r_loc = LOCAL_SPHERE * r
    reach = r_loc + r  # grains farther than this from a point do not enter its local sphere
    v_grain = 4.0 / 3.0 * math.pi * r**3

    cloud = _GrowingCloud(n_grains)
    vol = np.zeros(n_grains)  # grain volume in each grain's local sphere
    region = np.zeros(n_grains)  # part of that local sphere inside the construction sphere
    key = np.full(n_grains, np.inf)  # phi_loc of non-saturated grains, inf otherwise

    def place(p, idx, dist):
        """Add a grain at p (neighbours idx at dist within 4r) and update the local filling factors."""
        k = cloud.n
        cloud.add(p)
        ok = idx >= 0
        nb, lv = idx[ok], lens_volume(dist[ok], r, r_loc)
        vol[nb] += lv
        key[nb] = np.where(np.isfinite(key[nb]), vol[nb] / region[nb], np.inf)
        vol[k] = v_grain + lv.sum()
        region[k] = lens_volume(np.linalg.norm(p), r_loc, big_r)
        key[k] = vol[k] / region[k]

    origin = np.zeros((1, 3))
    place(origin[0], np.full(0, -1), np.zeros(0))

    def evaluate(anchor: int):
        """Candidates around `anchor`: positions, validity, local phi, neighbour lists."""
        c = cloud.x[anchor] + d_contact * random_unit_vectors(rng, N_CANDIDATES)
        idx, dist = cloud.neighbours(c, reach)
        other = (idx != anchor) & (idx >= 0)
        too_close = (other & (dist < 2.0 * r)).any(axis=1)
        valid = ~too_close & (np.einsum("ij,ij->i", c, c) <= big_r**2)
        phi_loc = (v_grain + lens_volume(dist, r, r_loc).sum(axis=1)) / lens_volume(
            np.linalg.norm(c, axis=1), r_loc, big_r
        )
        return c, valid, phi_loc, idx, dist

    while cloud.n < n_grains:
        anchor = int(np.argmin(key[: cloud.n]))
        if np.isfinite(key[anchor]):
            c, valid, phi_loc, idx, dist = evaluate(anchor)
            if valid.any():
                m = int(np.argmin(np.where(valid, phi_loc, np.inf)))
                place(c[m], idx[m], dist[m])
                continue
            key[anchor] = np.inf
            stats.saturated_anchors += 1
        for _ in range(MAX_FALLBACK_TRIES):
            stats.fallback_tries += 1
            c, valid, phi_loc, idx, dist = evaluate(int(rng.integers(cloud.n)))
            if valid.any():
                m = int(np.argmax(valid))
                place(c[m], idx[m], dist[m])
                break
        else:
            raise DustError(
                f"aggregate: phi = {filling_factor} cannot be reached with N = {n_grains}: "
                f"no free contact position after {MAX_FALLBACK_TRIES} random grains at grain {cloud.n}; "
                "lower the filling factor"
            )
    pos = cloud.x.copy()
    if n_grains >= UNIFORMITY_MIN_N:
        measured = filling_inside(pos, r, pos.mean(axis=0), MEASURE_FRACTION * big_r)
        if abs(measured / filling_factor - 1.0) > UNIFORMITY_TOLERANCE:
            raise DustError(
                f"aggregate: phi = {filling_factor} cannot be reached uniformly with N = {n_grains}: "
                f"the filling factor measured in 0.8 R is {measured:.3f}; this builder suits "
                "0.1 <~ phi <~ 0.45 (the paper uses 0.28)"
            )
    return pos


# ---------------------------------------------------------------------------
# measurements
# ---------------------------------------------------------------------------
def find_contacts(positions: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (i < j, sorted) of grains closer than 2r (contact_graph.contact_pairs with tol = 0), and
    their overlaps 2r - |x_i - x_j| [m]."""
    pairs = contact_pairs(positions, radius, tol=0.0)
    overlaps = 2.0 * radius - np.linalg.norm(positions[pairs[:, 0]] - positions[pairs[:, 1]], axis=1)
    return pairs, overlaps


def filling_inside(positions: np.ndarray, radius: float, center: np.ndarray, sphere_radius: float) -> float:
    """Grain volume inside the sphere (center, sphere_radius) over that sphere's volume (exact lenses)."""
    d = np.linalg.norm(positions - center, axis=1)
    inside = lens_volume(d, radius, sphere_radius).sum()
    return float(inside / (4.0 / 3.0 * math.pi * sphere_radius**3))


def radial_profile(
    positions: np.ndarray, radius: float, edges: np.ndarray, center: np.ndarray | None = None
) -> np.ndarray:
    """Grain volume fraction in each spherical shell [edges[k], edges[k+1]] about `center` (COM by default)."""
    center = positions.mean(axis=0) if center is None else center
    d = np.linalg.norm(positions - center, axis=1)
    edges = np.asarray(edges, dtype=float)
    inner = np.array([lens_volume(d, radius, e).sum() if e > 0 else 0.0 for e in edges])
    shell_vol = 4.0 / 3.0 * math.pi * np.diff(edges**3)
    return np.diff(inner) / shell_vol


# ---------------------------------------------------------------------------
# the aggregate object and its file
# ---------------------------------------------------------------------------
@dataclass
class Aggregate:
    """One aggregate: grain centres, radius, material, how it was built and whether it is relaxed."""

    positions: np.ndarray
    material: Material
    n_grains: int
    filling_factor: float
    seed: int
    relaxed: bool = False
    builder: str = BUILDER
    builder_version: int = BUILDER_VERSION
    build_stats: dict = field(default_factory=dict)
    relax_info: dict = field(default_factory=dict)
    path: Path | None = None

    @property
    def grain_radius(self) -> float:
        """r [m]."""
        return self.material.grain_radius

    @property
    def radius(self) -> float:
        """Construction-sphere radius R = r (N/phi)^(1/3) [m]."""
        return self.material.aggregate_radius(self.n_grains, self.filling_factor)

    @property
    def center_of_mass(self) -> np.ndarray:
        """Mean grain position [m] (all grains have the same mass)."""
        return self.positions.mean(axis=0)

    def contacts(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact pairs and overlaps, see `find_contacts`."""
        return find_contacts(self.positions, self.grain_radius)

    @property
    def build_spec(self) -> dict:
        """What determines the built (unrelaxed) aggregate; its hash is the cache key."""
        return build_spec(self.n_grains, self.filling_factor, self.seed, self.material)

    def summary(self) -> dict:
        """The numbers `campaign aggregate inspect` prints (SI units)."""
        pairs, overlaps = self.contacts()
        n_comp = len(np.unique(components(self.n_grains, pairs)))
        com = self.center_of_mass
        big_r = self.radius
        edges = np.linspace(0.2, 0.8, 7) * big_r
        return {
            "n_grains": self.n_grains,
            "grain_radius_m": self.grain_radius,
            "radius_m": big_r,
            "target_filling_factor": self.filling_factor,
            "filling_factor": filling_inside(self.positions, self.grain_radius, com, MEASURE_FRACTION * big_r),
            "n_contacts": int(len(pairs)),
            "contacts_per_grain": len(pairs) / self.n_grains,
            "mean_coordination": 2.0 * len(pairs) / self.n_grains,
            "n_components": int(n_comp),
            "max_overlap_m": float(overlaps.max()) if len(overlaps) else 0.0,
            "mean_overlap_m": float(overlaps.mean()) if len(overlaps) else 0.0,
            "equilibrium_overlap_m": self.material.equilibrium_overlap,
            "radial_shell_edges_m": edges.tolist(),
            "radial_shell_filling": radial_profile(self.positions, self.grain_radius, edges, com).tolist(),
            "relaxed": bool(self.relaxed),
            "seed": self.seed,
            "material": self.material.name,
            "builder": f"{self.builder} v{self.builder_version}",
        }


def _canonical_json(obj: object) -> str:
    """Sorted-key, no-whitespace JSON: the same object always gives the same text."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def build_spec(n_grains: int, filling_factor: float, seed: int, material: Material) -> dict:
    """The fields that determine a built aggregate (hashed for the cache), the digest of the code that
    builds and relaxes aggregates included (`code_digest.run_code_digest`)."""
    return {
        "builder": BUILDER,
        "builder_version": BUILDER_VERSION,
        "code": run_code_digest(),
        "n_grains": int(n_grains),
        "filling_factor": float(filling_factor),
        "seed": int(seed),
        "material": material.to_dict(),
    }


def spec_hash(spec: dict) -> str:
    """sha256 of the canonical JSON of a spec."""
    return hashlib.sha256(_canonical_json(spec).encode()).hexdigest()


def build_aggregate(
    n_grains: int, filling_factor: float = 0.28, seed: int = 0, material: Material = SILICA
) -> Aggregate:
    """Build an (unrelaxed) aggregate in memory; see `build_positions`."""
    stats = BuildStats()
    pos = build_positions(n_grains, filling_factor, seed, material, stats)
    return Aggregate(pos, material, int(n_grains), float(filling_factor), int(seed), build_stats=stats.to_dict())


def _builder_params(agg: Aggregate) -> dict:
    """The builder's fixed choices, stored in the file for the record."""
    return {
        "n_candidates": N_CANDIDATES,
        "local_sphere_radius_in_r": LOCAL_SPHERE,
        "max_fallback_tries": MAX_FALLBACK_TRIES,
        "contact_distance_m": 2.0 * agg.grain_radius - agg.material.equilibrium_overlap,
        "first_grain": "origin",
        "rng": "numpy.random.default_rng(seed)",
    }


def save_aggregate(agg: Aggregate, path: str | Path) -> Path:
    """Write `agg` to an HDF5 file (atomically: temp file, then rename). Same aggregate -> same bytes.

    Layout: /positions (N,3) f8 [m]; /contacts (Nc,2) i8 (0-based, i<j, sorted); /overlaps (Nc,) f8 [m];
    root attributes as in `load_aggregate`.
    """
    path = Path(path)
    pairs, overlaps = agg.contacts()
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w", libver=_H5_LIBVER, track_order=False) as f:
            common = {"track_times": False, "chunks": None}
            ds = f.create_dataset("positions", data=np.ascontiguousarray(agg.positions, dtype="<f8"), **common)
            ds.attrs["units"] = "m"
            ds = f.create_dataset("contacts", data=np.ascontiguousarray(pairs, dtype="<i8"), **common)
            ds.attrs["description"] = "0-based grain index pairs (i < j) closer than 2r"
            ds = f.create_dataset("overlaps", data=np.ascontiguousarray(overlaps, dtype="<f8"), **common)
            ds.attrs["units"] = "m"
            a = f.attrs
            a["format"] = FORMAT
            a["format_version"] = np.int64(FORMAT_VERSION)
            a["builder"] = agg.builder
            a["builder_version"] = np.int64(agg.builder_version)
            a["n_grains"] = np.int64(agg.n_grains)
            a["filling_factor"] = np.float64(agg.filling_factor)
            a["seed"] = np.int64(agg.seed)
            a["grain_radius_m"] = np.float64(agg.grain_radius)
            a["radius_m"] = np.float64(agg.radius)
            a["relaxed"] = np.bool_(agg.relaxed)
            a["material_json"] = _canonical_json(agg.material.to_dict())
            a["builder_params_json"] = _canonical_json(_builder_params(agg))
            a["build_stats_json"] = _canonical_json(agg.build_stats)
            a["relax_json"] = _canonical_json(agg.relax_info)
            a["build_key"] = spec_hash(agg.build_spec)
    agg.path = path
    return path


def load_aggregate(path: str | Path) -> Aggregate:
    """Read an aggregate file written by `save_aggregate`; DustError if it is missing or not one."""
    path = Path(path)
    if not path.is_file():
        raise DustError(f"{path}: no such aggregate file")
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs
            if a.get("format") != FORMAT:
                raise DustError(f"{path}: not a dustcampaign aggregate file (attribute 'format' missing)")
            if int(a["format_version"]) > FORMAT_VERSION:
                raise DustError(f"{path}: aggregate format version {int(a['format_version'])} is newer than "
                                f"this dustcampaign ({FORMAT_VERSION}); upgrade the package")
            material = material_from_dict(json.loads(a["material_json"]), f"{path}:material_json")
            return Aggregate(
                positions=np.array(f["positions"], dtype=float),
                material=material,
                n_grains=int(a["n_grains"]),
                filling_factor=float(a["filling_factor"]),
                seed=int(a["seed"]),
                relaxed=bool(a["relaxed"]),
                builder=str(a["builder"]),
                builder_version=int(a["builder_version"]),
                build_stats=json.loads(a["build_stats_json"]),
                relax_info=json.loads(a["relax_json"]),
                path=path,
            )
    except (OSError, KeyError) as exc:
        raise DustError(f"{path}: cannot read aggregate file ({exc})") from None


def aggregate_cache_path(cache_dir: str | Path, spec: dict, relaxed: bool) -> Path:
    """Where the cached aggregate of `spec` lives: <cache_dir>/aggregate-<N>-<hash16>[-relaxed].h5."""
    tag = "-relaxed" if relaxed else ""
    return Path(cache_dir) / f"aggregate-{spec['n_grains']}-{spec_hash(spec)[:16]}{tag}.h5"
