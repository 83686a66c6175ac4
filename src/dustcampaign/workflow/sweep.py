"""Read a sweep YAML file, validate it, and expand it into fully resolved run specs.

Validation only: nothing here builds aggregates, renders decks or touches the store.
Every error names the file, the key and its line, and nothing runs.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import warnings
from pathlib import Path
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_serializer,
    model_validator,
)

from ..errors import DustError, DustWarning
from ..io.yamlfile import key_lines as _key_lines
from ..io.yamlfile import parse_yaml, read_text, validated
from ..limits import MAX_ENGINE_STEPS, MAX_GRAINS, MAX_REPEATS, MAX_RUNS
from ..model.contact_model import (
    FRICTION_MODES,
    OPTIONAL_DEFAULTS,
    SLIDING_STIFFNESSES,
    SPRING_RESETS,
    TORQUE_FRICTION_MODES,
    TWISTING_STIFFNESSES,
)
from ..model.materials import Material, resolve_material, shipped_material
from ..store.store import campaign_name_problem

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegativeFloat = Annotated[float, Field(ge=0, allow_inf_nan=False)]
AXIS_NAMES = ("n_grains", "projectile_grains", "filling_factor", "velocity", "damping_ratio", "repeats",
              "impact_parameter")
WALLTIME_PATTERN = re.compile(r"^(?:(\d+)-)?(\d+):([0-5]\d):([0-5]\d)$")  # [D-]HH:MM:SS
MEMORY_PATTERN = re.compile(r"^\d+(?:\.\d+)?\s*[KMGT]i?B$")


class _Strict(BaseModel):
    # strict: a quoted "50" is not a number and `true` not 1 (YAML's own numbers and booleans pass)
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Channels(_Strict):
    """Which friction channels the contact model computes (normal force is always on)."""

    sliding: bool = True
    rolling: bool = True
    twisting: bool = True


class EarlyStop(_Strict):
    """End a run once N_s and X have stayed within `outcome_tolerance` for `settle_time` and the largest two
    fragments are cold (dustcampaign.analysis.settle)."""

    enabled: bool = False
    settle_time: PositiveFloat = 1e-6  # [s] the outcome unchanged (within the tolerance) this long
    check_interval: PositiveFloat = 0.25e-6  # [s] between checks
    outcome_tolerance: PositiveFloat = 0.01  # largest change of N_s or X that counts as unchanged
    min_time: NonNegativeFloat = 3e-6  # [s] never stop before this
    # the two largest fragments' internal energy per grain must be below this, in units of E_break (Eq. 14)
    internal_energy_limit: PositiveFloat = 2.0


class Numerics(_Strict):
    timestep: PositiveFloat = 50e-12  # [s]
    duration: PositiveFloat = 60e-6  # [s] the paper: 1.2e6 steps of 50 ps
    thermo_interval: PositiveFloat = 10e-9  # [s] between thermo (energy channel) lines
    dump_interval: PositiveFloat = 0.1e-6  # [s] between binary snapshots
    # the sliding law, named as the engine's keyword: static (springs capped at the yield values) or kinetic
    friction: Literal[FRICTION_MODES] = "static"  # type: ignore[valid-type]
    channels: Channels = Channels()
    early_stop: EarlyStop = EarlyStop()
    neighbor_skin: PositiveFloat = 0.3  # in grain radii
    # grains that have left for good (compute dust/fragments) leave the integration between checks
    remove_departed: bool = False
    gap: NonNegativeFloat = 0.2  # initial surface gap between aggregates, in grain radii
    # readings of the paper's model that it leaves open (README "Model"); the defaults are ours.
    # The one factor on the material's Y in the contact law, aggregates included: the paper's
    # implementation used half of Y (its §2.2); E_sep is still quoted with the measured Y, as the paper does
    youngs_modulus_factor: PositiveFloat = 0.5
    # the static springs' own viscoelastic time over A (the engine's spring_damping [s] is this times A)
    spring_damping_ratio: NonNegativeFloat = 1.0
    # what a slipping static spring keeps; history: LIGGGHTS' tangential_model_history (the yield test on
    # the elastic force alone, no dashpot while slipping)
    spring_reset: Literal[SPRING_RESETS] = "elastic"  # type: ignore[valid-type]
    tangential_youngs_factor: PositiveFloat = 1.0  # extra factor on Y in the yield values of Eqs. 9, 12
    kinetic_reg: PositiveFloat = 2.0  # kinetic friction only: regularisation speed / its stability bound
    # the law of the rolling and twisting torques: that of `friction`, or its own; cdt: one torque along
    # the whole relative angular velocity (LIGGGHTS' rolling_model_cdt with torsionTorque on)
    rolling_twisting_friction: Literal[TORQUE_FRICTION_MODES] = "as_sliding"  # type: ignore[valid-type]
    # the static springs' stiffness: Mindlin's / Lubkin's, or "critical" (slip at the critical displacements
    # of Wada et al.: (2 - nu) a / (16 pi) sliding, 1/(16 pi) rad twisting), each times its factor
    sliding_stiffness: Literal[SLIDING_STIFFNESSES] = "mindlin"  # type: ignore[valid-type]
    sliding_stiffness_factor: PositiveFloat = 1.0
    twisting_stiffness: Literal[TWISTING_STIFFNESSES] = "lubkin"  # type: ignore[valid-type]
    twisting_stiffness_factor: PositiveFloat = 1.0

    @model_validator(mode="after")
    def _intervals_fit(self) -> Numerics:
        for key in ("thermo_interval", "dump_interval"):
            if getattr(self, key) < self.timestep:
                raise ValueError(f"{key} ({getattr(self, key)}) is shorter than the timestep ({self.timestep})")
        if self.duration < self.timestep:
            raise ValueError("duration is shorter than one timestep")
        for key in ("duration", "thermo_interval", "dump_interval", "early_stop.check_interval"):
            value = self.early_stop.check_interval if key.startswith("early_stop") else getattr(self, key)
            if value / self.timestep > MAX_ENGINE_STEPS:
                raise ValueError(f"timestep {self.timestep:g} s makes {key} ({value:g} s) {value / self.timestep:.3g} "
                                 f"steps, more than the engine can count ({MAX_ENGINE_STEPS}); use a timestep of at "
                                 f"least {value / MAX_ENGINE_STEPS:.3g} s")
        if self.remove_departed:
            checks, dumps = round(self.early_stop.check_interval / self.timestep), round(self.dump_interval / self.timestep)
            if checks % max(1, dumps):
                raise ValueError(f"remove_departed needs early_stop.check_interval ({self.early_stop.check_interval}) to "
                                 f"be a multiple of dump_interval ({self.dump_interval}): the last frame of a removed "
                                 "grain must be its state when it left")
        return self


def _nonempty(values: list) -> list:
    if len(values) == 0:
        raise ValueError("an axis needs at least one value")
    if len(set(values)) != len(values):
        raise ValueError("an axis lists a value twice")
    return values


# numerics keys renamed, old name -> new: the friction law under the engine's keyword, the springs' damping
# with its unit in its name. A sweep file may still use an old name: load_sweep reads it as the new one and
# warns. The stored spec (spec.json, run records, run ids) keeps the old names, which the store's record
# fields and the report read, until they take the new ones: RunSpec writes and reads them.
RENAMED_NUMERICS = {"friction_mode": "friction", "spring_damping": "spring_damping_ratio"}
_STORED_NAMES = {new: old for old, new in RENAMED_NUMERICS.items()}


def numerics_of_stored(stored: dict) -> dict:
    """A stored spec's numerics (the records' names) under Numerics' field names, with each key its identity
    leaves out (IDENTITY_OPTIONAL) at the value it means there: absent from a stored spec, such a key held
    that value when the run was made, whatever Numerics' default is now."""
    return {**IDENTITY_OPTIONAL, **{RENAMED_NUMERICS.get(key, key): value for key, value in stored.items()}}


