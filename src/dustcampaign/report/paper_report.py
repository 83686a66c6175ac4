"""results/REPORT.md from the run records alone: per campaign Figs. 6-11, Table 1, the alpha/beta fit with
bootstrap errors, X and N_s per set, passage times, each next to the paper's statement, and where we differ.

It reads run records (records.campaign_records) and draws with figures/plots/scaling; it must not need a
store or the engine, and it computes no physics of its own beyond means, peaks and ratios of recorded series.
"""

from __future__ import annotations

import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from ..analysis.energy import CHANNELS, POWER_SMOOTHING_S, smoothed_power
from ..channels import BY_KEY
from ..errors import DustError
from ..io.atomic import write_text_atomic
from ..model.contact_model import OPTIONAL_DEFAULTS
from ..model.materials import Material
from ..model.pair import passage_time as pair_passage_time
from ..store.frames import campaign_excerpt
from ..store.records import Records, campaign_records
from ..store.settings import mixed_settings
from .figures import (
    EARLY_STOP_NOTE,
    PAPER_TABLE1,
    PAPER_TABLE1_SET,
    _set_mean_series,
    campaign_figures,
    energy_balance_table,
    mark_early_ends,
)
from .figures import paper_table1_comparison as _table1_versus
from .mass_ratio import has_two_sizes
from .mass_ratio_section import mass_ratio_section, projectile_of
from .plots import CHANNEL_COLORS, new_figure, save_figure
from .results import READING_COLUMNS, records_series, records_table
from .scaling import (
    PAPER_ALPHA,
    PAPER_BETA,
    SET_KEYS,
    alpha_only,
    collapse_quality,
    curve_points,
    fit_beta,
    fits_at_paper_alpha,
    jackknife_scaling,
)
from .statements import (
    AGREES,
    DETECTABLE,
    DIFFERS,
    MATERIAL_FRACTION,
    RULE,
    SIGMAS,
    Statements,
    number_verdict,
)
from .style import log_ticks, ordered_colors, outside_legend
from .text import fmt as _fmt
from .text import md_table as _md_table
from .text import plus_minus as _pm

__all__ = ["PAPER_CAMPAIGN", "build_report", "campaign_section", "set_outcomes"]

PAPER_CAMPAIGN = "paper"
PAPER_DESIGN = {"n_grains": [1250, 2500, 3750], "velocity": [10.0, 15.0, 20.0, 25.0, 30.0],
                "damping_ratio": [0.5, 0.75, 1.0], "orientations": 10}
PAPER_ALPHA_RANGE = (0.6, 0.7)  # Sect. 3.2
FIG9_SETS = (("a", 1250, 20.0, 0.5), ("b", 1250, 20.0, 1.0), ("c", 3750, 10.0, 1.0))
FIG10_SETS = (("a", 1250, 20.0, 0.5), ("b", 1250, 20.0, 1.0))
# Fig. 11: (panel, what varies, the fixed N, v, A)
FIG11_PANELS = (("a", "velocity", {"n_grains": 2500, "damping_ratio": 0.75}),
                ("b", "n_grains", {"velocity": 20.0, "damping_ratio": 1.0}),
                ("c", "damping_ratio", {"n_grains": 2500, "velocity": 20.0}))
PAPER_PASSAGE_20 = {1250: 0.63e-6, 2500: 0.79e-6, 3750: 0.9e-6}  # Sect. 3.4, at 20 m/s
FIG11_TIME_SCALE = 0.2  # (c): "negligibly affected" read as times to E_kin = E/2 within 20 % of each other
DISSIPATION_FRACTION = 0.9  # the dissipation time: E_diss reaches this fraction of its value at the end
STAND_IN_N = 0.1  # a set of the paper's v and A, and N within this fraction of the paper's N, stands in for its set
READOUT_TIMES_US = (5.0, 10.0, 20.0, 40.0)  # when N_s is read for the exponents-by-time table
FRAGMENTING_X = 0.15  # Sect. 3.2: a collision with X below this is fragmenting
NEARLY_ALL = 0.8  # Fig. 6's "nearly all collisions [...] become fragmenting" read as at least this share of the sets
# when the paper's snapshots suggest its Sect. 3.1 numbers are read: Figs. 3-5 end at 3 us, where "the collision is
# terminated"; and 2 us, the snapshot of Figs. 2-5 nearest the peak of N_s (Fig. 9: 1.5-2.5 us)
SNAPSHOT_TIMES_US = (2.0, 3.0)
# Sect. 2.3: "The results presented below are all averages over these 10 simulations"; a value of the
# paper is then a mean of 10 runs, whose standard error we estimate from our own scatter per run
PAPER_RUNS = 10
_US, _UW, _PJ = 1e6, 1e6, 1e12
_NAMES = {"n_grains": "N", "velocity": "v", "damping_ratio": "A"}
_UNITS = {"n_grains": "", "velocity": " m/s", "damping_ratio": " A_orig"}


# ---------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------
def _set_label(n, v, a) -> str:
    return f"N = {int(n)}, v = {v:g} m/s, A = {a:g} A_orig"


def _set_keys(table: pd.DataFrame) -> list[str]:
    """The keys of one set (the orientations averaged): N, v, A, and for a campaign of two sizes also N_p, so
    that each (N_t, N_p) stays apart (N is then the target's)."""
    return ["n_grains", "projectile_grains", "velocity", "damping_ratio"] if has_two_sizes(table) else SET_KEYS


def _equal_sizes(table: pd.DataFrame) -> pd.DataFrame:
    """The runs of equal sizes (N_p = N_t), on which the paper's statements are judged: all of an equal-size
    campaign's."""
    return table[table["projectile_grains"] == table["n_grains"]] if has_two_sizes(table) else table


def _paper_set(table: pd.DataFrame, **wanted) -> tuple[dict | None, bool]:
    """The set of `table` (its N, v, A values for the keys in `wanted`) equal to `wanted`, else the one that may
    stand in for it: every value but N the same and N within STAND_IN_N of the wanted N (the nearest such);
    (None, False) when there is neither. Second: exact? A set further off is no comparison with the paper's."""
    keys = list(wanted)
    cand = table[keys].drop_duplicates()
    for k in keys:
        if k != "n_grains":
            cand = cand[np.isclose(cand[k].to_numpy(dtype=float), wanted[k])]
    if cand.empty:
        return None, False
    if "n_grains" not in wanted:
        return {k: cand.iloc[0][k].item() for k in keys}, True
    off = np.abs(cand["n_grains"].to_numpy(dtype=float) / wanted["n_grains"] - 1.0)
    i = int(np.argmin(off))
    if off[i] > STAND_IN_N:
        return None, False
    return {k: cand.iloc[i][k].item() for k in keys}, bool(off[i] == 0.0)


def _select(table: pd.DataFrame, **values) -> pd.DataFrame:
    mask = np.ones(len(table), bool)
    for k, v in values.items():
        mask &= np.isclose(table[k].to_numpy(dtype=float), v)
    return table[mask]


def _thermo_of(record: dict, columns: list[str] | None = None) -> dict[str, np.ndarray]:
    """The record's thermo columns (all, or `columns` and Time), by time, strictly increasing (the newest of
    equal times kept); a value the record rounded away as non-finite (None) is NaN."""
    th = record["thermo"]
    t = np.asarray(th["Time"], dtype=float)
    order = np.argsort(t, kind="stable")
    t = t[order]
    keep = np.concatenate([np.diff(t) > 0, [True]]) if len(t) else np.zeros(0, bool)
    names = th if columns is None else ["Time", *(c for c in columns if c in th)]
    return {k: np.asarray(th[k], dtype=float)[order][keep] for k in names}


def _channel_columns(record: dict) -> dict[str, str]:
    names = (record["summary"].get("channel_names") or {}).get("thermo") or {}
    return {c: names.get(c, BY_KEY[c].engine) for c in CHANNELS}


# ---------------------------------------------------------------------------
# numbers
# ---------------------------------------------------------------------------
def set_outcomes(table: pd.DataFrame) -> pd.DataFrame:
    """Per set (N, v, A; two sizes: (N_t, N_p, v, A)): runs, E/E_sep, mean and standard error of the mean of
    final X and N_s."""
    grouped = table.groupby(_set_keys(table), sort=True)
    out = grouped.agg(runs=("final_Ns", "size"), E_over_Esep=("E_over_Esep", "first"),
                      X=("final_X", "mean"), X_std=("final_X", "std"),
                      Ns=("final_Ns", "mean"), Ns_std=("final_Ns", "std")).reset_index()
    root = np.sqrt(out["runs"].to_numpy(dtype=float))
    out["X_se"] = out.pop("X_std").fillna(0.0) / root
    out["Ns_se"] = out.pop("Ns_std").fillna(0.0) / root
    return out


def _dissipation_time(record: dict) -> float | None:
    """Time at which E_diss = -sum of the channels first reaches DISSIPATION_FRACTION of its last value."""
    cols = _channel_columns(record)
    th = _thermo_of(record, list(cols.values()))
    if not all(c in th for c in cols.values()):
        return None
    e_diss = -sum(th[c] for c in cols.values())
    if not len(e_diss) or not np.isfinite(e_diss[-1]) or e_diss[-1] <= 0:
        return None
    return float(th["Time"][int(np.argmax(e_diss >= DISSIPATION_FRACTION * e_diss[-1]))])


