"""The fields a run record must hold, and their types: what the table, the figures and the report read.

A record whose digest matches may still hold no run's record (edited and sealed again, written by another
tool); `record_problem` names its first missing or mistyped field. Shapes and types only: no physics, no files.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..errors import DustError
from ..model.materials import Material

Number = float | None  # a value the record rounded away as non-finite is None
Column = list[Number]


class _Fields(BaseModel):
    # strict: "thirty" is not a number, true is not 1; other keys are kept as they are
    model_config = ConfigDict(strict=True, extra="allow")


class _ChannelNames(_Fields):
    thermo: dict[str, str] | None = None


class _Summary(_Fields):
    final_time: Number = None
    final_X: Number = None
    final_Ns: Number = None
    N1: Number = None
    N2: Number = None
    n_fragments: Number = None
    outcome: str | None = None
    closure_error: Number = None
    table1: dict[str, Number] | None = None
    channel_names: _ChannelNames | None = None


class _Columns(_Fields):
    """Named columns of one length each."""

    __pydantic_extra__: dict[str, Column]

    @model_validator(mode="after")
    def _one_length(self) -> _Columns:
        (first, length), *others = ((name, len(values)) for name, values in self)  # declared first, then the rest
        for name, n in others:
            if n != length:
                raise ValueError(f"column {name} has {n} values, {first} {length}")
        return self


class _Series(_Columns):
    time: Column
    X: Column
    Ns: Column
    E_kin: Column


class _Thermo(_Columns):
    Time: Column


class _EarlyStop(_Fields):
    enabled: bool


class _Numerics(_Fields):
    timestep: float
    friction_mode: str
    early_stop: _EarlyStop
    spring_reset: str = "total"


class _Material(_Fields):
    name: str
    __pydantic_extra__: dict[str, float]  # its constants (model.materials.Material checks their names and values)


class _Spec(_Fields):
    material: _Material
    n_grains: int
    filling_factor: float
    aggregate_seed: int = 0
    velocity: float
    damping_ratio: float
    orientation_seed: int
    impact_parameter: float
    numerics: _Numerics


class _Record(_Fields):
    run_id: str
    campaign: str
    spec: _Spec
    versions: dict[str, str | None]
    timing: dict[str, Number | str] | None = None
    summary: _Summary
    series: _Series
    thermo: _Thermo
    thermo_stride: Annotated[int, Field(ge=1)] = 1


def record_problem(record: dict) -> str | None:
    """The first field of `record` (a run record's `record` part) that is missing or of another type than
    the readers of records take, as "key.key: what is wrong"; None if there is none."""
    try:
        _Record.model_validate(record)
    except ValidationError as exc:
        error = exc.errors()[0]
        message = "Input should be a mapping" if error["type"] == "model_type" else error["msg"]
        return f"{'.'.join(str(part) for part in error['loc'])}: {message.removeprefix('Value error, ')}"
    try:
        Material(**record["spec"]["material"])
    except (TypeError, ValueError, DustError) as exc:
        return f"spec.material: {exc}"
    return None
