"""Whether a sweep's timestep can integrate its collisions, checked before anything runs.

The three criteria of LIGGGHTS' `fix check/timestep/gran`: the timestep against the Rayleigh time of
a grain, against the Hertz contact time at the sweep's fastest impact, and the distance two grains
close in one step against the neighbour skin. LIGGGHTS advises 10-20 % of either time; past 20 %
a run is refused here (the paper's 50 ps is 6 % of silica's Rayleigh time and 2 % of its Hertz time
at 30 m/s). Past the skin, contacts are missed and grains pass through each other or leave the box.

The static friction springs (native/README.md) are checked too, at the equilibrium overlap: each
spring's period 2 pi sqrt(m*/k) against the same 20 %, and its dashpot's relaxation time m*/c
(c = k x spring damping time): a step longer than that overshoots the damping (an explicit step is
unstable past twice it) and is refused, one longer than 20 % of it is warned about (the damped spring is then resolved
by a few steps only, so results may depend on the timestep). m* is what the spring drives: m/7 of two
like grains for sliding (1/m + r^2/I per grain), I/2 for rolling and twisting.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

from ..errors import DustError, DustWarning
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


def spring_constants(material: Material, contact: dict) -> dict[str, tuple[float, float]]:
    """{spring: (stiffness, driven mass or moment of inertia)} of the static springs a contact mapping
    (contact_model.contact_params) keeps, for two like grains of `material` (its Y as simulated) at the
    equilibrium overlap: the formulas of native/dust_contact.h, with the deck's stiffness choices."""
    torques = contact.get("rolling_twisting_friction", "as_sliding")
    torques = contact["friction"] if torques == "as_sliding" else torques
    laws = {"sliding": contact["friction"], "rolling": torques, "twisting": torques}
    a, nu = material.contact_radius, material.poisson_ratio
    factor = contact.get("tangential_youngs_factor", 1.0)
    mass, inertia = material.grain_mass, 0.4 * material.grain_mass * material.grain_radius**2
    stiffness = {
        "sliding": (material.sliding_force * factor / ((2.0 - nu) * a / (16.0 * math.pi))
                    if contact.get("sliding_stiffness", "mindlin") == "critical"
                    else 8.0 * a * material.shear_modulus / (2.0 * (2.0 - nu))) * contact.get("sliding_stiffness_factor", 1.0),
        # tau_y R* / xi_yield, R* = r/2
        "rolling": material.rolling_torque * 0.5 * material.grain_radius / material.rolling_yield_length,
        "twisting": (material.twisting_torque * factor * 16.0 * math.pi
                     if contact.get("twisting_stiffness", "lubkin") == "critical"
                     else 8.0 / 3.0 * material.shear_modulus * a**3) * contact.get("twisting_stiffness_factor", 1.0),
    }
    driven = {"sliding": mass / 7.0, "rolling": inertia / 2.0, "twisting": inertia / 2.0}
    return {name: (stiffness[name], driven[name]) for name in stiffness
            if contact.get(name, True) and laws[name] == "static"}


def spring_timestep_problems(material: Material, timestep: float, contact: dict) -> tuple[str | None, list[str]]:
    """Whether `timestep` integrates the static springs of `contact` (with its largest spring damping
    time in `contact["spring_damping"]`, or damping_a): (why it cannot, or None; the warnings)."""
    damping_time = contact["damping_a"] if contact.get("spring_damping") is None else contact["spring_damping"]
    warned = []
    for name, (k, driven) in spring_constants(material, contact).items():
        period = 2.0 * math.pi * math.sqrt(driven / k)
        if timestep > MAX_TIME_FRACTION * period:
            return (f"key 'numerics.timestep': {timestep:g} s is {_share(timestep / period)} the period of the static "
                    f"{name} spring ({period:.3g} s at the equilibrium overlap), more than the "
                    f"{MAX_TIME_FRACTION:.0%} that integrates it stably; use a timestep <= "
                    f"{MAX_TIME_FRACTION * period:.3g} s or a softer {name} spring"), warned
        if damping_time <= 0:
            continue
        relaxation = driven / (k * damping_time)
        if timestep > relaxation:
            return (f"key 'numerics.timestep': {timestep:g} s is {_share(timestep / relaxation)} the relaxation time "
                    f"of the static {name} spring's damping (m*/c = {relaxation:.3g} s): an explicit step overshoots "
                    f"that damping (it is unstable past 2 m*/c); use a timestep <= {relaxation:.3g} s, a softer "
                    f"{name} spring or less spring_damping"), warned
        if timestep > MAX_TIME_FRACTION * relaxation:
            warned.append(f"numerics.timestep {timestep:g} s is {_share(timestep / relaxation)} the relaxation time of "
                          f"the static {name} spring's damping (m*/c = {relaxation:.3g} s): the damped spring is "
                          f"resolved by {relaxation / timestep:.2g} steps only, so its results may depend on the "
                          f"timestep; a timestep <= {MAX_TIME_FRACTION * relaxation:.3g} s resolves it")
    return None, warned


def check_spring_timestep(material: Material, timestep: float, contact: dict, source: Path) -> None:
    """DustError naming `source` if the timestep cannot integrate the static springs of `contact`; a
    DustWarning (one `warning:` line on the command line) for each it resolves poorly."""
    problem, warned = spring_timestep_problems(material, timestep, contact)
    if problem:
        raise DustError(f"{source}: {problem}")
    for line in warned:
        warnings.warn(f"{source}: {line}", DustWarning, stacklevel=2)