def _mean_power(records: list[dict], until: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Mean over runs of each channel's power (Gaussian 15 ns, energy.smoothed_power) on the first
    run's thermo times up to `until`."""
    grid = None
    acc: dict[str, list] = {c: [] for c in CHANNELS}
    for rec in records:
        cols = _channel_columns(rec)
        th = _thermo_of(rec, list(cols.values()))
        t = th["Time"]
        if grid is None:
            grid = t[t <= until + 1e-12]
        for c in CHANNELS:
            acc[c].append(np.interp(grid, t, smoothed_power(t, th[cols[c]], POWER_SMOOTHING_S)))
    return grid, {c: np.mean(v, axis=0) for c, v in acc.items()}


def _kinetic_series(records: list[dict]) -> dict[str, dict]:
    """Run id -> {"time", "E_kin"}: the translational kinetic energy of every grain, for
    figures._set_mean_series. The grains the deck deleted as departed count with their state when
    deleted: the thermo's e_kin leaves them out, the frames' series (analysis.summary) keeps them. So
    the thermo's lines (10 ns apart) until the first deletion (n_left > 0), the frames (one per
    dump_interval) after it; a deletion follows a frame, at which both hold every grain."""
    out = {}
    for rec in records:
        th = _thermo_of(rec, ["e_kin", "n_left"])
        if "e_kin" not in th:
            continue
        t, e_kin = th["Time"], th["e_kin"]
        if "n_left" in th and (th["n_left"] > 0).any():
            first = int(np.argmax(th["n_left"] > 0))
            frame_t = np.asarray(rec["series"]["time"], dtype=float)
            later = frame_t > t[first - 1]
            t = np.concatenate([t[:first], frame_t[later]])
            e_kin = np.concatenate([e_kin[:first], np.asarray(rec["series"]["E_kin"], dtype=float)[later]])
        out[rec["run_id"]] = {"time": t, "E_kin": e_kin}
    return out


# ---------------------------------------------------------------------------
# the sections of one campaign
# ---------------------------------------------------------------------------
class _Section:
    """Markdown lines, numbers for report.json and the plain differences of one campaign."""

    def __init__(self, name: str, fig_dir: Path, md_root: Path) -> None:
        self.name, self.fig_dir, self.md_root = name, fig_dir, md_root
        self.lines: list[str] = []
        self.data: dict = {"campaign": name}
        self.differences: list[str] = []  # material differences that are no statement of the paper's
        self.statements = Statements()
        self.figures: list[Path] = []

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def number(self, where: str, claim: str, ours: float, se: float | None, paper: float | tuple[float, float],
               paper_text: str | None = None, unit: str = "", digits: int = 3, accuracy: float | None = None,
               rounding: float = 0.0, detail: str = "") -> str:
        """Judge our value ± se against the paper's (statements.number_verdict) and record the verdict line;
        returns the verdict."""
        verdict = number_verdict(ours, se, paper, accuracy, rounding)
        ours_text = (_pm(ours, se, digits) if se is not None and math.isfinite(se) else f"{ours:.{digits}f}") + unit
        if paper_text is None:
            paper_text = f"{paper:.{digits}f}{unit}" if not isinstance(paper, tuple) else f"{paper[0]:g}-{paper[1]:g}"
        return self.statements.add(where, claim, ours_text, paper_text, verdict, detail)

    def figure(self, path: Path, caption: str) -> None:
        self.figures.append(path)
        self.add(f"![{caption}]({os.path.relpath(path, self.md_root)})", "")


def _balanced_part(records: list[dict]) -> tuple[list[dict], list[dict]]:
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


def _design(sec: _Section, table: pd.DataFrame, damaged: dict, held_back: list[dict]) -> None:
    two_sizes = has_two_sizes(table)
    sets = table.groupby(_set_keys(table)).size()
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
        missing = [f"{_NAMES[k]} = {v:g}" for k in SET_KEYS for v in PAPER_DESIGN[k] if v not in values[k]]
        full = len(PAPER_DESIGN["n_grains"]) * len(PAPER_DESIGN["velocity"]) * len(PAPER_DESIGN["damping_ratio"])
        present = {(int(n), float(v), float(a)) for n, v, a in sets.index}
        absent = [(n, v, a) for n in PAPER_DESIGN["n_grains"] for v in PAPER_DESIGN["velocity"]
                  for a in PAPER_DESIGN["damping_ratio"] if (int(n), float(v), float(a)) not in present]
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
        elif per_set[0] >= PAPER_DESIGN["orientations"]:
            balance = f"every set of the design has all its {PAPER_DESIGN['orientations']} orientations: the full design"
        else:
            balance = "every set of the design has the same seeds: a balanced part of it"
        sec.add(f"The paper's design is {full} sets x {PAPER_DESIGN['orientations']} orientations = "
                f"{full * PAPER_DESIGN['orientations']} runs; here {len(table)} "
                f"({'every value of N, v and A present' if not missing else 'missing: ' + ', '.join(missing)}); "
                f"{balance}.", "")
    elif two_sizes:
        equal = _equal_sizes(table)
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


def _reading(sec: _Section, records: list[dict], table: pd.DataFrame) -> None:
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
            rows.append([f"{label}, all runs [core-h]", f"{sum(s for s in seconds if s) / 3600:.2f}"])
    # the cost of each part: engine CPU time where every record has it, else the run's wall time
    field = "engine_cpu_time" if all((r.get("timing") or {}).get("engine_cpu_time") for r in records) else "wall_time"
    label = timing_labels[field]
    per_seed = _core_hours_by(records, "orientation_seed", field)
    runs_of_n = table.groupby("n_grains").size()
    rows.append([f"{label} per orientation [core-h]",
                 ", ".join(f"{int(seed)}: {hours:.2f}" for seed, hours in per_seed.items())])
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


_PAPER_VALUE = {"alpha": f"{PAPER_ALPHA_RANGE[0]}-{PAPER_ALPHA_RANGE[1]} (2/3 used)", "beta": f"{PAPER_BETA}",
                "beta_at_paper_alpha": f"{PAPER_BETA}"}
_EXPONENT_WHERE = {"alpha": "Sect. 3.2, Fig. 7", "beta": "Fig. 8", "beta_at_paper_alpha": "Fig. 8"}
_EXPONENT_HEADER = ["exponent", "ours ± bootstrap", "16-84 %", "jackknife", "collapse quality S", "overlap", "paper",
                    "verdict"]


def _same_seeds_in_every_set(table: pd.DataFrame) -> bool:
    seeds = table.groupby(_set_keys(table))["orientation_seed"].agg(lambda s: tuple(sorted(s)))
    return seeds.nunique() == 1


def _without_error_if_single_orientations(fits: dict, table: pd.DataFrame) -> None:
    """A set with one orientation leaves the bootstrap nothing to resample there: its spread would count only
    the sets with more, so without at least two orientations in every set there is no error, and no verdict."""
    if int(table.groupby(_set_keys(table)).size().min()) < 2:
        for fit in fits.values():
            fit["stderr"], fit["interval"] = None, None


def _interval(fit: dict) -> str:
    """The 16-84 % interval of a fit's bootstrap, as the tables write it."""
    return f"{fit['interval'][0]:.3f} to {fit['interval'][1]:.3f}" if fit["interval"] else "n/a"


def _exponent_row(sec: _Section, label: str, key: str, fit: dict) -> list:
    """The table row of one fitted exponent (fit: ExponentFit.as_dict() with "jackknife") against the paper's
    value of `key` (alpha, beta, beta_at_paper_alpha): **differs** when more than SIGMAS errors away by both
    the bootstrap and the jackknife, **at the edge** when by one. Its verdict line: beyond (or at the edge of)
    our error and more than MATERIAL_FRACTION from the paper's value (its range's nearer edge) differs, within
    it detectable only."""
    lo, hi = PAPER_ALPHA_RANGE if key == "alpha" else (PAPER_BETA, PAPER_BETA)
    gap = max(lo - fit["value"], fit["value"] - hi, 0.0)
    has_error = (fit["stderr"] is not None and math.isfinite(fit["stderr"])
                 and fit["stderr"] > 1e-9 * max(1.0, abs(fit["value"])))
    beyond = has_error and gap > SIGMAS * fit["stderr"]
    jack = fit["jackknife"]["stderr"] if has_error and fit.get("jackknife") else None
    jack_beyond = beyond if jack is None else gap > SIGMAS * jack
    apart = (f"{gap / fit['stderr']:.1f} sigma by the bootstrap" + (f", {gap / jack:.1f} by the jackknife"
                                                                     if jack else "")) if has_error else ""
    if beyond and jack_beyond:
        verdict = f"**differs**: {apart}"
    elif beyond or jack_beyond:  # the two errors disagree on it
        verdict = f"**at the edge of our error**: {apart}"
    elif has_error:
        verdict = "agrees within our error"
    else:
        verdict = "no error estimate (a set with one orientation)" + (f"; {gap:.3f} outside the paper's"
                                                                       if gap else "")
    # beyond our error but within MATERIAL_FRACTION of the paper's value (its range's nearer edge): detectable only
    edge = lo if fit["value"] < lo else hi
    line = "beyond our error" if beyond and jack_beyond else "at the edge of our error"
    if not (beyond or jack_beyond):
        judged = AGREES if has_error else "no error estimate"
    else:
        judged = DETECTABLE if gap <= MATERIAL_FRACTION * abs(edge) else DIFFERS
    of_x = label.endswith("from X")
    sec.statements.add(_EXPONENT_WHERE[key] + (", X" if of_x else ", N_s"), label,
                       _pm(fit["value"], fit["stderr"]) + (f" (jackknife ± {jack:.3f})" if jack else ""),
                       _PAPER_VALUE[key], judged,
                       f"{label} = {_pm(fit['value'], fit['stderr'])} (bootstrap"
                       + (f"; jackknife ± {jack:.3f}" if jack else "")
                       + f"), the paper's {_PAPER_VALUE[key]}: {line}, {apart}.")
    return [label, _pm(fit["value"], fit["stderr"]), _interval(fit),
            f"± {fit['jackknife']['stderr']:.3f}" if fit.get("jackknife") else "n/a",
            _fmt(fit["quality"]), f"{100 * fit['overlap_fraction']:.0f} %", _PAPER_VALUE[key], verdict]


def _fit_section(sec: _Section, table: pd.DataFrame, files: dict, samples: int) -> None:
    sec.add("### Scaling fit: alpha and beta (Figs. 7, 8)", "")
    fit_json = files.get("fit_json")
    fits = json.loads(fit_json.read_text()) if fit_json else {}
    sec.data["fit"] = {k: fits[k] for k in ("alpha", "beta", "beta_at_paper_alpha") if k in fits}
    if not sec.data["fit"]:
        note = files["fit_md"].read_text().splitlines()[-1] if files.get("fit_md") else "no fit"
        sec.add(f"Not determined: {note.removeprefix('not determined: ')}", "")
        sec.statements.not_compared("Sect. 3.2, Figs. 7-8", "alpha and beta of the collapse",
                                    f"alpha {_PAPER_VALUE['alpha']}, beta {PAPER_BETA}",
                                    "not fitted: " + note.removeprefix("not determined: "))
        return
    _without_error_if_single_orientations(sec.data["fit"], table)
    if has_two_sizes(table):
        _two_size_fit(sec, table)
        return
    # the second error: leave each orientation out in turn (only where every set has the same orientations)
    jackknife = jackknife_scaling(table) if _same_seeds_in_every_set(table) else {}
    rows = []
    for key, fit in sec.data["fit"].items():
        fit["jackknife"] = jackknife.get(key)
        rows.append(_exponent_row(sec, key.replace("_", " "), key, fit))
    sec.add(f"N_s at the end of the runs; uncertainty: standard deviation over {samples} bootstrap resamples "
            "of the orientations (each draws orientations with replacement and takes their runs in every set, as "
            "an orientation is one collision geometry in all sets; scaling.fit_scaling); a second error by "
            "another route: the jackknife over the orientations, each left out in turn "
            "(scaling.jackknife_scaling; with at least three orientations, the same in every set). **differs** "
            f"where the paper's value is more than {SIGMAS:g} errors away by both, **at the edge** where by one.", "",
            _md_table(_EXPONENT_HEADER, rows))
    if "quality" in files:
        sec.figure(files["quality"], f"{sec.name}: collapse quality S(alpha), S(beta)")
        sec.add("The collapse-quality curves S(alpha) at beta = 0 (sizes collapsed at each A) and S(beta) at "
                "the fitted alpha (all curves into one); S about 1 means curves agree within their scatter.", "")


def _two_size_fit(sec: _Section, table: pd.DataFrame) -> None:
    """A campaign of two sizes: `campaign figures`' alpha collapses every (N_t, N_p) curve with N = N_t + N_p;
    it is not the paper's alpha (of equal sizes N, which a campaign with one equal size cannot fit), so it is
    given, and the paper's statement is not compared on it; the mass-ratio section tests the collapse."""
    fit = sec.data["fit"]["alpha"]
    fit["jackknife"] = jackknife_scaling(table, fits=alpha_only).get("alpha") if _same_seeds_in_every_set(table) else None
    jack = fit["jackknife"]["stderr"] if fit["jackknife"] else None
    sec.add("alpha fitted to collapse this campaign's (N_t, N_p) curves at each A with N = N_t + N_p in N^alpha "
            f"(N_s at the end of the runs): {_pm(fit['value'], fit['stderr'])} (bootstrap over the orientations"
            + (f"; jackknife ± {jack:.3f}" if jack else "") + f"), S = {_fmt(fit['quality'])}, 16-84 % "
            f"{_interval(fit)}. This is not the paper's alpha, which is of equal sizes; the mass-ratio section above "
            "fits it with the equal-size runs for both choices of N.", "")
    sec.statements.not_compared(_EXPONENT_WHERE["alpha"] + ", N_s", "alpha", _PAPER_VALUE["alpha"],
                                "a campaign of two sizes: its alpha is of the (N_t, N_p) curves, not the paper's of "
                                "equal sizes N (see the mass-ratio section)")


def _x_and_size_fits(sec: _Section, table: pd.DataFrame, samples: int) -> None:
    """Fig. 8 plots X (a) and N_s (b) and says the collapse "works well with beta = 0.8" of both: alpha and
    beta (at 2/3, as Fig. 8) fitted to X the same way as to N_s; and beta at each size alone (the damping
    curves of one N collapsed; alpha shifts them all alike there, so it drops out)."""
    several = table["damping_ratio"].nunique() > 1 and table["n_grains"].nunique() > 1
    if not several or "alpha" not in sec.data.get("fit", {}):
        return
    fits = {key: fit.as_dict() for key, fit in fits_at_paper_alpha(table, "final_X", samples=samples).items()}
    _without_error_if_single_orientations(fits, table)
    jackknife = (jackknife_scaling(table, "final_X", fits=fits_at_paper_alpha)
                 if _same_seeds_in_every_set(table) else {})
    rows = []
    for key, fit in fits.items():
        fit["jackknife"] = jackknife.get(key)
        rows.append(_exponent_row(sec, f"{key.replace('_', ' ')} from X", key, fit))
    sec.data["fit_X"] = fits
    sec.add("#### The same fit of X (Fig. 8a)", "",
            "Fig. 8 plots X (a) beside N_s (b), and the paper's beta = 0.8 is said of both; the paper prefers N_s "
            "for the collapse in N (Fig. 7). X fitted as N_s above (X falls where N_s rises; the measure does not "
            "care):", "", _md_table(_EXPONENT_HEADER, rows))
    per_size = {}
    for n, part in table.groupby("n_grains"):
        fit = fit_beta(part, PAPER_ALPHA, samples=samples).as_dict()
        _without_error_if_single_orientations({"beta": fit}, part)
        per_size[int(n)] = fit
    sec.data["beta_per_size"] = per_size
    ends = [per_size[min(per_size)], per_size[max(per_size)]]
    trend = ""
    if all(f["stderr"] for f in ends):
        z = (ends[0]["value"] - ends[1]["value"]) / math.hypot(ends[0]["stderr"], ends[1]["stderr"])
        trend = (f" From N = {min(per_size)} to {max(per_size)} beta changes by "
                 f"{ends[1]['value'] - ends[0]['value']:+.3f}, {abs(z):.1f} combined errors.")
    sec.add("#### beta at each size", "",
            "The damping curves of one N alone collapsed (N_s, bootstrap over the orientations as above):", "",
            _md_table(["N", "beta ± bootstrap", "16-84 %", "collapse quality S", "overlap"],
                      [[n, _pm(f["value"], f["stderr"]), _interval(f), _fmt(f["quality"]), f"{100 * f['overlap_fraction']:.0f} %"] for n, f in per_size.items()]),
            f"The paper gives one beta = {PAPER_BETA} for all its sizes.{trend}", "")


def _series_at(series: dict, key: str, t_us: float) -> float:
    """`key` (Ns, X, N1) of a run's frame series at its first frame at or after t_us from its first frame; a run
    that ended sooner (stopped early, or at its duration) keeps its last value."""
    t = (np.asarray(series["time"], dtype=float) - series["time"][0]) * _US
    k = min(int(np.searchsorted(t, t_us - 1e-6)), len(t) - 1)
    return float(series[key][k])


def _exponents_by_time(sec: _Section, table: pd.DataFrame, series: dict) -> None:
    """alpha and beta (at 2/3) of N_s read at fixed times instead of at the end: the paper reads them at the
    end of its 60 us runs, after the re-assembly of Fig. 9; a study whose runs end sooner sees other ones.
    Errors: the jackknife over the orientations (point fits only; the bootstrap would cost minutes)."""
    seeds = sorted(table["orientation_seed"].unique())
    if "beta" not in sec.data.get("fit", {}) or len(seeds) < 3 or not _same_seeds_in_every_set(table):
        return
    rows, data = [], {}
    longest_us = float(table["final_time_s"].max()) * _US
    for t_us in (*(t for t in READOUT_TIMES_US if t < longest_us), None):
        at_t = table if t_us is None else table.assign(
            final_Ns=[_series_at(series[run_id], "Ns", t_us) for run_id in table["run_id"]])
        label = "end of the run" if t_us is None else f"{t_us:g}"
        try:
            value = fits_at_paper_alpha(at_t, samples=0)
            err = jackknife_scaling(at_t, fits=fits_at_paper_alpha)
        except DustError as error:  # the curves do not overlap enough at this time
            rows.append([label, f"not determined: {error}", "", ""])
            continue
        alpha, beta = value["alpha"].value, value["beta_at_paper_alpha"].value
        alpha_err, beta_err = err["alpha"]["stderr"], err["beta_at_paper_alpha"]["stderr"]
        data[label] = {"alpha": alpha, "beta_at_paper_alpha": beta, "alpha_jackknife": alpha_err,
                       "beta_jackknife": beta_err, "mean_Ns": float(at_t["final_Ns"].mean())}
        rows.append([label, _pm(alpha, alpha_err), _pm(beta, beta_err), _fmt(data[label]["mean_Ns"])])
    sec.data["exponents_by_time"] = data
    sec.add("#### The exponents against the time N_s is read", "",
            "N_s read at a fixed time after the start of the run instead of at its end (a run that ended sooner, "
            "stopped early or at its duration, keeps its last value); alpha and beta at alpha = 2/3 fitted as above, ± the jackknife over "
            "the orientations:", "",
            _md_table(["N_s read at t [us]", "alpha", "beta at alpha = 2/3", "mean N_s"], rows),
            "The paper reads its runs at their end (60 us), after the re-assembly of Fig. 9.", "")


def _scaling_figures(sec: _Section, table: pd.DataFrame, equal: pd.DataFrame, series: dict, files: dict) -> None:
    """Figs. 6-8 (`files`, of every run) and the paper's statements on them, judged on the runs of equal sizes
    (`equal`: all of `table` for an equal-size campaign)."""
    two_sizes = has_two_sizes(table)
    table = equal
    pts = {q: curve_points(table, q) for q in ("final_Ns", "final_X")}
    # a campaign of two sizes: its fitted alpha is of the (N_t, N_p) curves, not of the equal sizes judged here
    fit = {} if two_sizes else sec.data.get("fit", {})
    alpha = fit.get("alpha", {}).get("value")

    def quality(q, a, b=0.0, strat=True):
        try:
            return collapse_quality(pts[q], a, b, strat)
        except DustError:
            return float("nan")

    s0, s23 = quality("final_Ns", 0.0), quality("final_Ns", PAPER_ALPHA)
    sec.data["collapse"] = {"S_Ns_alpha0": s0, "S_Ns_alpha_paper": s23,
                            "S_X_alpha_paper": quality("final_X", PAPER_ALPHA)}
    outcomes = set_outcomes(table)
    frag = {a: float((g["X"] < FRAGMENTING_X).mean()) for a, g in outcomes.groupby("damping_ratio")}
    sec.add("### Fig. 6: X and N_s against E/E_sep", "",
            "> Paper: \"this parameter does not allow to collapse all collision data on a single curve\"; "
            "\"with increasing velocity and decreasing grain numbers, more fragmentation occurs\"; \"by reducing "
            "the friction coefficient by a factor of 0.5, nearly all collisions [...] become fragmenting\" "
            "(X < 0.15).", "",
            *([f"The figures show every (N_t, N_p); the numbers and verdicts here are of the {len(table)} equal-size "
               "runs only (the unequal ones: the mass-ratio section).", ""] if two_sizes else []),
            f"Ours: collapse quality of N_s over the sizes at alpha = 0: S = {_fmt(s0)} (against "
            f"{_fmt(s23)} at alpha = 2/3"
            + (f" and {_fmt(fit['alpha']['quality'])} at the fitted alpha" if alpha is not None else "") + "). "
            "Sets with X < 0.15 (fragmentation regime): "
            + ", ".join(f"{100 * f:.0f} % at A = {a:g}" for a, f in frag.items()) + ".", "")
    sec.data["fragmenting_fraction"] = {str(a): f for a, f in frag.items()}
    _fig6_statements(sec, table, series, s0, s23)
    sec.figure(files["fig6"], f"{sec.name}: Fig. 6")
    sec.add("### Fig. 7: against E/(E_sep (2N)^alpha)", "",
            "> Paper: \"our data collapse on a single curve for all N [...]; the best results were achieved with "
            "alpha in the range 0.6-0.7\"; \"Data collapse works better with the fragmentation parameter N_s "
            "than with the agglomeration parameter X\".", "",
            "Ours: alpha = " + (_pm(alpha, fit["alpha"]["stderr"]) if alpha is not None else "n/a")
            + f"; at alpha = 2/3, S(N_s) = {_fmt(s23)} and S(X) = {_fmt(sec.data['collapse']['S_X_alpha_paper'])} "
            "(same measure, each over its own scatter).", "")
    s_x = sec.data["collapse"]["S_X_alpha_paper"]
    if math.isfinite(s23) and math.isfinite(s_x):
        sec.statements.claim("Sect. 3.2, Fig. 7", "data collapse works better with N_s than with X (read: a smaller "
                             "collapse quality S at alpha = 2/3)", f"S(N_s) = {_fmt(s23)}, S(X) = {_fmt(s_x)}",
                             "S(N_s) < S(X)", s23 < s_x,
                             f"Fig. 7: at alpha = 2/3 N_s collapses worse than X (S = {_fmt(s23)} against "
                             f"{_fmt(s_x)}, each over its own scatter); the paper: better with N_s.")
    sec.figure(files["fig7"], f"{sec.name}: Fig. 7")
    if "fig8" in files:
        beta = fit.get("beta")
        sec.add("### Fig. 8: against E/(E_sep (2N)^alpha (A/A_orig)^beta)", "",
                "> Paper: \"such a data collapse works well with beta = 0.8\".", "",
                "Ours: beta = " + (_pm(beta["value"], beta["stderr"]) if beta else "n/a") + " at the fitted alpha"
                + (f", {_pm(fit['beta_at_paper_alpha']['value'], fit['beta_at_paper_alpha']['stderr'])} at "
                   "alpha = 2/3" if "beta_at_paper_alpha" in fit else "") + ".", "")
        sec.figure(files["fig8"], f"{sec.name}: Fig. 8")
    else:
        sec.add("### Fig. 8", "", "Not drawn: the campaign has a single damping A.", "")


def _outcomes_at(table: pd.DataFrame, series: dict, t_us: float | None) -> pd.DataFrame:
    """set_outcomes of X and N_s read at t_us after the start (_series_at), or at the end of the runs (None)."""
    if t_us is None:
        return set_outcomes(table)
    return set_outcomes(table.assign(final_X=[_series_at(series[r], "X", t_us) for r in table["run_id"]],
                                     final_Ns=[_series_at(series[r], "Ns", t_us) for r in table["run_id"]]))


def fragmentation_steps(outcomes: pd.DataFrame, along: str, sign: int) -> dict:
    """Neighbouring sets along `along` (N, v or A) with the other two fixed: how many steps move N_s by `sign`
    (+1: N_s should grow along it, so X fall) and X the other way ("in_order" of "steps", per quantity), and
    how many move the wrong way by more than SIGMAS combined standard errors ("reversed")."""
    others = [k for k in _set_keys(outcomes) if k != along]
    out = {}
    for quantity, direction in (("Ns", sign), ("X", -sign)):
        steps = in_order = reversed_ = 0
        for _, line in outcomes.groupby(others, sort=True):
            line = line.sort_values(along)
            y, se = line[quantity].to_numpy(dtype=float), line[f"{quantity}_se"].to_numpy(dtype=float)
            change = direction * np.diff(y)
            steps += len(change)
            in_order += int((change > 0).sum())
            reversed_ += int((change < -SIGMAS * np.hypot(se[1:], se[:-1])).sum())
        out[quantity] = {"steps": steps, "in_order": in_order, "reversed": reversed_}
    return out


def fragmenting_counts(outcomes: pd.DataFrame) -> dict:
    """Per A: the sets, those whose mean X is below FRAGMENTING_X, and the count's bounds when the sets within
    SIGMAS standard errors of it are counted either way ("surely", "possibly")."""
    counts = {}
    for a, sets in outcomes.groupby("damping_ratio", sort=True):
        x, band = sets["X"].to_numpy(dtype=float), SIGMAS * sets["X_se"].to_numpy(dtype=float)
        counts[float(a)] = {"sets": len(sets), "fragmenting": int((x < FRAGMENTING_X).sum()),
                            "surely": int((x + band < FRAGMENTING_X).sum()),
                            "possibly": int((x - band < FRAGMENTING_X).sum())}
    return counts


def _fig6_statements(sec: _Section, table: pd.DataFrame, series: dict, s0: float, s23: float) -> None:
    """Fig. 6's statements as verdict lines: no collapse over N at alpha = 0, more fragmentation with v up
    and N down (and A down; not compared when a set has one orientation, so no standard error), and nearly
    all sets fragmenting at 0.5 A_orig, read at the end of the runs and at SNAPSHOT_TIMES_US."""
    where = "Sect. 3.2, Fig. 6"
    data: dict = {}
    if math.isfinite(s0) and math.isfinite(s23):
        holds = s0 > SIGMAS**2 and s0 > 2.0 * s23
        sec.statements.claim(where, "E/E_sep \"does not allow to collapse all collision data on a single curve\" "
                             f"(read: S at alpha = 0 above {SIGMAS**2:g}, the curves of N apart by more than "
                             f"{SIGMAS:g} errors, and above twice S at alpha = 2/3)",
                             f"S = {_fmt(s0)} at alpha = 0, {_fmt(s23)} at 2/3", "no collapse", holds,
                             f"Fig. 6: N_s over E/E_sep collapses over N (S = {_fmt(s0)} at alpha = 0, "
                             f"{_fmt(s23)} at 2/3); the paper: it does not.")
        data["collapse"] = {"S_alpha0": s0, "S_alpha_paper": s23, "holds": holds}
    outcomes = set_outcomes(table)
    said = (("velocity", 1, "v", "\"with increasing velocity [...] more fragmentation occurs\""),
            ("n_grains", -1, "N", "\"with [...] decreasing grain numbers, more fragmentation occurs\""),
            ("damping_ratio", -1, "A", "\"with increasing dissipation [...] fragmentation is prevented\""))
    data["steps"] = {}
    single = int(outcomes["runs"].min()) < 2
    for along, sign, name, claim in said:
        if outcomes[along].nunique() < 2:
            continue
        if single:  # a set of one orientation has no standard error: no step can be told from the scatter
            sec.statements.not_compared(where, f"{claim} (read: no step the wrong way beyond our error)",
                                        "N_s up, X down" if sign > 0 else "N_s down, X up",
                                        "a set with one orientation has no standard error to judge a step by")
            continue
        steps = fragmentation_steps(outcomes, along, sign)
        data["steps"][along] = steps
        ns, x = steps["Ns"], steps["X"]
        holds = ns["reversed"] == 0 and x["reversed"] == 0
        ours = (f"steps in {name} with the others fixed, in order: N_s {ns['in_order']} of {ns['steps']}, X "
                f"{x['in_order']} of {x['steps']}; the wrong way by more than {SIGMAS:g} errors: N_s {ns['reversed']}, "
                f"X {x['reversed']}")
        sec.statements.claim(where, f"{claim} (read: no step the wrong way beyond our error)", ours,
                             "N_s up, X down" if sign > 0 else "N_s down, X up", holds,
                             f"Fig. 6, {claim}: {ours}.")
    data["fragmenting"] = {}
    for t_us in (None, *SNAPSHOT_TIMES_US):
        counts = fragmenting_counts(_outcomes_at(table, series, t_us))
        label = "end" if t_us is None else f"{t_us:g}"
        data["fragmenting"][label] = {str(a): c for a, c in counts.items()}
        low = min(counts) if counts else None
        if low is None or not np.isclose(low, 0.5):
            if t_us is None:
                sec.statements.not_compared(where, "at 0.5 A_orig \"nearly all collisions [...] become "
                                            "fragmenting\"", "nearly all", "no set at A = 0.5 A_orig in this campaign")
            continue
        c = counts[low]
        others = ", ".join(f"{k['fragmenting']} at {a:g}" for a, k in counts.items() if a != low)
        when = "at the end of the runs" if t_us is None else f"read at {t_us:g} us"
        ours = (f"{c['fragmenting']} of {c['sets']} sets ({c['surely']}-{c['possibly']} with the sets within "
                f"{SIGMAS:g} errors of X = {FRAGMENTING_X:g} counted either way)" + (f"; {others} A_orig" if others
                                                                                   else ""))
        sec.statements.claim(where + f", {when}", "at 0.5 A_orig \"nearly all collisions [...] become fragmenting\" "
                             f"(X < {FRAGMENTING_X:g}; read: at least {100 * NEARLY_ALL:.0f} % of the sets)", ours,
                             "nearly all", c["fragmenting"] >= NEARLY_ALL * c["sets"],
                             f"Fig. 6, {when}: at 0.5 A_orig {c['fragmenting']} of {c['sets']} sets fragmenting "
                             f"(X < {FRAGMENTING_X:g}; {c['surely']}-{c['possibly']} with the sets within {SIGMAS:g} "
                             "errors of it counted either way)" + (f", at the other A: {others} A_orig" if others else "")
                             + "; the paper: nearly all.")
    sec.data["fig6_statements"] = data


def largest_fragment_share(table: pd.DataFrame, series: dict, t_us: float | None) -> np.ndarray:
    """N_1 / 2N of each run of `table`: its largest fragment's share of all grains, at the end of the run (None)
    or read at t_us (_series_at)."""
    n1 = (table["N1"].to_numpy(dtype=float) if t_us is None
          else np.array([_series_at(series[r], "N1", t_us) for r in table["run_id"]]))
    return n1 / (2.0 * table["n_grains"].to_numpy(dtype=float))


# Sect. 3.1: (N, v, A) of the collision, the paper's N_1 / 2N, its words
SECTION31 = ((3750, 10.0, 1.0, 0.48, "\"around 52 % of the grains were ejected from the merged cluster\""),
             (3750, 30.0, 1.0, 0.034, "\"At 30 m/s, only 3.4 % of the grains are retained in the largest fragment\""))


def _section31(sec: _Section, table: pd.DataFrame, series: dict) -> None:
    """Sect. 3.1's two numbers (N = 3750 at A_orig, 10 and 30 m/s): the largest fragment's share N_1 / 2N, mean
    ± standard error over the orientations, at the end of the runs and at SNAPSHOT_TIMES_US."""
    sec.add("### Sect. 3.1: the largest fragment", "",
            "> Paper (N = 3750, A = A_orig): \"Already in this simulation [10 m/s], around 52% of the grains were "
            "ejected from the merged cluster; this fraction keeps increasing with collision velocity. At 30 m/s, only "
            "3.4% of the grains are retained in the largest fragment.\"", "",
            "The paper gives no time. It says this after its snapshots of Figs. 3-5 (0, 1, 2, 3 and 10 us; Fig. 5 "
            "ends at 3 us) and concludes from them that \"the collision is terminated within approximately 3 us\"; "
            "its runs last 60 us. Ours are read at the end of each run, at 3 us (the last of Figs. 3-5's snapshots "
            "before 10 us and the paper's end of the collision) and at 2 us (the snapshot of Figs. 2-5 nearest the "
            "peak of N_s, Fig. 9), each at the first frame at or after it: N_1/2N, the largest fragment's share of all grains (52 % ejected: "
            "0.48), mean ± standard error over the orientations.", "")
    rows, data = [], {}
    for n, v, a, paper, words in SECTION31:
        chosen, exact = _paper_set(table, n_grains=n, velocity=v, damping_ratio=a)
        claim = f"N = {n}, {v:g} m/s, A_orig: {words}"
        if chosen is None:
            sec.statements.not_compared("Sect. 3.1", claim, f"N_1/2N = {paper:g}",
                                        f"no set N = {n}, v = {v:g} m/s, A = {a:g} A_orig in this campaign")
            rows.append([_set_label(n, v, a), "", "not in this campaign", "", "", f"{paper:g}"])
            continue
        runs = _select(table, **chosen)
        label = _set_label(chosen["n_grains"], chosen["velocity"], chosen["damping_ratio"]) + ("" if exact else
                                                                                               " (stands in)")
        data[f"{v:g}"] = {"set": label, "runs": len(runs), "paper": paper}
        for t_us in (None, *SNAPSHOT_TIMES_US):
            share = largest_fragment_share(runs, series, t_us)
            mean = float(share.mean())
            se = float(share.std(ddof=1) / math.sqrt(len(share))) if len(share) > 1 else float("nan")
            when = "end" if t_us is None else f"{t_us:g} us"
            data[f"{v:g}"][when] = {"mean": mean, "se": se}
            where = "Sect. 3.1, " + ("at the end of the runs" if t_us is None else f"read at {t_us:g} us")
            verdict = sec.number(where, claim, mean, se, paper, f"{paper:g}",
                                 detail=f"Sect. 3.1, {label}, {'at the end' if t_us is None else 'at ' + when}: "
                                 f"N_1/2N = {_pm(mean, se)} against the paper's {paper:g}.")
            ends = runs["final_time_s"].to_numpy(dtype=float) * _US
            rows.append([label, len(runs), "end of the run" if t_us is None else when,
                         f"{ends.min():.3g}-{ends.max():.3g}" if t_us is None else "", _pm(mean, se), f"{paper:g}",
                         verdict])
    sec.data["section31"] = data
    sec.add(_md_table(["set", "runs", "read at", "run ends [us]", "N_1/2N", "paper", "verdict"],
                      [r + [""] * (7 - len(r)) for r in rows]))


def _sets_table(sec: _Section, table: pd.DataFrame) -> None:
    out = set_outcomes(table)
    alpha = sec.data.get("fit", {}).get("alpha", {}).get("value", PAPER_ALPHA)
    two_sizes = has_two_sizes(table)
    # the N of N^alpha: 2N, for two sizes N_t + N_p (the fit's, scaling.fit_alpha's default)
    n_scaling = out["n_grains"] + (out["projectile_grains"] if two_sizes else out["n_grains"])
    s = out["E_over_Esep"] / n_scaling ** alpha
    rows = [[int(r.n_grains), *([int(r.projectile_grains)] if two_sizes else []), f"{r.velocity:g}",
             f"{r.damping_ratio:g}", int(r.runs), f"{r.E_over_Esep:.4g}", f"{si:.4g}", _pm(r.X, r.X_se),
             _pm(r.Ns, r.Ns_se)] for r, si in zip(out.itertuples(), s, strict=True)]
    sec.data["sets"] = [{k: (v.item() if hasattr(v, "item") else v) for k, v in row.items()}
                        for row in out.to_dict(orient="records")]
    sizes = ["N_t", "N_p"] if two_sizes else ["N"]
    scaled = f"E/(E_sep (N_t + N_p)^{alpha:.3f})" if two_sizes else f"E/(E_sep (2N)^{alpha:.3f})"
    sec.add(f"### X and N_s per set ({', '.join(sizes)}, v, A)", "",
            "Final values, mean ± standard error over the orientations (Figs. 6-8 plot these).", "",
            _md_table([*sizes, "v [m/s]", "A/A_orig", "runs", "E/E_sep", scaled, "X", "N_s"], rows))


def _panels(fig, table: pd.DataFrame, sets):
    """One axes per (panel, N, v, A) of `sets` in a row of `fig`, each with the set of `table` that is it or
    stands in for it (_paper_set) and whether it is that set exactly: (ax, its entry of `sets`, chosen set or
    None, exact)."""
    axes = fig.subplots(1, len(sets), squeeze=False)[0]
    for ax, entry in zip(axes, sets, strict=True):
        _, n, v, a = entry
        chosen, exact = _paper_set(table, n_grains=n, velocity=v, damping_ratio=a)
        yield ax, entry, chosen, exact


def _empty_panel(ax, text: str) -> None:
    """A panel whose set the campaign lacks: the text alone, without axes that would read as data."""
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=8)
    ax.set_axis_off()


