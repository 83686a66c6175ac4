"""Whether a sweep's timestep can integrate its collisions, checked before anything runs.

The three criteria of LIGGGHTS' `fix check/timestep/gran`: the timestep against the Rayleigh time of
a grain, against the Hertz contact time at the sweep's fastest impact, and the distance two grains
close in one step against the neighbour skin. LIGGGHTS advises 10-20 % of either time; past 20 %
a run is refused here (the paper's 50 ps is 6 % of silica's Rayleigh time and 2 % of its Hertz time
at 30 m/s). Past the skin, contacts are missed and grains pass through each other or leave the box.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import DustError
from .materials import Material

MAX_TIME_FRACTION = 0.2


def hertz_time(material: Material, velocity: float) -> float:
    """Duration of a Hertz contact of two grains meeting at `velocity` [s]:
    2.87 (m*^2 / (r* Y*^2 v))^(1/5), with m* = m/2, r* = r/2 and Y* = Y / (2 (1 - nu^2))."""
    m_eff = material.grain_mass / 2.0
    r_eff = material.grain_radius / 2.0
    y_eff = material.indentation_modulus / 2.0
    return 2.87 * (m_eff**2 / (r_eff * y_eff**2 * velocity)) ** 0.2


def _share(ratio: float) -> str:
    """'67% of' up to ten times; beyond, '3.2e+05 times': a percentage of many digits says nothing more."""
    return f"{ratio:.0%} of" if ratio < 10 else f"{ratio:.2g} times"


def timestep_problem(material: Material, timestep: float, velocity: float, skin: float) -> str | None:
    """Why `timestep` cannot integrate collisions at relative `velocity` with neighbour skin `skin`
    [m], as "key: reason; fix", or None."""
    limits = (("the Rayleigh time of a grain", material.rayleigh_time),
              (f"the Hertz contact time at {velocity:g} m/s", hertz_time(material, velocity)))
    for what, period in limits:
        if timestep > MAX_TIME_FRACTION * period:
            return (f"key 'numerics.timestep': {timestep:g} s is {_share(timestep / period)} {what} ({period:.3g} s), "
                    f"more than the {MAX_TIME_FRACTION:.0%} that integrates a contact stably; use a timestep "
                    f"<= {MAX_TIME_FRACTION * period:.3g} s" + (" or a lower velocity" if "Hertz" in what else ""))
    if velocity * timestep > skin:
        return (f"key 'axes.velocity': at {velocity:g} m/s two grains close {velocity * timestep:.3g} m in one "
                f"{timestep:g} s step, more than the neighbour skin ({skin:.3g} m), so contacts would be missed; "
                f"use a velocity <= {skin / timestep:.3g} m/s or a shorter timestep")
    return None


def check_timestep(material: Material, timestep: float, velocities: list[float], skin_radii: float,
                   source: Path) -> None:
    """DustError naming `source` if the timestep cannot integrate the fastest of `velocities`."""
    problem = timestep_problem(material, timestep, max(velocities), skin_radii * material.grain_radius)
    if problem:
        raise DustError(f"{source}: {problem}")