# numerics keys that a run's identity leaves out while they keep these values (RunSpec.identity): the
# contact keywords a deck leaves out then (model.contact_model), the engine's defaults. A stored spec without
# one of them was made with this value (numerics_of_stored), even where Numerics' default is another.
IDENTITY_OPTIONAL = OPTIONAL_DEFAULTS


class Axes(_Strict):
    n_grains: list[Annotated[int, Field(ge=2, le=MAX_GRAINS)]]  # the target's grains (and the projectile's, alone)
    # the projectile's grains, when it is another aggregate than a rotated copy of the target (unequal sizes);
    # left out: equal sizes, the paper's collisions
    projectile_grains: list[Annotated[int, Field(ge=2, le=MAX_GRAINS)]] | None = None
    filling_factor: list[Annotated[float, Field(gt=0, lt=0.74)]] = [0.28]
    velocity: list[PositiveFloat]
    damping_ratio: list[NonNegativeFloat] = [1.0]  # A / A_orig
    repeats: Annotated[Annotated[int, Field(ge=1, le=MAX_REPEATS)] | list[Annotated[int, Field(ge=0)]],
                       Field(validate_default=True)] = 1
    impact_parameter: list[Annotated[float, Field(ge=0, lt=1)]] = [0.0]  # b / (R_1 + R_2)

    _check = field_validator("n_grains", "filling_factor", "velocity", "damping_ratio", "impact_parameter")(
        classmethod(lambda cls, v: _nonempty(v))
    )

    @field_validator("projectile_grains")
    @classmethod
    def _projectiles(cls, v):
        return None if v is None else _nonempty(v)

    def values(self, name: str) -> list:
        """The values of axis `name`; [None] for projectile_grains left out (each projectile the target's copy)."""
        values = getattr(self, name)
        return [None] if values is None else values

    @field_validator("repeats")
    @classmethod
    def _seeds(cls, v):
        if isinstance(v, int):
            return list(range(v))
        if len(v) > MAX_REPEATS:
            raise ValueError(f"more than {MAX_REPEATS} seeds")
        return _nonempty(v)