def _fig9(sec: _Section, table: pd.DataFrame, series: dict, files: dict) -> None:
    sec.add("### Fig. 9: N_s(t)", "",
            "> Paper: for N = 1250 at 20 m/s \"N_s goes up to almost 1 at times of 1.5-2.5 us, indicating complete "
            "fragmentation. However, at later times, N_s decreases again [...]. This process is particularly "
            "pronounced for the higher value of the friction parameter\" (a: 0.5 A_orig, b: A_orig); (c) N = 3750 "
            "at 10 m/s, A_orig: at lower velocity contacts can form again.", "")
    fig = new_figure(12.6, 4.2)
    rows, missing, peaks = [], [], {}
    early = False
    for ax, (panel, n, v, a), chosen, exact in _panels(fig, table, FIG9_SETS):
        runs = _select(table, **chosen) if chosen else table.iloc[:0]
        if chosen is None or runs.empty:
            missing.append(f"({panel}) {_set_label(n, v, a)}: no runs in this campaign"
                           + ("" if sec.name == PAPER_CAMPAIGN else f", nor of N within {100 * STAND_IN_N:.0f} % "
                              "of it at that v and A: not compared"))
            sec.statements.not_compared(f"Fig. 9{panel}", f"N_s(t) of {_set_label(n, v, a)}", "",
                                        "no such set in this campaign")
            _empty_panel(ax, f"({panel}) {_set_label(n, v, a)}\nnot in this campaign")
            continue
        label = _set_label(chosen["n_grains"], chosen["velocity"], chosen["damping_ratio"])
        if not exact:
            missing.append(f"({panel}) {_set_label(n, v, a)} is not in this campaign; drawn: {label}, which stands "
                           f"in for it (N within {100 * STAND_IN_N:.0f} %)")
        each_end = []
        for rid in runs["run_id"]:
            if rid in series:
                ax.plot(np.asarray(series[rid]["time"]) * _US, series[rid]["Ns"], color="0.72", lw=0.7)
                each_end.append((float(series[rid]["time"][-1]) * _US, float(series[rid]["Ns"][-1]), "0.55"))
        t, y = _set_mean_series(runs, series, "Ns", np.ones(len(runs)))
        early |= mark_early_ends(ax, each_end, float(t[-1]) * _US)
        k = int(np.nanargmax(y))
        each = [(float(np.asarray(series[r]["time"])[int(np.nanargmax(np.asarray(series[r]["Ns"], dtype=float)))]),
                 float(np.nanmax(np.asarray(series[r]["Ns"], dtype=float)))) for r in runs["run_id"] if r in series]
        peak = {"set": label, "exact": exact, "runs": len(runs), "t_max_us": float(t[k] * _US),
                "Ns_max": float(y[k]), "Ns_end": float(y[-1]), "t_end_us": float(t[-1] * _US),
                "each_t_max_us": float(np.mean([e[0] for e in each]) * _US),
                "each_Ns_max": float(np.mean([e[1] for e in each])),
                "frame_interval_us": float(np.median(np.diff(t)) * _US) if len(t) > 1 else float("nan")}
        peaks[panel] = peak
        ax.plot(t * _US, y, "k-", lw=1.6, label="mean over the orientations")
        ax.plot(t[k] * _US, y[k], "rv", label=f"its maximum, {y[k]:.3f} at {t[k] * _US:.2g} µs")
        ax.plot([], [], color="0.72", lw=0.7, label="each orientation")
        ax.set_title(f"({panel}) {label}" + ("" if exact else " (stands in)"), fontsize=8, loc="left")
        ax.set_xlabel("t [µs]")
        ax.set_ylabel("$N_s$")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.25)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, frameon=False)
        rows.append([panel, label + ("" if exact else " (stands in)"), len(runs), f"{peak['Ns_max']:.3f}",
                     f"{peak['t_max_us']:.2f}", f"{peak['each_Ns_max']:.3f} at {peak['each_t_max_us']:.2f}",
                     f"{peak['Ns_end']:.3f} at {peak['t_end_us']:.3g}", f"{peak['frame_interval_us']:.2g}"])
    fig.suptitle(f"{sec.name}: Fig. 9, $N_s(t)$; grey: each orientation, black: their mean"
                 + ("\ndot: a grey line ends where the early stop ended that run, once its fragments and kinetic "
                    "energy had settled; the mean holds its last value" if early else ""), fontsize=10)
    drawn = [ax for ax in fig.axes if ax.lines]
    for ax in drawn:  # one time axis for the panels, which compare
        ax.set_xlim(0, max(a.get_xlim()[1] for a in drawn))
    sec.data["fig9"] = peaks
    sec.figure(save_figure(fig, sec.fig_dir / "fig9_paper_sets.png"), f"{sec.name}: Fig. 9")
    if rows:
        sec.add(_md_table(["panel", "set", "runs", "max of mean N_s", "at t [us]", "mean of each run's max, at t [us]",
                           "N_s at the end, t [us]", "frame interval [us]"], rows))
    for m in missing:
        sec.add(f"- {m}")
    if missing:
        sec.add("")
    for panel in ("a", "b"):
        p = peaks.get(panel)
        if p:
            sec.statements.claim(f"Fig. 9{panel}" + ("" if p["exact"] else " (stands in)"), f"{p['set']}: N_s \"goes up to almost 1 at times of 1.5-2.5 us\" "
                                 "(read: a peak of the mean of at least 0.9, within a frame of 1.5-2.5 us)",
                                 f"{p['Ns_max']:.3f} at {p['t_max_us']:.2f} us", "almost 1 at 1.5-2.5 us",
                                 p["Ns_max"] >= 0.9 and 1.5 - p["frame_interval_us"] <= p["t_max_us"]
                                 <= 2.5 + p["frame_interval_us"],
                                 f"Fig. 9{panel}: our N_s peaks at {p['Ns_max']:.3f} at {p['t_max_us']:.2f} us; "
                                 "the paper: almost 1 at 1.5-2.5 us.")
    fall = {panel: p["Ns_max"] - p["Ns_end"] for panel, p in peaks.items()}
    if "a" in fall and "b" in fall:
        sec.add(f"Fall of N_s after its peak: {fall['a']:.3f} in (a), {fall['b']:.3f} in (b) (the paper: larger in b)"
                + (f", {fall['c']:.3f} in (c)" if "c" in fall else "") + ".", "")
        sec.statements.claim("Fig. 9a-b", "N_s decreases again after its peak, \"particularly pronounced for the "
                             "higher value of the friction parameter\" (read: a larger fall from the peak to the "
                             "end in b)", f"fall {fall['a']:.3f} (a), {fall['b']:.3f} (b)", "larger in b",
                             fall["b"] > fall["a"],
                             f"Fig. 9: N_s falls after its peak by {fall['b']:.3f} at A_orig and {fall['a']:.3f} at "
                             "0.5 A_orig; the paper has the larger fall at A_orig.")
    if "b" in fall and "c" in fall:
        sec.statements.claim("Fig. 9c", "\"at lower collision velocities, contacts can form again\" (read: N_s "
                             "falls more after its peak in c, 10 m/s, than in b, 20 m/s, both A_orig)",
                             f"fall {fall['c']:.3f} (c), {fall['b']:.3f} (b)", "larger in c", fall["c"] > fall["b"],
                             f"Fig. 9c: N_s falls after its peak by {fall['c']:.3f} at 10 m/s and {fall['b']:.3f} at "
                             "20 m/s; the paper: contacts form again at lower velocity.")
    if "fig9" in files:
        sec.add(f"Every set: [{files['fig9'].name}]({os.path.relpath(files['fig9'], sec.md_root)}).", "")
        sec.figures.append(files["fig9"])


