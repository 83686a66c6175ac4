"""Whether a sweep's collision scene suits the engine, checked before anything runs: the neighbour skin
and the initial gap against the size of the aggregates, and the gap against the duration of a run.

Numbers only: it reads no file and renders no deck. Like the timestep (timestep_limits.py), a value the
engine would refuse, or one that would make every run's outcome its initial state, is refused here.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import DustError
from .materials import Material


def aggregate_diameter(n_grains: int, filling_factor: float) -> float:
    """2 R / r = 2 (N / phi)^(1/3): an aggregate's diameter in grain radii (§2.3)."""
    return 2.0 * (n_grains / filling_factor) ** (1.0 / 3.0)


def scene_problem(material: Material, n_grains: list[int], filling_factors: list[float], velocities: list[float],
                  skin: float, gap: float, duration: float) -> str | None:
    """Why the scenes of these axes cannot run (skin and gap in grain radii, duration [s]), as "key:
    reason; fix", or None. The smallest aggregate and the slowest collision are the ones that bound."""
    smallest = min(aggregate_diameter(n, phi) for n in n_grains for phi in filling_factors)
    if skin > smallest:
        return (f"key 'numerics.neighbor_skin': {skin:g} grain radii is more than the smallest aggregate's diameter "
                f"({smallest:.3g} grain radii): each grain would have the whole aggregate as neighbours, lists that grow "
                f"as N^2 and find no more contacts; use a skin of at most {smallest:.3g} (default 0.3)")
    if gap > smallest:
        return (f"key 'numerics.gap': {gap:g} grain radii is more than the smallest aggregate's diameter "
                f"({smallest:.3g} grain radii); use a gap of at most {smallest:.3g} (default 0.2)")
    slowest = min(velocities)
    flight = gap * material.grain_radius / slowest
    if flight >= duration:
        return (f"key 'numerics.gap': at {slowest:g} m/s the aggregates close the gap of {gap:g} grain radii in "
                f"{flight:.3g} s, not within the duration ({duration:g} s): they would never meet; use a gap below "
                f"{duration * slowest / material.grain_radius:.3g} grain radii or a longer duration")
    return None


def check_scene(material: Material, n_grains: list[int], filling_factors: list[float], velocities: list[float],
                skin: float, gap: float, duration: float, source: Path) -> None:
    """DustError naming `source` if the scenes cannot run (scene_problem)."""
    problem = scene_problem(material, n_grains, filling_factors, velocities, skin, gap, duration)
    if problem:
        raise DustError(f"{source}: {problem}")