class Cluster(_Strict):
    """How `campaign run` asks for resources: defaults of its options of the same name (which win)."""

    jobs: Annotated[int, Field(ge=1)] = 4  # Slurm jobs, each one worker running one run at a time
    partition: str | None = None  # Slurm partition (default: the cluster's)
    walltime: str = "01:00:00"  # of each Slurm job
    memory: str = "2GB"  # of each Slurm job
    mpi_ranks: Annotated[int, Field(ge=1)] = 1  # MPI ranks per run (Slurm: tasks per job)

    @field_validator("walltime", mode="before")
    @classmethod
    def _walltime(cls, v: object) -> str:
        if isinstance(v, int):  # YAML reads 12:00:00 unquoted as a number of seconds
            raise ValueError(f"walltime must be quoted, e.g. walltime: '12:00:00' (YAML read it as the number {v})")
        if not WALLTIME_PATTERN.match(v) or walltime_seconds(v) == 0:
            raise ValueError(f"walltime {v!r} is not HH:MM:SS (or D-HH:MM:SS), e.g. 04:00:00")
        return v

    @field_validator("memory")
    @classmethod
    def _memory(cls, v: str) -> str:
        if not MEMORY_PATTERN.match(v):
            raise ValueError(f"memory {v!r} is not a size such as 2GB or 500MB")
        return v

    @property
    def walltime_seconds(self) -> int:
        return walltime_seconds(self.walltime)


def walltime_seconds(walltime: str) -> int:
    """Seconds of a Slurm time limit [D-]HH:MM:SS."""
    days, hours, minutes, seconds = WALLTIME_PATTERN.match(walltime).groups()
    return ((int(days or 0) * 24 + int(hours)) * 60 + int(minutes)) * 60 + int(seconds)


class Sweep(_Strict):
    name: str
    description: str = ""
    store: str | None = None
    material: str = "silica"
    aggregate_seed: Annotated[int, Field(ge=0)] = 0
    axes: Axes
    zip: list[list[Literal[AXIS_NAMES]]] = []  # type: ignore[valid-type]
    numerics: Numerics = Numerics()
    cluster: Cluster = Cluster()

    @field_validator("name")
    @classmethod
    def _file_name(cls, v: str) -> str:
        problem = campaign_name_problem(v)
        if problem:
            raise ValueError(problem)
        return v

    @model_validator(mode="after")
    def _zip_groups(self) -> Sweep:
        seen: set[str] = set()
        for group in self.zip:
            if len(group) < 2:
                raise ValueError("a zip group needs at least two axes")
            if "projectile_grains" in group and self.axes.projectile_grains is None:
                raise ValueError("a zip group names projectile_grains, which axes does not give")
            lengths = {name: len(self.axes.values(name)) for name in group}
            if len(set(lengths.values())) != 1:
                raise ValueError(f"axes zipped together need equal lengths, got {lengths}")
            if seen & set(group):
                raise ValueError(f"an axis appears in two zip groups: {sorted(seen & set(group))}")
            seen |= set(group)
        return self