def _ratio(numerator: float, denominator: float, decimals: int) -> str:
    """numerator / denominator to `decimals` decimals; n/a where the denominator is 0 (a channel switched off)."""
    return f"{numerator / denominator:.{decimals}f}" if denominator else "n/a"


def _fig10(sec: _Section, table: pd.DataFrame, by_id: dict) -> None:
    sec.add("### Fig. 10: power per channel", "",
            "> Paper (N = 1250, 20 m/s): \"energy dissipation by forces (P_f) is dominant over energy dissipation by "
            "torques (P_t). [...] normal-force dissipation (P_fn) and sliding-force dissipation (P_fs) is of similar "
            "order of magnitude\"; the sliding torque P_ts is positive; \"the time scale for energy dissipation is "
            "around 2 us\".", "")
    fig = new_figure(11.0, 4.4)
    rows, found = [], {}
    for ax, (panel, n, v, a), chosen, exact in _panels(fig, table, FIG10_SETS):
        runs = _select(table, **chosen) if chosen else table.iloc[:0]
        if chosen is None or runs.empty:
            sec.add(f"- ({panel}) {_set_label(n, v, a)}: not in this campaign"
                    + ("" if sec.name == PAPER_CAMPAIGN else f", nor a set of N within {100 * STAND_IN_N:.0f} % of it at "
                       "that v and A: not compared"))
            _empty_panel(ax, f"({panel}) {_set_label(n, v, a)}\nnot in this campaign")
            sec.statements.not_compared(f"Fig. 10{panel}", f"the power per channel of {_set_label(n, v, a)}", "",
                                        "no such set in this campaign")
            continue
        label = _set_label(chosen["n_grains"], chosen["velocity"], chosen["damping_ratio"])
        recs = [by_id[r] for r in runs["run_id"]]
        t, power = _mean_power(recs, 6e-6)
        for c in CHANNELS:
            ax.plot(t * _US, power[c] * _UW, lw=1.4, color=CHANNEL_COLORS[c],
                    label=f"$P_{{\\mathrm{{{BY_KEY[c].subscript}}}}}$ {BY_KEY[c].label}")
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_title(f"({panel}) {label}" + ("" if exact else " (stands in)"), fontsize=8, loc="left")
        ax.set_xlabel("t [µs]")
        ax.set_ylabel("power [µW] (< 0: dissipated)")
        ax.grid(alpha=0.25)
        t_diss = [d for d in (_dissipation_time(r) for r in recs) if d is not None]
        info = {"set": label, "exact": exact, "runs": len(runs), "dissipation_time_us": float(np.mean(t_diss) * _US)}
        for c in CHANNELS:
            k = int(np.argmax(np.abs(power[c])))
            info[f"peak_{c}_uW"] = float(power[c][k] * _UW)
            info[f"peak_{c}_t_us"] = float(t[k] * _US)
            info[f"W_{c}_2us_pJ"] = float(runs[f"W_{c}_J"].mean() * _PJ)
        found[panel] = info
        for c in CHANNELS:
            rows.append([panel if c == "f_n" else "", label if c == "f_n" else "", c,
                         f"{info[f'peak_{c}_uW']:.4g}", f"{info[f'peak_{c}_t_us']:.3f}", f"{info[f'W_{c}_2us_pJ']:.4g}"])
    if found:
        outside_legend(fig, fig.axes[0].get_legend_handles_labels()[0] or fig.axes[-1].get_legend_handles_labels()[0],
                       where="bottom", ncol=len(CHANNELS))
    fig.suptitle(f"{sec.name}: Fig. 10, power per channel, Gaussian {POWER_SMOOTHING_S * 1e9:g} ns, mean over "
                 "orientations", fontsize=10)
    sec.data["fig10"] = found
    sec.figure(save_figure(fig, sec.fig_dir / "fig10_power.png"), f"{sec.name}: Fig. 10")
    if rows:
        sec.add(_md_table(["panel", "set", "channel", "peak power [uW]", "at t [us]", "work by 2 us [pJ]"], rows))
        for panel, info in found.items():
            forces = abs(info["W_f_n_2us_pJ"]) + abs(info["W_f_s_2us_pJ"])
            torques = sum(abs(info[f"W_{c}_2us_pJ"]) for c in ("t_r", "t_s", "t_t"))
            sec.add(f"- ({panel}) forces/torques by 2 us: {_ratio(forces, torques, 1)}; f_n/f_s = "
                    f"{_ratio(info['W_f_n_2us_pJ'], info['W_f_s_2us_pJ'], 2)}; t_s work {info['W_t_s_2us_pJ']:+.3g} pJ "
                    f"(paper: positive); {100 * DISSIPATION_FRACTION:.0f} % of the dissipation done at "
                    f"{info['dissipation_time_us']:.2f} us (mean over runs).")
            _fig10_statements(sec, panel, info, forces, torques)
        sec.add("")


