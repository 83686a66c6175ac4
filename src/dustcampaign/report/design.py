"""A campaign's design and model reading, the report's first words on it: its sets and orientations against
the paper's design (campaigns/paper.yaml), the orientations held back until every set has them, and the table
of the contact model's reading, versions, closure and cost the records were made with."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..model.contact_model import OPTIONAL_DEFAULTS
from .mass_ratio import has_two_sizes
from .mass_ratio_section import projectile_of
from .paper_values import PAPER_CAMPAIGN, paper_design
from .scaling import SET_KEYS
from .section import AXIS_SYMBOLS, STAND_IN_N, Section, equal_sizes, set_keys
from .text import md_table as _md_table

__all__ = ["balanced_part", "add_design", "add_reading", "DEFAULT_READING"]

_US = 1e6


def balanced_part(records: list[dict]) -> tuple[list[dict], list[dict]]:
    """(the records of the orientation seeds every set (N, v, A; two sizes: and N_p) has, the others). A campaign run in parts
    stops part-way through an orientation; its runs of that orientation wait here until every set has
    one. Where no seed is common to all sets, nothing is held back."""
    def set_of(r):
        return (*(float(r["spec"][k]) for k in SET_KEYS), projectile_of(r["spec"]))

    seeds_of: dict[tuple, set] = {}
    for r in records:
        seeds_of.setdefault(set_of(r), set()).add(r["spec"]["orientation_seed"])
    common = set.intersection(*seeds_of.values()) if seeds_of else set()
    if not common:
        return records, []
    kept = [r for r in records if r["spec"]["orientation_seed"] in common]
    return kept, [r for r in records if r["spec"]["orientation_seed"] not in common]


def add_design(sec: Section, table: pd.DataFrame, damaged: dict, held_back: list[dict]) -> None:
    two_sizes = has_two_sizes(table)
    sets = table.groupby(set_keys(table)).size()
    per_set = sorted(set(sets.tolist()))
    seeds = sorted(table["orientation_seed"].unique().tolist())
    orient = f"{per_set[0]}" if len(per_set) == 1 else f"{per_set[0]}-{per_set[-1]} (unbalanced)"
    values = {k: sorted(table[k].unique().tolist()) for k in SET_KEYS}
    waiting = sorted({r["spec"]["orientation_seed"] for r in held_back})
    sec.data["design"] = {"runs": len(table), "sets": len(sets), "orientations_per_set": per_set,
                          "orientation_seeds": seeds, "damaged": len(damaged), "held_back": len(held_back),
                          **{k: values[k] for k in SET_KEYS}}
    if two_sizes:
        sec.data["design"]["projectile_grains"] = sorted(int(n) for n in table["projectile_grains"].unique())
    sec.add(f"{len(table)} run records, {len(sets)} sets {'(N_t, N_p, v, A)' if two_sizes else '(N, v, A)'}, **{orient} orientation{'' if orient == '1' else 's'} "
            "per set** "
            f"(seeds {', '.join(str(s) for s in seeds)}); {len(damaged)} damaged record(s) left out"
            + (f"; {len(held_back)} record(s) of orientation(s) {', '.join(str(s) for s in waiting)}, which not "
               "every set has yet (the campaign's next part), held back from everything below" if held_back else "")
            + ".", "",
            f"- N = {', '.join(str(int(n)) for n in values['n_grains'])} grains per aggregate"
            + (" (the target, N_t)" if two_sizes else ""),
            *([f"- N_p = {', '.join(str(n) for n in sec.data['design']['projectile_grains'])} grains in the projectile "
               f"(mass ratio N_p/N_t = {', '.join(f'{r:.3g}' for r in sorted(table['mass_ratio'].unique()))})"]
              if two_sizes else []),
            f"- v = {', '.join(f'{v:g}' for v in values['velocity'])} m/s",
            f"- A = {', '.join(f'{a:g}' for a in values['damping_ratio'])} A_orig", "")
    if sec.name == PAPER_CAMPAIGN:
        paper = paper_design()
        missing = [f"{AXIS_SYMBOLS[k]} = {v:g}" for k in SET_KEYS for v in paper[k] if v not in values[k]]
        full = len(paper["n_grains"]) * len(paper["velocity"]) * len(paper["damping_ratio"])
        present = {(int(n), float(v), float(a)) for n, v, a in sets.index}
        absent = [(n, v, a) for n in paper["n_grains"] for v in paper["velocity"]
                  for a in paper["damping_ratio"] if (int(n), float(v), float(a)) not in present]
        if absent:
            balance = (f"**not yet a balanced part of the design: {len(absent)} of its {full} sets have no run yet** "
                       f"({', '.join(f'N = {n}, {v:g} m/s, {a:g} A_orig' for n, v, a in absent)}); the fit and the "
                       "per-set numbers below are of the sets present only")
        elif len(per_set) > 1:
            balance = (f"**not a balanced part of the design: its sets have {orient} orientations** (the next "
                       "orientation is under way); sets with more runs weigh more in the fit, and a set that lacks an "
                       "orientation the bootstrap draws has fewer runs in that resample"
                       + ("" if min(per_set) > 1 else "; a set with one orientation leaves it nothing to resample, so "
                          "the fit has no error estimate"))
        elif per_set[0] >= paper["orientations"]:
            balance = f"every set of the design has all its {paper['orientations']} orientations: the full design"
        else:
            balance = "every set of the design has the same seeds: a balanced part of it"
        sec.add(f"The paper's design is {full} sets x {paper['orientations']} orientations = "
                f"{full * paper['orientations']} runs; here {len(table)} "
                f"({'every value of N, v and A present' if not missing else 'missing: ' + ', '.join(missing)}); "
                f"{balance}.", "")
    elif two_sizes:
        equal = equal_sizes(table)
        sec.add("A campaign of two sizes, a target of N_t grains and a projectile of N_p: every set below keeps its "
                "(N_t, N_p) apart. The paper's statements are about two equal aggregates, so they are judged here on "
                f"this campaign's {len(equal)} runs of equal sizes only (N = "
                f"{', '.join(str(int(n)) for n in sorted(equal['n_grains'].unique())) or 'none'}), by the rule for a "
                "campaign of other sizes than the paper's: a statement about one of the paper's sets is compared on "
                f"that set or on one of the same v and A with N within {100 * STAND_IN_N:.0f} % of it; the unequal "
                "runs are in the mass-ratio section.", "")
    else:
        sec.add("Not the paper's sizes: the paper ran N = 1250, 2500, 3750 at v = 10-30 m/s, A = 0.5, 0.75, "
                "1.0 A_orig, 10 orientations. A statement about one of the paper's sets is compared here only on "
                f"that set or on one of the same v and A with N within {100 * STAND_IN_N:.0f} % of it (named as "
                "standing in); any other is not compared, and the verdict lines at the end say which.", "")


def add_reading(sec: Section, records: list[dict], table: pd.DataFrame) -> None:
    keys = {"friction_mode": ("numerics", "friction_mode"), "youngs_modulus_factor": ("numerics", "youngs_modulus_factor"),
            "spring_reset": ("numerics", "spring_reset"), "spring_damping": ("numerics", "spring_damping"),
            "tangential_youngs_factor": ("numerics", "tangential_youngs_factor"),
            **{key: ("numerics", key) for key in OPTIONAL_DEFAULTS},
            "timestep [ps]": ("numerics", "timestep"), "duration [us]": ("numerics", "duration"),
            "dump interval (X, N_s series) [us]": ("numerics", "dump_interval"),
            "thermo interval (energies) [ns]": ("numerics", "thermo_interval"),
            "early stop": ("numerics", "early_stop"),
            "fragments that left for good removed": ("numerics", "remove_departed")}
    scale = {"timestep [ps]": 1e12, "duration [us]": 1e6, "dump interval (X, N_s series) [us]": 1e6,
             "thermo interval (energies) [ns]": 1e9}
    rows, reading, unset = [], {}, []
    for label, (part, key) in keys.items():
        found = []
        for rec in records:
            value = rec["spec"][part].get(key)
            if value is None and key in OPTIONAL_DEFAULTS:  # a record from before the key: its default, then
                value = OPTIONAL_DEFAULTS[key]
                unset.append(key)
            if key == "early_stop":
                value = "on" if (value or {}).get("enabled") else "off"
            elif key == "remove_departed":
                value = "on" if value else "off"
            elif label in scale and value is not None:
                value = float(f"{value * scale[label]:.6g}")
            if value not in found:
                found.append(value)
        reading[label] = found
        rows.append([label, ", ".join(str(v) for v in found)])
    strides = sorted({rec.get("thermo_stride", 1) for rec in records})
    rows.append(["thermo lines kept in the record (stride)", ", ".join(str(s) for s in strides)])
    rows.append(["material", ", ".join(sorted(table["material"].unique()))])
    for label in ("code", "engine"):
        rows.append([f"version: {label}", ", ".join(sorted({str(r["versions"].get(label)) for r in records}))])
    ends = table["final_time_s"].to_numpy(dtype=float) * _US
    rows.append(["simulated time per run [us]", f"{np.nanmin(ends):.3g}-{np.nanmax(ends):.3g}"])
    closure = np.abs(table["closure_error"].to_numpy(dtype=float))
    rows.append(["energy closure max abs", f"{np.nanmax(closure):.2g} ({int((closure > 1e-3).sum())} runs above 1e-3)"])
    timing_labels = {"wall_time": "engine wall time", "engine_cpu_time": "engine CPU time"}
    for field, label in timing_labels.items():
        seconds = [(r.get("timing") or {}).get(field) for r in records]
        if any(seconds):
            rows.append([f"{label}, all runs [core-h]", core_hours_text(sum(s for s in seconds if s) / 3600)])
    # the cost of each part: engine CPU time where every record has it, else the run's wall time
    field = "engine_cpu_time" if all((r.get("timing") or {}).get("engine_cpu_time") for r in records) else "wall_time"
    label = timing_labels[field]
    per_seed = _core_hours_by(records, "orientation_seed", field)
    runs_of_n = table.groupby("n_grains").size()
    rows.append([f"{label} per orientation [core-h]",
                 ", ".join(f"{int(seed)}: {core_hours_text(hours)}" for seed, hours in per_seed.items())])
    rows.append([f"{label} per run, by N [core-min]",
                 ", ".join(f"N = {int(n)}: {60 * hours / runs_of_n[n]:.2f}"
                           for n, hours in _core_hours_by(records, "n_grains", field).items())])
    if has_two_sizes(table):
        runs_of_p = table.groupby("projectile_grains").size()
        rows.append([f"{label} per run, by N_p [core-min]",
                     ", ".join(f"N_p = {int(n)}: {60 * hours / runs_of_p[n]:.2f}"
                               for n, hours in _core_hours_by(records, "projectile_grains", field).items())])
    reading["cost"] = {"measure": field, "core_hours_per_orientation": {int(k): v for k, v in per_seed.items()}}
    reading["closure_max"] = float(np.nanmax(closure))
    sec.data["reading"] = reading
    default = _default_reading(reading)
    sec.add("### Model reading and timestep", "",
            "The reading of the paper's contact model these records were made with (the README's \"Model\" says "
            "what each choice means and why): "
            + ("**the default reading**: static springs capped at the yield values of Eqs. 9-12 with Mindlin's "
               "sliding and Lubkin's twisting stiffness, rolling and twisting by the same law as sliding, elastic "
               "reset of a slipping spring, the springs damped with A, Y x 0.5 in the contact law."
               if default else "**not the default reading**; see the table.")
            + (" Keys marked * are not in these records' specs, which predate them; the engine ran them with the "
               "value shown, their default." if unset else ""), "",
            _md_table(["", "value"], [[f"{label}*" if label in unset else label, value] for label, value in rows]))
    if (closure > 1e-3).any():
        sec.differences.append(f"{int((closure > 1e-3).sum())} run(s) close their energy balance worse than 1e-3.")


# the default reading of the contact model (workflow/sweep.py Numerics, README "Model"): the values the
# committed records were made with
DEFAULT_READING = {"friction_mode": ["static"], "youngs_modulus_factor": [0.5], "spring_reset": ["elastic"],
                   "spring_damping": [1.0], "tangential_youngs_factor": [1.0],
                   **{key: [value] for key, value in OPTIONAL_DEFAULTS.items()}}


def core_hours_text(hours: float) -> str:
    """Core-hours to two decimals, and a small campaign's (below 0.1) to two significant figures, not 0.00."""
    return f"{hours:.2f}" if hours >= 0.1 else f"{hours:.2g}"


def _default_reading(reading: dict) -> bool:
    """Whether every record of the campaign was made with the default reading (DEFAULT_READING)."""
    return all(reading.get(key) == value for key, value in DEFAULT_READING.items())


def _core_hours_by(records: list[dict], key: str, field: str) -> dict:
    """timing[field] (seconds of one core) summed over the records of each value of spec[key], in core-hours
    and key order; a record without it counts nothing."""
    hours: dict = {}
    for r in records:
        value = projectile_of(r["spec"]) if key == "projectile_grains" else r["spec"][key]
        hours[value] = hours.get(value, 0.0) + ((r.get("timing") or {}).get(field) or 0.0) / 3600
    return dict(sorted(hours.items()))