def run_count(sweep: Sweep) -> int:
    """How many runs `expand` makes of the sweep (its zip groups vary together)."""
    zipped = {name for group in sweep.zip for name in group}
    count = math.prod(len(sweep.axes.values(group[0])) for group in sweep.zip)
    return count * math.prod(len(sweep.axes.values(name)) for name in AXIS_NAMES if name not in zipped)


class RunSpec(BaseModel):
    """One fully resolved run: everything that determines its result."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    sweep: str
    material: dict
    n_grains: int
    filling_factor: float
    aggregate_seed: int
    velocity: float
    damping_ratio: float
    orientation_seed: int
    impact_parameter: float
    numerics: Numerics
    # the projectile's grains when it differs from the target's (None: a rotated copy of the target, the
    # paper's collisions); left out of the spec's JSON when None, so that equal sizes keep their ids
    projectile_grains: int | None = None

    @model_validator(mode="before")
    @classmethod
    def _read_stored_names(cls, data: object) -> object:
        """A stored spec names its numerics as the records do (RENAMED_NUMERICS): read them as the fields."""
        if isinstance(data, dict) and isinstance(data.get("numerics"), dict):
            data = {**data, "numerics": numerics_of_stored(data["numerics"])}
        return data

    @model_serializer(mode="wrap")
    def _as_stored(self, handler) -> dict:
        """The spec as it is stored: equal sizes without projectile_grains, so that they keep their ids, and
        the numerics under the names of the records (RENAMED_NUMERICS)."""
        data = handler(self)
        if data.get("projectile_grains") is None:
            data.pop("projectile_grains", None)
        data["numerics"] = {_STORED_NAMES.get(key, key): value for key, value in data["numerics"].items()}
        return data

    @property
    def target_grains(self) -> int:
        """N_t, the grains of the target (aggregate 0 of the scene)."""
        return self.n_grains

    @property
    def projectile_n(self) -> int:
        """N_p, the grains of the projectile (aggregate 1): projectile_grains, else the target's N."""
        return self.n_grains if self.projectile_grains is None else self.projectile_grains

    @property
    def total_grains(self) -> int:
        """N_t + N_p, the grains of the scene (2N for equal sizes)."""
        return self.n_grains + self.projectile_n

    @property
    def damping_a(self) -> float:
        """A = damping_ratio * A_orig [s] (Eq. 6)."""
        return self.damping_ratio * self.material["damping_a_orig"]

    def material_obj(self) -> Material:
        return Material(**self.material)

    def identity(self) -> dict:
        """What determines the result: the spec without the sweep's name, and without the numerics added
        later (IDENTITY_OPTIONAL) where they keep their defaults, so that such specs keep their ids."""
        data = self.model_dump(mode="json")
        data.pop("sweep")
        for key, default in IDENTITY_OPTIONAL.items():
            if data["numerics"].get(key) == default:
                del data["numerics"][key]
        return data

    def run_id(self, versions: dict[str, str]) -> str:
        """Hash of the resolved spec plus `versions` (the code digest and engine version, `campaign.versions`)."""
        payload = json.dumps({"spec": self.identity(), "versions": versions}, sort_keys=True)
        return hashlib.sha256(payload.encode()).hexdigest()[:16]

    def label(self) -> str:
        sizes = f"{self.n_grains}" if self.projectile_grains is None else f"{self.n_grains}+{self.projectile_grains}"
        return (
            f"N={sizes} v={self.velocity:g} A/Ao={self.damping_ratio:g} "
            f"seed={self.orientation_seed}" + (f" b={self.impact_parameter:g}" if self.impact_parameter else "")
        )


def load_sweep(path: str | Path) -> Sweep:
    """Parse and validate a sweep file; raise one DustError naming the file, key and line of each problem."""
    return parse_sweep(read_text(Path(path), "sweep"), path)


def parse_sweep(text: str, path: str | Path) -> Sweep:
    """load_sweep of `text`, the content of the sweep file at `path` (which messages name)."""
    path = Path(path)
    node, data = parse_yaml(text, path, "sweep")
    if not isinstance(data, dict):
        raise DustError(f"{path}: a sweep file must be a mapping with keys 'name', 'axes', ...")
    sweep = validated(Sweep, with_current_names(data, path, node), path, node)
    if run_count(sweep) > MAX_RUNS:
        raise DustError(f"{path}:line {_key_lines(node)[('axes',)]}: key 'axes': the axes expand to "
                        f"{run_count(sweep)} runs, more than {MAX_RUNS}; split the sweep")
    return sweep