def _fig10_statements(sec: _Section, panel: str, info: dict, forces: float, torques: float) -> None:
    """Fig. 10's four statements on one panel as verdict lines, each with the reading of its words."""
    where = f"Fig. 10{panel}" + ("" if info["exact"] else f" ({info['set']} stands in)")
    ratio = info["W_f_n_2us_pJ"] / info["W_f_s_2us_pJ"] if info["W_f_s_2us_pJ"] else math.nan
    t_diss = info["dissipation_time_us"]
    sec.statements.claim(where, "dissipation by forces \"is dominant over\" that by torques (read: more than twice "
                         "their work by 2 us)", f"forces/torques {_ratio(forces, torques, 1)}", "dominant",
                         torques == 0 or forces > 2.0 * torques,
                         f"Fig. 10{panel}: forces do {_ratio(forces, torques, 1)} times the torques' work by 2 us; "
                         "the paper: forces dominate.")
    sec.statements.claim(where, "P_fn and P_fs \"of similar order of magnitude\" (read: work by 2 us within a "
                         "factor 2 of each other)", f"f_n/f_s {ratio:.2f}", "similar", 0.5 <= ratio <= 2.0,
                         f"Fig. 10{panel}: f_n/f_s = {ratio:.2f} by 2 us; the paper: of similar order.")
    sec.statements.claim(where, "the sliding torque's power P_ts is positive (read: its work by 2 us)",
                         f"{info['W_t_s_2us_pJ']:+.3g} pJ", "positive", info["W_t_s_2us_pJ"] > 0,
                         f"Fig. 10{panel}: the sliding torque does net negative work ({info['W_t_s_2us_pJ']:.3g} pJ); "
                         "the paper has it positive.")
    sec.statements.claim(where, "\"the time scale for energy dissipation is around 2 us\" (read: "
                         f"{100 * DISSIPATION_FRACTION:.0f} % of the dissipation done within 1-3 us)",
                         f"{t_diss:.2f} us", "around 2 us", 1.0 <= t_diss <= 3.0,
                         f"Fig. 10{panel}: {100 * DISSIPATION_FRACTION:.0f} % of the dissipation done at {t_diss:.2f} "
                         "us; the paper: around 2 us.")


