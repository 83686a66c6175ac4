"""The aggregates of a store: each built once and relaxed once, then read from its cache file.

It sits above the builder (aggregate.py) and the relaxation (relax.py), which know nothing of each
other or of the cache; the engine runs only when a relaxed aggregate is not cached yet.
"""

from __future__ import annotations

from pathlib import Path

from ..model.materials import SILICA, Material
from .aggregate import (
    Aggregate,
    aggregate_cache_path,
    build_aggregate,
    build_spec,
    check_build_parameters,
    load_aggregate,
    save_aggregate,
)
from .relax import relax_aggregate, relax_spec


def get_aggregate(
    n_grains: int,
    filling_factor: float = 0.28,
    seed: int = 0,
    material: Material = SILICA,
    cache_dir: str | Path = "store/aggregates",
    relax: bool = True,
    **relax_options,
) -> Aggregate:
    """The aggregate of (N, phi, seed, material), built (and relaxed) once and then read from the cache.

    The built file is cached under the hash of `build_spec`; the relaxed one under the hash of the
    build spec plus the relaxation protocol and engine (see `relax.relax_spec`).
    """
    check_build_parameters(n_grains, filling_factor)
    spec = build_spec(n_grains, filling_factor, seed, material)
    built_path = aggregate_cache_path(cache_dir, spec, relaxed=False)
    if built_path.is_file():
        built = load_aggregate(built_path)
    else:
        built = build_aggregate(n_grains, filling_factor, seed, material)
        save_aggregate(built, built_path)
    if not relax:
        return built
    full_spec = {**spec, "relax": relax_spec(**relax_options)}
    relaxed_path = aggregate_cache_path(cache_dir, full_spec, relaxed=True)
    if relaxed_path.is_file():
        return load_aggregate(relaxed_path)
    relaxed = relax_aggregate(built, **relax_options)
    save_aggregate(relaxed, relaxed_path)
    return relaxed
