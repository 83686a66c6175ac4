"""The settings a sweep gives every one of its runs (material, aggregate seed, numerics), read from run specs.

Runs of one campaign differ only in the sweep's axes; `mixed_settings` and `settings_difference` say where
specs of runs differ beyond them (runs of two sweeps of one name). It compares specs only, reads no files.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

# what varies from run to run of one sweep: its axes (sweep.AXIS_NAMES, `repeats` as the orientation seed),
# and the name of the sweep that ran it first (runs of one spec are shared by campaigns)
PER_RUN_KEYS = ("sweep", "n_grains", "projectile_grains", "filling_factor", "velocity", "damping_ratio", "orientation_seed",
                "impact_parameter")


def sweep_settings(spec: dict) -> dict[str, object]:
    """The spec but its PER_RUN_KEYS, flattened: {"numerics.timestep": 5e-11, "material.name": "silica", ...}."""
    flat: dict[str, object] = {}

    def walk(prefix: str, value: object) -> None:
        if isinstance(value, dict):
            for key, item in value.items():
                walk(f"{prefix}{key}.", item)
        else:
            flat[prefix.removesuffix(".")] = value

    walk("", {key: value for key, value in spec.items() if key not in PER_RUN_KEYS})
    return flat


def _first_difference(settings: Sequence[dict[str, object]]) -> str | None:
    """The first key (sorted) whose value is not the same in all of `settings`."""
    keys = sorted(set().union(*settings))
    return next((key for key in keys if len({repr(s.get(key)) for s in settings}) > 1), None)


def settings_difference(a: dict, b: dict) -> tuple[str, object, object] | None:
    """(key, a's value, b's value) for the first sweep setting in which specs a and b differ; None if none."""
    settings = [sweep_settings(a), sweep_settings(b)]
    key = _first_difference(settings)
    return None if key is None else (key, settings[0].get(key), settings[1].get(key))


def mixed_settings(specs: Sequence[dict]) -> str | None:
    """Where the sweep settings of these runs' specs differ, as "key: value (n runs), other value (m runs)"
    for the first key that differs; None if they are one sweep's."""
    settings = [sweep_settings(spec) for spec in specs]
    key = _first_difference(settings)
    if key is None:
        return None
    counts = Counter(repr(s.get(key)) for s in settings)
    return f"{key}: " + ", ".join(f"{value} ({n} run{'s' if n != 1 else ''})" for value, n in counts.most_common())