def _table1_verdict(sec: _Section, a: float, name: str, ours: float, ours_se: float, runs: int, paper: float,
                    scale: float, unit: str, where: str) -> tuple[float, str]:
    """(z, verdict) of one Table 1 cell, recorded as a verdict line: z is (ours - paper) over the standard error of
    that difference, ours and the paper's mean of PAPER_RUNS runs together, each taken to scatter as ours do;
    E_fin within the paper's stated 1 % of E is at most detectable. `scale`: E in the cell's unit."""
    diff_se = ours_se * math.sqrt(1.0 + runs / PAPER_RUNS)  # ours: sd / sqrt(n); the paper's: sd / sqrt(10)
    z = (ours - paper) / diff_se if np.isfinite(diff_se) and diff_se > 0 else math.nan
    accuracy = 0.01 * scale if name == "E_fin" else None  # Sect. 3.3: "within better than 1%"
    verdict = number_verdict(ours, diff_se if math.isfinite(z) else None, paper, accuracy)
    digits = 2 if unit == " pJ" else 4
    detail = (f"Table 1, A = {a:g} A_orig, {name}: ours {_pm(ours, ours_se, digits)}{unit}, the paper's "
              f"{paper:.{digits}f}{unit} (ratio {ours / paper:.3f}, z = {z:.1f}).")
    if name == "E_fin":  # E_fin should equal E
        detail += (f" E_fin should equal E = {scale:.{digits}f}{unit}; the paper's is off by {100 * (paper / scale - 1):+.2f} %"
                   f" (its integration error, 'better than 1%'), ours by {100 * (ours / scale - 1):+.2f} %.")
    sec.statements.add(where, f"A = {a:g} A_orig: {name}", f"{_pm(ours, ours_se, digits)}{unit}",
                       f"{paper:.{digits}f}{unit}", verdict, detail)
    return z, verdict


def _table1(sec: _Section, table: pd.DataFrame) -> None:
    sec.add("### Table 1: energy balance at 2 us (N = 1250, v = 20 m/s)", "")
    balance = energy_balance_table(table)
    versus = _table1_versus(balance)
    cells = []
    z_rule = ("z: (ours - paper) over the standard error of that difference, ours and the paper's together (the "
              f"paper's values are means of its {PAPER_RUNS} orientations, Sect. 2.3, each taken to scatter as ours "
              f"do); the verdict by the rule of the statements below (|z| > {SIGMAS:g}: beyond our error; within "
              f"{100 * MATERIAL_FRACTION:.0f} % of the paper's, or E_fin within its stated 1 % of E: detectable only).")
    if not versus.empty:
        sec.add(f"Ours: mean ± standard error over the orientations; ratio ours/paper; {z_rule}", "")
        rows = []
        for r in versus.itertuples():
            name = r.quantity.replace("_pJ", "").replace("W_", "")
            if name == "collision_energy":  # an input (Eq. 13), the same in every run
                rows.append([f"{r.damping_ratio:g}", name, r.runs, f"{r.ours_pJ:.2f}", f"{r.paper_pJ:.2f}",
                             f"{r.ours_over_paper:.3f}", "n/a", "input (Eq. 13)"])
                cells.append({"damping_ratio": r.damping_ratio, "quantity": r.quantity, "runs": r.runs,
                              "ours_pJ": r.ours_pJ, "ours_se_pJ": r.ours_se_pJ, "paper_pJ": r.paper_pJ, "z": math.nan,
                              "differs": False, "verdict": "input", **{c: getattr(r, c) for c in READING_COLUMNS}})
                continue
            e = PAPER_TABLE1[r.damping_ratio]["collision_energy_pJ"]
            z, verdict = _table1_verdict(sec, r.damping_ratio, name, r.ours_pJ, r.ours_se_pJ, r.runs, r.paper_pJ, e,
                                         " pJ", "Sect. 3.4, Table 1")
            rows.append([f"{r.damping_ratio:g}", name, r.runs, _pm(r.ours_pJ, r.ours_se_pJ, 2), f"{r.paper_pJ:.2f}",
                         f"{r.ours_over_paper:.3f}", _fmt(z, 2), verdict])
            cells.append({"damping_ratio": r.damping_ratio, "quantity": r.quantity, "runs": r.runs,
                          "ours_pJ": r.ours_pJ, "ours_se_pJ": r.ours_se_pJ, "paper_pJ": r.paper_pJ, "z": z,
                          "differs": bool(abs(z) > SIGMAS), "verdict": verdict,
                          **{c: getattr(r, c) for c in READING_COLUMNS}})
        sec.add(_md_table(["A/A_orig", "quantity", "runs", "ours [pJ]", "paper [pJ]", "ours/paper", "z", "verdict"],
                          rows))
        missing = [a for a in PAPER_TABLE1 if not np.isclose(versus["damping_ratio"], a).any()]
        for a in missing:
            sec.add(f"- A = {a:g} A_orig: no N = 1250, 20 m/s runs in this campaign.", "")
            sec.statements.not_compared("Sect. 3.4, Table 1", f"A = {a:g} A_orig: the energy balance at 2 us", "",
                                        "no set N = 1250, v = 20 m/s at this A")
    else:
        chosen, _ = _paper_set(table, n_grains=PAPER_TABLE1_SET["n_grains"], velocity=PAPER_TABLE1_SET["velocity"])
        if chosen is None:
            sec.add("Not compared: this campaign has no set at v = 20 m/s with N within "
                    f"{100 * STAND_IN_N:.0f} % of 1250 (the paper's Table 1 is of N = 1250, 20 m/s; a set further "
                    "off dissipates in other proportions).", "")
            sec.statements.not_compared("Sect. 3.4, Table 1", "the energy balance at 2 us of N = 1250, 20 m/s", "",
                                        f"no set at 20 m/s with N within {100 * STAND_IN_N:.0f} % of 1250")
            sec.data["table1"] = cells
            return
        sec.add(f"The set N = 1250, v = 20 m/s is not in this campaign. It is stood in for by N = "
                f"{int(chosen['n_grains'])}, v = {chosen['velocity']:g} m/s (N within {100 * STAND_IN_N:.0f} %), "
                "compared as fractions of the collision energy E (each quantity / E, ours against the paper's), mean "
                f"± standard error; {z_rule}", "")
        rows = []
        for a, paper in PAPER_TABLE1.items():
            runs = _select(table, n_grains=chosen["n_grains"], velocity=chosen["velocity"], damping_ratio=a)
            if runs.empty:
                sec.add(f"- A = {a:g} A_orig: no runs of the set that stands in.")
                sec.statements.not_compared("Sect. 3.4, Table 1", f"A = {a:g} A_orig: the energy balance at 2 us",
                                            "", f"no set N = {int(chosen['n_grains'])}, 20 m/s at this A")
                continue
            for quantity, value in paper.items():
                if quantity == "collision_energy_pJ":
                    continue
                col = quantity.replace("_pJ", "_J")
                frac = runs[col].to_numpy(dtype=float) / runs["collision_energy_J"].to_numpy(dtype=float)
                se = float(frac.std(ddof=1) / np.sqrt(len(frac))) if len(frac) > 1 else float("nan")
                ref = value / paper["collision_energy_pJ"]
                name = quantity.replace("_pJ", "").replace("W_", "")
                _, verdict = _table1_verdict(sec, a, name, float(frac.mean()), se, len(frac), ref, 1.0, " E",
                                             f"Sect. 3.4, Table 1 (N = {int(chosen['n_grains'])} stands in)")
                rows.append([f"{a:g}", name, len(runs), _pm(float(frac.mean()), se, 4), f"{ref:.4f}",
                             f"{frac.mean() / ref:.3f}", verdict])
                cells.append({"damping_ratio": a, "quantity": quantity, "runs": len(runs),
                              "ours_fraction_of_E": float(frac.mean()), "ours_se": se, "paper_fraction_of_E": ref,
                              "verdict": verdict})
        sec.add(_md_table(["A/A_orig", "quantity", "runs", "ours / E", "paper / E", "ratio", "verdict"], rows))
    sec.data["table1"] = cells
    sec.add("Every set's balance: " + f"`{os.path.relpath(sec.fig_dir / 'table1_energy_balance.md', sec.md_root)}`.", "")


def _fig11(sec: _Section, table: pd.DataFrame, records: list[dict]) -> None:
    sec.add("### Fig. 11: E_kin(t)/E", "",
            "> Paper: (a) N = 2500, 0.75 A_orig: \"for higher collision velocities, energy will initially be "
            "dissipated faster [...] but collisions at lower velocities dissipate energy for a longer time and [...] "
            "at the end of the simulation have dissipated a higher fraction\"; (b) 20 m/s, A_orig: \"large-cluster "
            "collisions lead to longer-lasting energy dissipation\"; (c) N = 2500, 20 m/s: \"only negligibly "
            "affected by the dissipation constant A [...] affects the collision time scale only negligibly. However, "
            "energy dissipation proceeds for longer time scales for large values of A\".", "")
    thermo = _kinetic_series(records)
    fig = new_figure(12.6, 4.4)
    axes = fig.subplots(1, 3, squeeze=False, sharey=True)[0]
    rows, found = [], {}
    t_max, ends, early = 0.0, {}, False
    for ax, (panel, vary, fixed) in zip(axes, FIG11_PANELS, strict=True):
        chosen, exact = _paper_set(table, **fixed)
        sub = _select(table, **chosen) if chosen else table.iloc[:0]
        if sub.empty:
            text = ", ".join(f"{_NAMES[k]} = {v:g}{_UNITS[k]}" for k, v in fixed.items())
            sec.add(f"- ({panel}) {text}: not in this campaign"
                    + ("" if sec.name == PAPER_CAMPAIGN or "n_grains" not in fixed else
                       f", nor N within {100 * STAND_IN_N:.0f} % of it: not compared"))
            sec.statements.not_compared(f"Fig. 11{panel}", f"E_kin(t)/E at {text}", "", "no such set in this campaign")
            _empty_panel(ax, f"({panel}) {text}\nnot in this campaign")
            continue
        title = ", ".join(f"{_NAMES[k]} = {v:g}{_UNITS[k]}" for k, v in chosen.items())
        values = sorted(sub[vary].unique())
        colors = ordered_colors(len(values))
        found[panel] = {"fixed": chosen, "exact": exact, "lines": []}
        ends[panel] = (ax, [])
        for i, value in enumerate(values):
            runs = _select(sub, **{vary: value})
            runs = runs[runs["run_id"].isin(thermo)]
            if runs.empty:
                continue
            t, y = _set_mean_series(runs, thermo, "E_kin", runs["collision_energy_J"].to_numpy())
            ax.plot(t * _US, y, color=colors[i], lw=1.5, label=f"{_NAMES[vary]} = {value:g}{_UNITS[vary]}")
            ends[panel][1].append((float(t[-1] * _US), float(y[-1]), colors[i]))
            t_max = max(t_max, float(t[-1] * _US))
            at2 = float(np.interp(2e-6, t, y))
            half = float(t[int(np.argmax(y <= 0.5 * y[0]))]) if (y <= 0.5 * y[0]).any() else float("nan")
            line = {vary: float(value), "runs": len(runs), "Ekin_over_E_2us": at2, "Ekin_over_E_end": float(y[-1]),
                    "t_end_us": float(t[-1] * _US), "t_half_us": half * _US}
            found[panel]["lines"].append(line)
            rows.append([panel, title + ("" if exact else " (stands in)"), f"{_NAMES[vary]} = {value:g}", len(runs),
                         f"{half * _US:.3f}" if math.isfinite(half) else "not within the run", f"{at2:.4f}",
                         f"{line['Ekin_over_E_end']:.4f} at {line['t_end_us']:.3g}"])
        ax.set_yscale("log")
        ax.set_title(f"({panel}) {title}" + ("" if exact else " (stands in)"), fontsize=8, loc="left")
        ax.set_xlabel("t [µs]")
        ax.grid(alpha=0.25)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=min(len(values), 3),
                  frameon=False)
    for ax, lines in ends.values():  # one time axis for all panels: the longest line's end
        ax.set_xlim(0, t_max)
        early |= mark_early_ends(ax, lines, t_max)
    if ends:  # the shared E_kin/E scale, named and labelled on the first panel drawn
        first = next(iter(ends.values()))[0]
        first.set_ylabel("$E_{kin}/E$")
        first.yaxis.set_tick_params(labelleft=True)
        log_ticks(first.yaxis)
    fig.suptitle(f"{sec.name}: Fig. 11, $E_{{kin}}(t)/E$ of every grain (the departed at their state when deleted), "
                 "mean over orientations" + (f"\n{EARLY_STOP_NOTE}" if early else ""), fontsize=10)
    sec.data["fig11"] = found
    sec.figure(save_figure(fig, sec.fig_dir / "fig11_paper_panels.png"), f"{sec.name}: Fig. 11")
    if rows:
        sec.add(_md_table(["panel", "fixed", "line", "runs", "E_kin = E/2 at t [us]", "E_kin/E at 2 us",
                           "E_kin/E at the end, t [us]"], rows))
    # the paper's statements as orderings of the lines' ends (kinetic energy left = less dissipated), and
    # (c)'s time scale: the time at which E_kin falls to E/2 within FIG11_TIME_SCALE of each other across A
    said = {"a": (1, "lower v dissipate a higher fraction"), "b": (-1, "larger N dissipate for longer"),
            "c": (-1, "dissipation proceeds for longer at larger A")}
    verdicts = []

    def check(panel: str, measured: str, ours: str, claim: str, holds: bool) -> None:
        text = f"({panel}) {measured} {ours}; the paper: {claim}"
        verdicts.append(f"{text}: {'holds' if holds else '**does not hold**'}")
        stand_in = "" if found[panel]["exact"] else " (" + ", ".join(
            f"{_NAMES[k]} = {v:g}" for k, v in found[panel]["fixed"].items()) + " stands in)"
        sec.statements.claim(f"Fig. 11{panel}{stand_in}", measured, ours, claim, holds, f"Fig. 11{text}.")

    for panel, (sign, claim) in said.items():
        lines = found.get(panel, {}).get("lines", [])
        if len(lines) < 2:
            continue
        ends = [line["Ekin_over_E_end"] for line in lines]
        vary = [k for k in lines[0] if k in _NAMES][0]
        check(panel, f"E_kin/E at the end for increasing {_NAMES[vary]}", ", ".join(f"{e:.3g}" for e in ends), claim,
              all(sign * (y - x) >= 0 for x, y in zip(ends, ends[1:], strict=False)))
    lines = found.get("c", {}).get("lines", [])
    halves = [line["t_half_us"] for line in lines if math.isfinite(line["t_half_us"])]
    if len(halves) > 1:
        check("c", "E_kin falls to E/2 for increasing A at", f"{', '.join(f'{h:.3g}' for h in halves)} us",
              f"the collision time scale only negligibly affected (read: within {100 * FIG11_TIME_SCALE:.0f} %)",
              max(halves) <= (1.0 + FIG11_TIME_SCALE) * min(halves))
    if verdicts:
        sec.add("The paper's statements, checked on these lines:", "", *(f"- {v}" for v in verdicts), "")


