"""Grain material and the quantities the paper derives from it (SI units throughout).

Each derived quantity carries the equation number of Umstätter & Urbassek (2021);
this module computes numbers only: it runs no engine and reads no file but a material YAML.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from ..errors import DustError
from ..io.yamlfile import read_yaml
from ..paths import MATERIALS_DIR

# K = (12/5) (3/2)^(2/3) pi^(5/3) = 21.19, the prefactor of Eq. 14.
E_BREAK_PREFACTOR = 12.0 / 5.0 * 1.5 ** (2.0 / 3.0) * math.pi ** (5.0 / 3.0)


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
    # A factor on Y in the contact law; sweeps multiply it by their numerics.youngs_modulus_factor (default
    # 0.5: the paper's implementation used half of Y, §2.2).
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
        """delta_0 where Eq. 6 vanishes at rest: (3 pi gamma sqrt(2r) / M)^(2/3) [m]."""
        r, gamma, m_ind = self.grain_radius, self.surface_energy, self.indentation_modulus
        return (3.0 * math.pi * gamma * math.sqrt(2.0 * r) / m_ind) ** (2.0 / 3.0)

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


_REQUIRED_KEYS = (
    "grain_radius",
    "density",
    "youngs_modulus",
    "poisson_ratio",
    "surface_energy",
    "damping_a_orig",
    "rolling_yield_length",
)
_OPTIONAL_KEYS = ("name", "youngs_modulus_factor")
_POSITIVE_KEYS = (
    "grain_radius",
    "density",
    "youngs_modulus",
    "surface_energy",
    "rolling_yield_length",
    "youngs_modulus_factor",
)


def validate_material(material: Material, source: str = "material") -> None:
    """Raise DustError naming `source` and the key for any unphysical value."""
    for f in fields(material):
        value = getattr(material, f.name)
        if f.name == "name":
            if not isinstance(value, str) or not value:
                raise DustError(f"{source}: key 'name' must be a non-empty string")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise DustError(f"{source}: key '{f.name}' must be a finite number, got {value!r}")
    for key in _POSITIVE_KEYS:
        if getattr(material, key) <= 0:
            raise DustError(f"{source}: key '{key}' must be > 0, got {getattr(material, key)!r}")
    if material.damping_a_orig < 0:
        raise DustError(f"{source}: key 'damping_a_orig' must be >= 0, got {material.damping_a_orig!r}")
    if not -1.0 < material.poisson_ratio < 0.5:
        raise DustError(
            f"{source}: key 'poisson_ratio' must lie in (-1, 0.5), got {material.poisson_ratio!r}"
        )


SILICA = Material()


def material_from_dict(data: object, source: str = "material") -> Material:
    """Build a Material from a mapping of the YAML keys; every error names `source` and the key."""
    if not isinstance(data, dict):
        raise DustError(f"{source}: a material must be a mapping of keys to values")
    unknown = sorted(set(data) - set(_REQUIRED_KEYS) - set(_OPTIONAL_KEYS))
    if unknown:
        allowed = ", ".join(_REQUIRED_KEYS + _OPTIONAL_KEYS)
        raise DustError(f"{source}: unknown key '{unknown[0]}' (allowed: {allowed})")
    missing = [k for k in _REQUIRED_KEYS if k not in data]
    if missing:
        raise DustError(f"{source}: missing key '{missing[0]}' (SI units, see materials/silica.yaml)")
    values = dict(data)
    for key, value in values.items():
        if key == "name":
            continue
        if isinstance(value, str):  # YAML reads 54e9 (no dot) as a string
            try:
                values[key] = float(value)
            except ValueError:
                raise DustError(f"{source}: key '{key}' must be a number, got {value!r}") from None
        if isinstance(values[key], bool) or not isinstance(values[key], (int, float)):
            raise DustError(f"{source}: key '{key}' must be a number, got {value!r}")
        values[key] = float(values[key])
    values.setdefault("name", Path(source).stem if source != "material" else "custom")
    values["name"] = str(values["name"])
    material = Material.__new__(Material)
    for f in fields(Material):
        object.__setattr__(material, f.name, values.get(f.name, getattr(SILICA, f.name)))
    validate_material(material, source)
    return material


def load_material(path: str | Path) -> Material:
    """Read a material YAML file (keys as in Material, SI units)."""
    path = Path(path)
    _, data = read_yaml(path, "material")
    return material_from_dict(data, str(path))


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
