"""Grain material and the quantities the paper derives from it (SI units throughout).

Each derived quantity carries the equation number of Umstätter & Urbassek (2021);
this module computes numbers only: it runs no engine and reads no file but a material YAML.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Annotated

import yaml
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
)

from ..errors import DustError, DustWarning
from ..io.yamlfile import key_lines, read_yaml, validated
from ..limits import MAX_OVERLAP_FRACTION, MAX_YOUNGS_MODULUS
from ..paths import MATERIALS_DIR

# K = (12/5) (3/2)^(2/3) pi^(5/3) = 21.19, the prefactor of Eq. 14.
E_BREAK_PREFACTOR = 12.0 / 5.0 * 1.5 ** (2.0 / 3.0) * math.pi ** (5.0 / 3.0)


def equilibrium_overlap(surface_energy: float, grain_radius: float, indentation_modulus: float) -> float:
    """delta_0 where Eq. 6 vanishes at rest: (3 pi gamma sqrt(2r) / M)^(2/3) [m]."""
    return (3.0 * math.pi * surface_energy * math.sqrt(2.0 * grain_radius) / indentation_modulus) ** (2.0 / 3.0)


@dataclass(frozen=True)
class Material:
    """A monodisperse grain material. Defaults: silica of paper §2.2."""

    name: str = "silica"
    grain_radius: float = 0.76e-6  # r [m]
    density: float = 2000.0  # rho [kg/m^3]
    youngs_modulus: float = 54e9  # Y [Pa], as measured
    poisson_ratio: float = 0.17  # nu
    surface_energy: float = 0.05  # gamma [J/m^2]
    damping_a_orig: float = 0.5e-9  # A_orig [s], viscoelastic parameter of Eq. 6
    rolling_yield_length: float = 3.2e-9  # xi_yield [m], Eq. 11
    # The factor on Y in the contact law, as simulated: a sweep sets it, numerics.youngs_modulus_factor
    # (default 0.5: the paper's implementation used half of Y, §2.2), and a run's spec holds the material
    # with it (RunSpec.material). A material file gives the measured Y and no factor.
    youngs_modulus_factor: float = 1.0

    def __post_init__(self) -> None:
        validate_material(self)

    # ---- elastic constants ------------------------------------------------
    @property
    def effective_youngs_modulus(self) -> float:
        """Y as used by the contact law: youngs_modulus * youngs_modulus_factor [Pa]."""
        return self.youngs_modulus * self.youngs_modulus_factor

    @property
    def indentation_modulus(self) -> float:
        """M = Y / (1 - nu^2) [Pa] (§2.1)."""
        return self.effective_youngs_modulus / (1.0 - self.poisson_ratio**2)

    @property
    def shear_modulus(self) -> float:
        """G = Y / (2 (1 + nu)) [Pa]; Eq. 9 reads Y/(4(1+nu)) = G/2."""
        return self.effective_youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))

    # ---- one grain ---------------------------------------------------------
    @property
    def grain_volume(self) -> float:
        return 4.0 / 3.0 * math.pi * self.grain_radius**3

    @property
    def grain_mass(self) -> float:
        """m = (4/3) pi r^3 rho [kg] (§2.2)."""
        return self.grain_volume * self.density

    # ---- one contact -------------------------------------------------------
    @property
    def adhesive_force(self) -> float:
        """The constant adhesive term 2 pi gamma r of Eq. 6 [N]."""
        return 2.0 * math.pi * self.surface_energy * self.grain_radius

    @property
    def equilibrium_overlap(self) -> float:
        """delta_0 where Eq. 6 vanishes at rest [m] (`equilibrium_overlap`)."""
        return equilibrium_overlap(self.surface_energy, self.grain_radius, self.indentation_modulus)

    def contact_radius_at(self, overlap: float) -> float:
        """a = sqrt(delta r / 2) [m] (Eq. 2)."""
        return math.sqrt(overlap * self.grain_radius / 2.0)

    @property
    def contact_radius(self) -> float:
        """Contact radius at the equilibrium overlap (Eq. 2 at delta_0) [m]."""
        return self.contact_radius_at(self.equilibrium_overlap)

    def normal_force(self, overlap: float, normal_velocity: float = 0.0, damping_a: float = 0.0) -> float:
        """F_n = 2 pi gamma r - (2/3) M sqrt(r delta / 2) (delta + A v_n) for delta > 0 [N] (Eq. 6).

        Positive is attractive; zero when the grains do not overlap.
        """
        if overlap <= 0.0:
            return 0.0
        r, m_ind = self.grain_radius, self.indentation_modulus
        return self.adhesive_force - 2.0 / 3.0 * m_ind * math.sqrt(r * overlap / 2.0) * (
            overlap + damping_a * normal_velocity
        )

    @property
    def e_break(self) -> float:
        """E_break = K (gamma^5 r^4 / M^2)^(1/3), K = 21.19 [J] (Eq. 14)."""
        gamma, r, m_ind = self.surface_energy, self.grain_radius, self.indentation_modulus
        return E_BREAK_PREFACTOR * (gamma**5 * r**4 / m_ind**2) ** (1.0 / 3.0)

    def sliding_force_at(self, overlap: float) -> float:
        """|F_slid| = Y / (4 (1 + nu)) pi a^2 [N] (Eq. 9)."""
        a = self.contact_radius_at(overlap)
        return self.effective_youngs_modulus / (4.0 * (1.0 + self.poisson_ratio)) * math.pi * a**2

    @property
    def sliding_force(self) -> float:
        """Sliding yield force at delta_0 [N] (Eq. 9); the torque of Eq. 10 is r times it."""
        return self.sliding_force_at(self.equilibrium_overlap)

    @property
    def rolling_torque(self) -> float:
        """|tau_roll| = 4 pi gamma r xi_yield [N m] (Eq. 11); independent of the overlap."""
        return 4.0 * math.pi * self.surface_energy * self.grain_radius * self.rolling_yield_length

    def twisting_torque_at(self, overlap: float) -> float:
        """|tau_twist| = (2/3) Y / (1 + nu) a^3 / pi [N m] (Eq. 12)."""
        a = self.contact_radius_at(overlap)
        return 2.0 / 3.0 * self.effective_youngs_modulus / (1.0 + self.poisson_ratio) * a**3 / math.pi

    @property
    def twisting_torque(self) -> float:
        """Twisting yield torque at delta_0 [N m] (Eq. 12)."""
        return self.twisting_torque_at(self.equilibrium_overlap)

    # ---- one aggregate and one collision ------------------------------------
    def aggregate_radius(self, n_grains: int, filling_factor: float = 0.28) -> float:
        """R = r (N / phi)^(1/3) [m] (§2.3)."""
        return self.grain_radius * (n_grains / filling_factor) ** (1.0 / 3.0)

    def collision_energy(self, n_grains: int, velocity: float) -> float:
        """E = N (pi/3) r^3 rho v^2 [J] (Eq. 13): two aggregates of N grains at relative speed v."""
        return n_grains * math.pi / 3.0 * self.grain_radius**3 * self.density * velocity**2

    @property
    def quoted_e_break(self) -> float:
        """E_break of Eq. 14 with the measured Y (youngs_modulus_factor left out) [J]: the value the paper
        quotes (68.46 aJ for silica) although its implementation used half of Y (§2.2)."""
        return self.with_factor(1.0).e_break

    def separation_energy(self, n_contacts: int) -> float:
        """E_sep = N_c E_break [J] (Eq. 15), with E_break as the paper quotes it (quoted_e_break), so that
        E/E_sep lies on the paper's axes whatever factor the contact law takes on Y."""
        return n_contacts * self.quoted_e_break

    def passage_time(self, n_grains: int, velocity: float, filling_factor: float = 0.28) -> float:
        """t_pass = R / v [s] (Eq. 19)."""
        return self.aggregate_radius(n_grains, filling_factor) / velocity

    @property
    def rayleigh_time(self) -> float:
        """T_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766) [s], the usual DEM timestep bound."""
        return (
            math.pi * self.grain_radius * math.sqrt(self.density / self.shear_modulus)
            / (0.1631 * self.poisson_ratio + 0.8766)
        )

    # ---- I/O ----------------------------------------------------------------
    def to_dict(self) -> dict:
        return asdict(self)

    def with_factor(self, youngs_modulus_factor: float) -> Material:
        return replace(self, youngs_modulus_factor=youngs_modulus_factor)