def _passage(sec: _Section, table: pd.DataFrame, by_id: dict) -> None:
    """Passage times per (N, v) (two sizes: (N_t, N_p, v), t_pass of the smaller aggregate, model.pair); the
    paper's statements on the equal sizes only."""
    rows, out = [], []
    two_sizes = has_two_sizes(table)
    for (n, n_p, v), runs in table.groupby(["n_grains", "projectile_grains", "velocity"], sort=True):
        material = Material(**by_id[runs["run_id"].iloc[0]]["spec"]["material"])
        t_pass = pair_passage_time(material, int(n), int(n_p), float(v), float(runs["filling_factor"].iloc[0]))
        t_diss = [d for d in (_dissipation_time(by_id[r]) for r in runs["run_id"]) if d is not None]
        mean = float(np.mean(t_diss)) if t_diss else float("nan")
        paper = PAPER_PASSAGE_20.get(int(n)) if np.isclose(v, 20.0) and n == n_p else None
        out.append({"n_grains": int(n), **({"projectile_grains": int(n_p)} if two_sizes else {}), "velocity": float(v),
                    "t_pass_us": t_pass * _US, "t_diss_us": mean * _US, "ratio": mean / t_pass,
                    "paper_t_pass_us": paper * _US if paper else None})
        rows.append([int(n), *([int(n_p)] if two_sizes else []), f"{v:g}", f"{t_pass * _US:.3f}",
                     f"{paper * _US:.2f}" if paper else "", len(t_diss), f"{mean * _US:.3f}", f"{mean / t_pass:.2f}"])
    sec.data["passage"] = out
    sec.add("### Passage times (Eq. 19)", "",
            "> Paper: \"t_pass = 0.63 (0.79, 0.9) us for cluster sizes of N = 1250 (2500, 3750) grains\" at 20 m/s; "
            "\"the collisions are indeed over after around (2-3) t_pass\"; the time scale of dissipation is \"around "
            "three times the cluster passage time\".", "",
            "Ours: t_pass = R/v with R = r (N/phi)^(1/3)"
            + (" of the smaller aggregate (model.pair.passage_time)" if two_sizes else "")
            + f"; t_diss: the time at which the dissipated energy reaches "
            f"{100 * DISSIPATION_FRACTION:.0f} % of its value at the end of the run (thermo), mean over all runs "
            + ("of (N_t, N_p, v); the paper's statements on the equal sizes only." if two_sizes else "of (N, v)."), "",
            _md_table([*(["N_t", "N_p"] if two_sizes else ["N"]), "v [m/s]", "t_pass [us]", "paper t_pass [us]", "runs", "t_diss [us]", "t_diss / t_pass"],
                      rows))
    for row in out:
        if row["paper_t_pass_us"]:
            given = f"{row['paper_t_pass_us']:g}"
            rounding = 0.5 * 10.0 ** -len(given.partition(".")[2])  # half the paper's last digit
            sec.number("Sect. 3.4, Eq. 19", f"t_pass at N = {row['n_grains']}, 20 m/s", row["t_pass_us"], None,
                       row["paper_t_pass_us"], f"{given} us", " us", rounding=rounding,
                       detail=f"t_pass at N = {row['n_grains']}: ours {row['t_pass_us']:.3f} us, the paper's {given} us.")
    at20 = [row for row in out if np.isclose(row["velocity"], 20.0) and math.isfinite(row["ratio"])
            and row.get("projectile_grains", row["n_grains"]) == row["n_grains"]]
    if at20:
        ratios = [row["ratio"] for row in at20]
        sec.statements.claim("Sect. 3.4", "at 20 m/s \"the collisions are indeed over after around (2-3) t_pass\" "
                             f"(read: {100 * DISSIPATION_FRACTION:.0f} % of the dissipation done within 2-3 t_pass)",
                             ", ".join(f"{r:.2f}" for r in ratios) + " t_pass (N = "
                             + ", ".join(str(row["n_grains"]) for row in at20) + ")", "2-3 t_pass",
                             all(2.0 <= r <= 3.0 for r in ratios),
                             "Sect. 3.4: t_diss / t_pass = " + ", ".join(f"{r:.2f}" for r in ratios)
                             + " at 20 m/s; the paper: 2-3.")


def campaign_section(records_dir: Path, name: str, fig_root: Path, md_root: Path, samples: int = 200,
                     files: dict | None = None) -> dict:
    """One campaign's report section from its records: {"name", "markdown", "data", "differences",
    "figures"}, its PNGs (and the tables of figures.campaign_figures) in fig_root/<name>/. `files`: what
    figures.campaign_figures returned for these records, when it has been called already (else it is);
    "problems": one line for each part of it left out (a damaged frame excerpt; the whole campaign when
    its records are of more than one sweep)."""
    started = time.perf_counter()
    records, damaged = campaign_records(Path(records_dir), name)
    sec = _Section(name, Path(fig_root) / name, Path(md_root))
    sec.add(f"## Campaign `{name}`", "")
    if not records:
        return _unreported(sec, "No readable run records.")
    mixed = mixed_settings([r["spec"] for r in records])
    if mixed:
        return _unreported(sec, f"Not reported: its run records are of more than one sweep ({mixed}), whose "
                                "runs do not average; export each sweep under a name of its own.",
                           f"campaign {name}: not reported, its run records are of more than one sweep ({mixed})")
    records, unmeasured = _with_outcome(records)
    records, held_back = _balanced_part(records)
    table = records_table(records)
    by_id = {r["run_id"]: r for r in records}
    series = records_series(records)
    _design(sec, table, damaged, held_back)
    _reading(sec, records, table)
    damaged_excerpts: list[str] = []
    if files is None:
        excerpt, damaged_excerpts = campaign_excerpt(records_dir, name)
        files = campaign_figures(table, sec.fig_dir, name, samples=samples, series=series,
                                 run_dirs=dict([excerpt]) if excerpt else None)
    if has_two_sizes(table):
        mass_ratio_section(sec, table, [r["spec"] for r in records], files, Path(records_dir), samples, PAPER_CAMPAIGN)
    # the paper's statements are of equal sizes: a campaign of two sizes is judged on its equal-size runs
    equal = _equal_sizes(table)
    _fit_section(sec, table, files, samples)
    _x_and_size_fits(sec, table, samples)
    _exponents_by_time(sec, table, series)
    if equal.empty:
        sec.add("### Figs. 6-11, Table 1, Sect. 3.1", "", "Not compared: this campaign has no run of equal sizes, the "
                "paper's collisions.", "")
        sec.statements.not_compared("Figs. 6-11, Table 1, Sect. 3.1", "the statements about two equal aggregates", "",
                                    "no run of equal sizes in this campaign")
    else:
        _scaling_figures(sec, table, equal, series, files)
    _sets_table(sec, table)
    if not equal.empty:
        _fig9(sec, equal, series, files)
        _fig10(sec, equal, by_id)
        _table1(sec, equal)
        _fig11(sec, equal, records)
    if "fig11" in files:
        sec.add(f"Every set: [{files['fig11'].name}]({os.path.relpath(files['fig11'], sec.md_root)}).", "")
        sec.figures.append(files["fig11"])
    _passage(sec, table, by_id)
    _figs2_5(sec, files, damaged_excerpts)
    if not equal.empty:
        _section31(sec, equal, series)
    _inputs(sec, table, by_id)
    _verdicts(sec)
    sec.data["seconds"] = time.perf_counter() - started
    return {"name": name, "markdown": "\n".join(sec.lines), "data": sec.data, "differences": sec.data["differences"],
            "detectable": sec.data["detectable"],
            "figures": [str(p) for p in sec.figures],
            "problems": [f"{problem}; Figs. 2-5 of campaign {name} left out" for problem in damaged_excerpts]
            + [f"campaign {name}: {problem}" for problem in unmeasured]}


def _verdicts(sec: _Section) -> None:
    """The campaign's verdict lines, one per statement of the paper, and its differences from the paper in two
    lists: those that matter, and those only detectable; then what it could not compare."""
    st = sec.statements
    material = [st.line_of(s) for s in st.material()] + sec.differences
    detectable = [st.line_of(s) for s in st.detectable()]
    uncompared = st.uncompared()
    compared = len(st.lines) - len(uncompared)
    sec.add("### The paper's statements, one verdict line each", "", RULE, "", st.markdown())
    sec.add(f"### Where `{sec.name}` differs from the paper", "",
            f"{compared} of the paper's statements compared, {len(uncompared)} not.", "",
            "#### Material differences", "")
    sec.add(*(f"- {d}" for d in material) if material else (
        "- none among the statements compared" + (" (see below for those not compared)" if uncompared else ""),))
    sec.add("", f"#### Only detectable: beyond {SIGMAS:g} standard errors, but within "
            f"{100 * MATERIAL_FRACTION:.0f} % of the paper's value or within its stated accuracy", "")
    sec.add(*(f"- {d}" for d in detectable) if detectable else ("- none",))
    if uncompared:
        sec.add("", "#### Not compared", "",
                "Nothing is said here about these statements, for the reason given with each (a set the campaign "
                "lacks, with none near enough to stand in, or a number the run records do not hold):", "")
        sec.add(*(f"- {st.line_of(s)}" for s in uncompared))
    sec.add("")
    sec.data["statements"] = st.as_data()
    sec.data["differences"] = material
    sec.data["detectable"] = detectable
    sec.data["not_compared"] = [s.claim for s in uncompared]


def _with_outcome(records: list[dict]) -> tuple[list[dict], list[str]]:
    """The records whose final X and N_s are numbers, and a line for each other one, left out: a set's mean
    and its count of runs must be of the same runs."""
    kept, problems = [], []
    for record in records:
        missing = [key for key in ("final_X", "final_Ns") if not _finite(record["summary"].get(key))]
        if missing:
            problems.append(f"run {record['run_id']} left out: its {' and '.join(missing)} is not a number")
        else:
            kept.append(record)
    return kept, problems


