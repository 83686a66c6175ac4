"""The `campaign` command line: thin wrappers that parse flags and print results.

Each command delegates to one module; no physics or I/O logic lives here.
"""

from __future__ import annotations

import functools
import json
import sys

import click

from .errors import DustError
from .materials import resolve_material


def user_errors(func):
    """Print a DustError as one line on stderr and exit with its code, no traceback."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except DustError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(exc.exit_code)

    return wrapper


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="dustcampaign")
def main() -> None:
    """Simulation campaigns of colliding dust aggregates on LIGGGHTS."""


# ---------------------------------------------------------------------------
# campaign materials
# ---------------------------------------------------------------------------
_MATERIAL_ROWS = [
    # key, label, unit, scale for the table
    ("indentation_modulus_Pa", "indentation modulus M = Y/(1-nu^2)", "GPa", 1e-9),
    ("grain_mass_kg", "grain mass m", "kg", 1.0),
    ("e_break_J", "break-up energy E_break (Eq. 14)", "aJ", 1e18),
    ("equilibrium_overlap_m", "equilibrium overlap delta_0", "nm", 1e9),
    ("contact_radius_m", "contact radius a(delta_0) (Eq. 2)", "nm", 1e9),
    ("adhesive_force_N", "adhesive force 2 pi gamma r (Eq. 6)", "uN", 1e6),
    ("sliding_force_N", "sliding yield force (Eq. 9)", "uN", 1e6),
    ("rolling_torque_Nm", "rolling yield torque (Eq. 11)", "fN m", 1e15),
    ("twisting_torque_Nm", "twisting yield torque (Eq. 12)", "fN m", 1e15),
    ("rayleigh_time_s", "Rayleigh time T_R", "ns", 1e9),
    ("aggregate_radius_m", "aggregate radius R", "um", 1e6),
    ("collision_energy_J", "collision energy E (Eq. 13)", "pJ", 1e12),
    ("separation_energy_J", "separation energy E_sep, N_c = N (Eq. 15)", "fJ", 1e15),
    ("passage_time_s", "passage time t_pass = R/v (Eq. 19)", "us", 1e6),
]


def material_summary(material, n_grains=None, velocity=None, filling_factor=0.28) -> dict:
    out = {
        "material": material.name,
        "indentation_modulus_Pa": material.indentation_modulus,
        "grain_mass_kg": material.grain_mass,
        "e_break_J": material.e_break,
        "equilibrium_overlap_m": material.equilibrium_overlap,
        "contact_radius_m": material.contact_radius,
        "adhesive_force_N": material.adhesive_force,
        "sliding_force_N": material.sliding_force,
        "rolling_torque_Nm": material.rolling_torque,
        "twisting_torque_Nm": material.twisting_torque,
        "rayleigh_time_s": material.rayleigh_time,
    }
    if n_grains is not None:
        out["aggregate_radius_m"] = material.aggregate_radius(n_grains, filling_factor)
        out["separation_energy_J"] = material.separation_energy(n_grains)
    if n_grains is not None and velocity is not None:
        out["collision_energy_J"] = material.collision_energy(n_grains, velocity)
        out["passage_time_s"] = material.passage_time(n_grains, velocity, filling_factor)
    return out


@main.command("materials")
@click.option("--material", "material_path", default=None, help="material YAML file (default: silica)")
@click.option("--n", "n_grains", type=click.IntRange(min=1), default=None, help="grains per aggregate")
@click.option("--velocity", type=click.FloatRange(min=0, min_open=True), default=None, help="relative velocity [m/s]")
@click.option("--phi", "filling_factor", type=click.FloatRange(0, 0.74, min_open=True), default=0.28,
              show_default=True, help="filling factor")
@click.option("--json", "as_json", is_flag=True, help="print a JSON object in SI units")
@user_errors
def materials_cmd(material_path, n_grains, velocity, filling_factor, as_json):
    """Print a material's derived quantities (paper Eqs. 2, 6, 9-15, 19)."""
    material = resolve_material(material_path)
    summary = material_summary(material, n_grains, velocity, filling_factor)
    if as_json:
        click.echo(json.dumps(summary, indent=2))
        return
    click.echo(f"material: {material.name} (Y factor {material.youngs_modulus_factor:g})")
    for key, label, unit, scale in _MATERIAL_ROWS:
        if key in summary:
            click.echo(f"  {label:<45s} {summary[key] * scale:12.5g} {unit}")


if __name__ == "__main__":
    main()