def _a_number(value: object) -> object:
    # YAML's true/false: pydantic would take them as 1 and 0; a quoted "54e9" as 54e9
    if isinstance(value, (bool, str)):
        raise ValueError(f"must be a number, got {value!r}" + (" (quoted: remove the quotes)" if isinstance(value, str)
                                                               else ""))
    return value


def _not_stiffer_than_any_solid(value: float) -> float:
    if value > MAX_YOUNGS_MODULUS:
        raise ValueError(f"{value:g} Pa is stiffer than any solid (diamond: 1.1e12 Pa); at most {MAX_YOUNGS_MODULUS:g} Pa")
    return value


_Number = Annotated[float, BeforeValidator(_a_number)]


class MaterialFile(BaseModel):
    """The keys of a material (a YAML file, or an aggregate file's material_json), in SI units, checked
    by the route a sweep takes (yamlfile.validated: the file, the key and its line in every error)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str | None = Field(default=None, min_length=1)  # default: the file's stem
    grain_radius: _Number = Field(gt=0)
    density: _Number = Field(gt=0)
    youngs_modulus: Annotated[_Number, AfterValidator(_not_stiffer_than_any_solid)] = Field(gt=0)
    poisson_ratio: _Number = Field(gt=-1.0, lt=0.5)
    youngs_modulus_factor: _Number = Field(default=1.0, gt=0)
    surface_energy: _Number = Field(gt=0)  # after the elastic constants: its check needs them
    damping_a_orig: _Number = Field(ge=0)
    rolling_yield_length: _Number = Field(gt=0)

    @field_validator("surface_energy")
    @classmethod
    def _grains_do_not_sink_into_one_another(cls, gamma: float, info: ValidationInfo) -> float:
        known = info.data
        if not {"grain_radius", "youngs_modulus", "poisson_ratio", "youngs_modulus_factor"} <= known.keys():
            return gamma  # one of them is wrong itself, and said so
        r = known["grain_radius"]
        m_ind = known["youngs_modulus"] * known["youngs_modulus_factor"] / (1.0 - known["poisson_ratio"] ** 2)
        delta0 = equilibrium_overlap(gamma, r, m_ind)
        if delta0 > MAX_OVERLAP_FRACTION * r:
            most = gamma * (MAX_OVERLAP_FRACTION * r / delta0) ** 1.5  # delta_0 grows as gamma^(2/3)
            raise ValueError(f"{gamma:g} J/m^2 gives two grains an equilibrium overlap delta_0 = {delta0:.3g} m, "
                             f"{delta0 / r:.3g} grain radii, against M = {m_ind:.3g} Pa: they would sink into one "
                             f"another (the contact law needs delta_0 << r); at most {MAX_OVERLAP_FRACTION:g} r, a "
                             f"surface energy <= {most:.3g} J/m^2 with this Young's modulus")
        return gamma


def validate_material(material: Material, source: str = "material") -> None:
    """Raise DustError naming `source` and the key for any unphysical value (MaterialFile's checks)."""
    validated(MaterialFile, asdict(material), source)


SILICA = Material()


def derived_quantities(material: Material, n_grains: int | None = None, velocity: float | None = None,
                       filling_factor: float = 0.28) -> dict:
    """The material's derived quantities (Eqs. 2, 6, 9-12, 14, the Rayleigh time) in SI units, keyed by
    name and unit; with `n_grains` also the aggregate's radius and E_sep (N_c = N, Eq. 15), and with
    `velocity` too the collision energy (Eq. 13) and the passage time (Eq. 19)."""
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


def material_from_dict(data: object, source: str = "material", node: yaml.Node | None = None) -> Material:
    """Build a Material from a mapping of the keys of MaterialFile; every error names `source`, the key
    and, with the YAML `node` the mapping came from, its line."""
    if not isinstance(data, dict):
        raise DustError(f"{source}: a material must be a mapping of keys to values")
    values = validated(MaterialFile, data, source, node).model_dump()
    if values["name"] is None:
        values["name"] = Path(source).stem if source != "material" else "custom"
    return Material(**values)


def load_material(path: str | Path) -> Material:
    """Read a material YAML file (keys as in MaterialFile, SI units). Its Y is the measured one: a
    `youngs_modulus_factor` in it is still read, with a DustWarning naming the sweep's key that sets it."""
    path = Path(path)
    node, data = read_yaml(path, "material")
    if isinstance(data, dict) and "youngs_modulus_factor" in data:
        warnings.warn(DustWarning(
            f"{path}:line {key_lines(node).get(('youngs_modulus_factor',), '?')}: key 'youngs_modulus_factor' of a "
            "material file is set in the sweep now, as numerics.youngs_modulus_factor (default 0.5); the file's "
            "value still multiplies it: remove it from the file and set the product there"), stacklevel=2)
    return material_from_dict(data, str(path), node)


def shipped_material(name: str) -> Path | None:
    """The file of a material that comes with the package (materials/NAME.yaml, e.g. 'ice'), if any."""
    path = MATERIALS_DIR / f"{name}.yaml"
    return path if name.isidentifier() and path.is_file() else None


def resolve_material(name_or_path: str | Path | None) -> Material:
    """'silica' (or None) gives the paper's silica; the name of a shipped material (`shipped_material`)
    that file; anything else is a YAML file path."""
    if name_or_path is None or str(name_or_path) == "silica":
        return SILICA
    shipped = shipped_material(name_or_path) if isinstance(name_or_path, str) else None
    return load_material(shipped or name_or_path)