def _finite(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _unreported(sec: _Section, text: str, problem: str | None = None) -> dict:
    """campaign_section's answer for a campaign it does not report: `text` in its place, `problem` to say so."""
    sec.add(text, "")
    return {"name": sec.name, "markdown": "\n".join(sec.lines), "data": sec.data, "differences": [], "detectable": [],
            "figures": [],
            "problems": [problem] if problem else []}


def _figs2_5(sec: _Section, files: dict, damaged_excerpts: list[str]) -> None:
    """Figs. 2-5 from the campaign's frame excerpt (store.frames), when the records folder has a sound one."""
    sec.add("### Figs. 2-5: snapshots and density maps", "")
    if "fig3_5_json" not in files and damaged_excerpts:
        sec.add("Not in the report: this campaign's frame excerpt is damaged (" + "; ".join(damaged_excerpts)
                + "), so nothing is drawn from it; `campaign export STORE` writes it again from the store.", "")
        return
    if "fig3_5_json" not in files:
        sec.add("Not in the report: this campaign's records folder has no frame excerpt (`frames/<run-id>.h5`, "
                "written by `campaign export` for a run of N = 3750 at 10 m/s, A_orig, or of Table 1's set). "
                "`campaign snapshot` and `campaign plot STORE/runs/<run-id>` draw them from a store.", "")
        return
    facts = json.loads(Path(files["fig3_5_json"]).read_text())
    us = [t * _US for t in facts["times_s"]]
    grains, contacts, e_rel = facts["peak_grain_density_um3"], facts["peak_contact_density_um3"], facts["E_rel_J"]
    sec.data["figs2_5"] = facts
    sec.add("> Paper, Fig. 2: \"Snapshots of a collision of two clusters with N = 3750 grains each at v = 10 m/s and "
            "A = A_orig, at the beginning of the simulation, 2 us, 4 us, 10 us and 50 us. The grains are colored "
            "according to their velocity\".", "",
            f"Ours: run `{facts['run_id']}`, from the frames kept in the records folder; the run ends where the "
            f"early stop ended it, at {us[-1]:.3g} us (the paper's runs last 60 us), so its last panel stands for "
            "the paper's 50 us. Under each panel: the grains it does not show, those removed from the run as "
            "departed and those flung outside the picture.", "")
    sec.figure(files["fig2"], f"{sec.name}: Fig. 2")
    sec.add("> Paper, Figs. 3-5: \"the grain density in the collision zone strongly increases - approximately by "
            "a factor of 2\"; \"At 3 us, the contact density in the collision zone is even higher than the grain "
            "density, while initially, it had the same magnitude\"; the kinetic energy \"slowly diffuses out of "
            "the contact region [...] At 3 us, the kinetic energy is only present in a bulge surrounding the merged "
            "cluster\".", "")
    sec.figure(files["fig3_5"], f"{sec.name}: Figs. 3-5")
    rows = [[f"{t:.3g}", f"{g:.4f}", f"{g / grains[0]:.2f}", f"{c:.4f}", f"{c / g:.2f}"]
            for t, g, c in zip(us, grains, contacts, strict=True)]
    sec.add("Peaks of the maps on the plane through the collision axis (Eq. 18, sigma = 2 r):", "",
            _md_table(["t [us]", "grain density peak [um^-3]", "over t = 0", "contact density peak [um^-3]",
                       "contacts / grains"], rows))
    _figs3_5_statements(sec, us, grains, contacts)
    if len(e_rel) == len(us):
        sec.add("Kinetic energy relative to the home aggregates (the energy map's total): "
                + ", ".join(f"{e * _PJ:.3g} pJ at {t:.3g} us" for t, e in zip(us, e_rel, strict=True)) + ".", "")
    sec.add(f"Numbers: [{Path(files['fig3_5_json']).name}]({os.path.relpath(files['fig3_5_json'], sec.md_root)}).",
            "")


def _figs3_5_statements(sec: _Section, us: list[float], grains: list[float], contacts: list[float]) -> None:
    """Figs. 3-4's two statements on the density maps' peaks as verdict lines."""
    if not grains or grains[0] <= 0:
        return
    rise = max(grains) / grains[0]
    sec.statements.claim("Sect. 3.1, Fig. 3", "the grain density in the collision zone \"strongly increases - "
                         "approximately by a factor of 2\" (read: its peak rises by 1.5-2.5 times)",
                         f"{rise:.2f} times (largest peak over the first)", "about 2", 1.5 <= rise <= 2.5,
                         f"Fig. 3: the grain density's peak rises {rise:.2f} times; the paper: about 2.")
    at3 = [k for k, t in enumerate(us) if abs(t - 3.0) < 1e-6]
    if at3:
        k = at3[0]
        first, then = contacts[0] / grains[0], contacts[k] / grains[k]
        sec.statements.claim("Sect. 3.1, Fig. 4", "\"At 3 us, the contact density in the collision zone is even "
                             "higher than the grain density, while initially, it had the same magnitude\" (read: "
                             "the peaks' ratio above 1 at 3 us, within 0.5-2 at the start)",
                             f"{then:.2f} at 3 us, {first:.2f} at the start", "above 1, about 1",
                             then > 1.0 and 0.5 <= first <= 2.0,
                             f"Fig. 4: contacts / grains (peaks) {then:.2f} at 3 us and {first:.2f} at the start; the "
                             "paper: higher at 3 us, the same magnitude at the start.")


# Sect. 2.2-2.3: the paper's inputs, from the campaign's material: N -> (R [um], E_sep [fJ]); E per grain at 10 m/s
PAPER_INPUTS = {1250: (12.51, 85.6), 2500: (15.77, 171.6), 3750: (18.05, 257.0)}
PAPER_E_PER_GRAIN_10 = 92.0  # fJ: "For a velocity of v = 10 m/s, it is E = 92.0 N fJ"
PAPER_CONTACTS = {1250: 1251, 2500: 2506, 3750: 3754}


def _inputs(sec: _Section, table: pd.DataFrame, by_id: dict) -> None:
    """The paper's numbers of Sect. 2.2-2.3 that follow from the material and N alone (grain mass, E per grain,
    aggregate radius R, E_sep) as verdict lines, within the paper's rounding; its contact counts are of the
    aggregates, which the records do not hold."""
    material = Material(**by_id[table["run_id"].iloc[0]]["spec"]["material"])
    phi = float(table["filling_factor"].iloc[0])
    where = "Sect. 2.2-2.3"
    sec.number(where, "grain mass m", material.grain_mass * 1e15, None, 3.68, "3.68e-15 kg", "e-15 kg", 2,
               rounding=0.005)
    sec.number(where, "E per grain at 10 m/s (E = 92.0 N fJ)", material.collision_energy(1, 10.0) * 1e15, None,
               PAPER_E_PER_GRAIN_10, unit=" fJ", digits=1, rounding=0.05)
    for n in sorted(int(n) for n in table["n_grains"].unique() if int(n) in PAPER_INPUTS):
        radius, e_sep = PAPER_INPUTS[n]
        sec.number(where, f"aggregate radius R at N = {n}", material.aggregate_radius(n, phi) * 1e6, None, radius,
                   unit=" um", digits=2, rounding=0.005)
        sec.number(where, f"E_sep at N = {n} (ours: N_c = N contacts, Sect. 2.3)", material.separation_energy(n) * 1e15,
                   None, e_sep, unit=" fJ", digits=1, rounding=0.05,
                   detail=f"E_sep at N = {n}: ours {material.separation_energy(n) * 1e15:.1f} fJ with N_c = N (as the "
                   f"paper says it holds), the paper's {e_sep} fJ, which is of its {PAPER_CONTACTS[n]} contacts.")
        sec.statements.not_compared(where, f"contacts of the relaxed aggregate, N = {n}", str(PAPER_CONTACTS[n]),
                                    "not in the run records, which keep no aggregate before the collision")


def _ordered(names: list[str]) -> list[str]:
    return sorted(names, key=lambda n: (n != PAPER_CAMPAIGN, n))


def build_report(records_dir: str | Path = "results", output: str | Path | None = None, samples: int = 200,
                 jobs: int | None = None) -> dict:
    """Write OUTPUT (default RECORDS/REPORT.md), its figures in OUTPUT's folder /report/<campaign>/ and
    report.json beside them; returns {"output", "json", "figures", "campaigns": [section data], "problems":
    one line for each part left out (campaign_section)}. The paper
    campaign first, then the others by name; campaigns run in parallel processes (`jobs`, default: one per
    campaign up to the CPU count)."""
    records_dir = Path(records_dir)
    output = Path(output) if output is not None else records_dir / "REPORT.md"
    names = _ordered(Records(records_dir).campaign_names())
    if not names:
        raise DustError(f"{records_dir}: no run records here (`campaign export STORE --to {records_dir}`)")
    md_root = output.parent
    fig_root = md_root / "report"
    started = time.perf_counter()
    jobs = max(1, min(len(names), jobs or os.cpu_count() or 1))
    args = [(records_dir, n, fig_root, md_root, samples) for n in names]
    if jobs == 1:
        sections = [campaign_section(*a) for a in args]
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            sections = list(pool.map(campaign_section, *zip(*args, strict=True)))
    return write_report(records_dir, output, samples, sections, names, started)


def _source_checkout() -> Path | None:
    """The project's source checkout this package runs from (its Makefile and tests beside src/), else None: an
    installed package has neither, and the report then names no make target or test."""
    root = Path(__file__).resolve().parents[3]
    return root if (root / "Makefile").is_file() and (root / "tests" / "test_paper_report.py").is_file() else None


def write_report(records_dir: Path, output: Path, samples: int, sections: list[dict], names: list[str],
                 started: float) -> dict:
    """REPORT.md and report/report.json from the campaigns' sections (campaign_section), in that order."""
    fig_root = output.parent / "report"
    checkout = _source_checkout()
    lines = ["# Umstätter & Urbassek (2021) reproduced: the report", "",
             f"Generated by `campaign report --records {records_dir}"
             + (f" --samples {samples}" if samples != 200 else "") + "`"
             + (" (`make report` runs it with 200 resamples)" if checkout else "") + " from the run records in "
             f"`{records_dir}/` alone, no store or engine; {samples} bootstrap resamples. Every number below is "
             "computed from those records; the paper's statements are quoted beside them, and each campaign ends "
             "with one verdict line per statement and its differences from the paper, those that matter apart from "
             "those only detectable."
             + (" In the source checkout, `tests/test_paper_report.py` recomputes alpha, beta, X and N_s per set by "
                "a second route." if checkout else ""), "",
             "| campaign | runs | orientations per set | N | alpha | beta | material differences | only detectable "
             "| statements not compared |", "|---|---|---|---|---|---|---|---|---|"]
    for s in sections:
        d = s["data"]
        if "design" not in d:
            continue
        fit = d.get("fit", {})
        lines.append(f"| [{s['name']}](#campaign-{s['name']}) | {d['design']['runs']} | "
                     f"{', '.join(str(x) for x in d['design']['orientations_per_set'])} | "
                     f"{', '.join(str(int(n)) for n in d['design']['n_grains'])} | "
                     f"{_pm(fit['alpha']['value'], fit['alpha']['stderr']) if 'alpha' in fit else 'n/a'} | "
                     f"{_pm(fit['beta']['value'], fit['beta']['stderr']) if 'beta' in fit else 'n/a'} | "
                     f"{len(s['differences'])} | {len(s['detectable'])} | {len(d.get('not_compared', []))} |")
    lines.append(f"\nThe paper: alpha in {PAPER_ALPHA_RANGE[0]}-{PAPER_ALPHA_RANGE[1]} (2/3 used), beta = {PAPER_BETA}.")
    if PAPER_CAMPAIGN not in names:
        lines.append(f"\nNo `{PAPER_CAMPAIGN}` campaign in `{records_dir}/` yet: the paper's own sizes (N = 1250, "
                     "2500, 3750) have not been run. A campaign below compares a statement of the paper only where "
                     f"it has the paper's set, or one of the same v and A with N within {100 * STAND_IN_N:.0f} %; each "
                     "says which it could not compare.")
    lines.append("")
    for s in sections:
        lines.append(s["markdown"])
    write_text_atomic(output, "\n".join(lines).rstrip() + "\n")
    data = {"records": str(records_dir), "samples": samples, "campaigns": [s["data"] for s in sections]}
    json_path = write_text_atomic(fig_root / "report.json", json.dumps(data, indent=1, default=float) + "\n")
    figures = [Path(f) for s in sections for f in s["figures"]]
    return {"output": output, "json": json_path, "figures": figures, "campaigns": data["campaigns"],
            "problems": [problem for s in sections for problem in s["problems"]], "seconds": time.perf_counter() - started}