def with_current_names(data: dict, path: Path, node) -> dict:
    """The sweep file's mapping with each old numerics key (RENAMED_NUMERICS) under its new name, and a
    DustWarning naming the file, the line and the new name for each; DustError if a file sets both."""
    numerics = data.get("numerics")
    if not isinstance(numerics, dict) or not set(numerics) & set(RENAMED_NUMERICS):
        return data
    lines = _key_lines(node)
    current = dict(numerics)
    for old, new in RENAMED_NUMERICS.items():
        if old not in current:
            continue
        where = f"{path}:line {lines.get(('numerics', old), '?')}"
        if new in current:
            raise DustError(f"{where}: key 'numerics.{old}' is the old name of 'numerics.{new}', which the file "
                            f"sets too; keep 'numerics.{new}' only")
        warnings.warn(DustWarning(f"{where}: key 'numerics.{old}' is now called 'numerics.{new}' (the same "
                                  f"setting); it was read as 'numerics.{new}': rename it"), stacklevel=3)
        current[new] = current.pop(old)
    return {**data, "numerics": current}


def cluster_options(sweep: Sweep, **options) -> Cluster:
    """The sweep's `cluster:` block with the command line's options (those not None) in their place."""
    given = {key: value for key, value in options.items() if value is not None}
    try:
        return Cluster.model_validate({**sweep.cluster.model_dump(exclude_unset=True), **given})
    except ValidationError as exc:  # the block itself was checked with the file: it is an option
        err = exc.errors()[0]
        option = "--" + str(err["loc"][0]).replace("_", "-")
        raise DustError(f"{option}: {err['msg'].removeprefix('Value error, ')}") from None


def sweep_material(sweep: Sweep, sweep_path: Path) -> Material:
    """`material:` of a sweep: silica, a shipped material by name (ice), or a file relative to the sweep's."""
    if sweep.material == "silica" or shipped_material(sweep.material):
        return resolve_material(sweep.material)
    candidate = Path(sweep.material)
    if not candidate.is_absolute():
        candidate = sweep_path.parent / candidate
    return resolve_material(candidate)


def expand(sweep: Sweep, material: Material) -> list[RunSpec]:
    """The Cartesian product of the axes, with each zip group varying together, in the order they are run."""
    zipped = {name for group in sweep.zip for name in group}
    factors: list[list[dict]] = []
    for group in sweep.zip:
        columns = [sweep.axes.values(name) for name in group]
        factors.append([dict(zip(group, values, strict=True)) for values in zip(*columns, strict=True)])
    for name in AXIS_NAMES:
        if name not in zipped:
            factors.append([{name: value} for value in sweep.axes.values(name)])
    # the material as the contact law sees it: the sweep's reading of the paper's Y on top of the file's
    simulated = material.with_factor(material.youngs_modulus_factor * sweep.numerics.youngs_modulus_factor)
    runs = []
    for combination in itertools.product(*factors):
        point: dict = {}
        for part in combination:
            point.update(part)
        # a projectile of the target's size is the target's rotated copy: the equal-size run itself
        projectile = None if point["projectile_grains"] == point["n_grains"] else point["projectile_grains"]
        runs.append(
            RunSpec(
                sweep=sweep.name,
                material=simulated.to_dict(),
                n_grains=point["n_grains"],
                filling_factor=point["filling_factor"],
                aggregate_seed=sweep.aggregate_seed,
                velocity=point["velocity"],
                damping_ratio=point["damping_ratio"],
                orientation_seed=point["repeats"],
                impact_parameter=point["impact_parameter"],
                numerics=sweep.numerics,
                projectile_grains=projectile,
            )
        )
    # orientation first: a campaign stopped part-way has run every set of the design equally often
    # (each orientation of every set before the next orientation of any), a balanced design
    runs.sort(key=lambda r: (r.orientation_seed, r.n_grains, -r.projectile_n, r.filling_factor, r.velocity,
                             r.damping_ratio, r.impact_parameter))
    return runs
