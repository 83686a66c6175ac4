"""The campaign table: one row per finished run, its spec next to its analysed outcome.

It reads the store (run.h5 through `analysis.summary.analyze_run`, cached as summary.json beside it
by `store.summaries`) or run records, and writes CSV; it never runs the engine and never fits (the
scaling fit reads this table). A damaged run is left out of the table and reported, never read.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from ..channels import WORK_CHANNELS
from ..io.atomic import atomic_path
from ..model.materials import Material
from ..model.pair import collision_energy, mean_separation_energy
from ..store.source import store_results
from ..store.store import Store
from ..store.summaries import run_summary

READING_COLUMNS = ["material", "youngs_modulus_factor", "friction_mode", "spring_reset"]
TABLE_COLUMNS = [
    # the campaign a row is of (a run two campaigns share has a row in each: its id names the same spec)
    "campaign", "run_id", "n_grains", "filling_factor", "velocity", "damping_ratio", "orientation_seed", "impact_parameter",
    "timestep", "early_stop",
    # the reading of the paper's contact model (README "Model"): material, the factor the contact law takes
    # on its Y, the friction law, what a slipping static spring keeps
    *READING_COLUMNS,
    "collision_energy_J", "separation_energy_J", "E_over_Esep", "final_time_s", "final_X", "final_Ns",
    "N1", "N2", "n_fragments", "outcome", "closure_error",
    # Table 1 of the paper, at table1_time_s (default 2 us): work per channel (negative: dissipated),
    # kinetic, rotational and stored potential energy, dissipated and final energy [J]
    "table1_time_s", *(c.table_column for c in WORK_CHANNELS),
    "E_kin_J", "E_rot_J", "E_pot_J", "E_diss_J", "E_fin_J",
    # two sizes (model.pair, analysis.mass_transfer): the projectile's grains (the target's, n_grains, for equal
    # sizes) and N_p / N_t; the class of Güttler et al. (2010); the target's remnant, the projectile mass on it,
    # the target mass it lost [kg], and its mass change over the target's mass
    "projectile_grains", "mass_ratio", "outcome_class", "remnant_mass_kg", "transferred_mass_kg",
    "target_mass_lost_kg", "target_mass_change",
]
TABLE1_COLUMNS = {**{c.table_column: c.key for c in WORK_CHANNELS},
                  "E_kin_J": "E_kin", "E_rot_J": "E_rot", "E_pot_J": "E_pot", "E_diss_J": "E_diss", "E_fin_J": "E_fin"}


def row_of(run_id: str, spec: dict, summary: dict, campaign: str | None = None) -> dict:
    """The table row of run `run_id` of `campaign` from its spec and its summary (run_summary, or a run
    record's)."""
    material = Material(**spec["material"])
    n = spec["n_grains"]
    n_p = spec.get("projectile_grains") or n  # equal sizes: no projectile_grains in the spec
    energy = collision_energy(material, n, n_p, spec["velocity"])  # Eq. 13 for equal sizes
    e_sep = mean_separation_energy(material, n, n_p)  # N_c = N (paper §2.3); Eq. 15 for equal sizes
    table1 = summary.get("table1") or {}
    fate = summary.get("target_fate") or {}
    return {
        "campaign": campaign,
        "run_id": run_id,
        "n_grains": n,
        "filling_factor": spec["filling_factor"],
        "velocity": spec["velocity"],
        "damping_ratio": spec["damping_ratio"],
        "orientation_seed": spec["orientation_seed"],
        "impact_parameter": spec["impact_parameter"],
        "timestep": spec["numerics"]["timestep"],
        "material": spec["material"]["name"],
        "youngs_modulus_factor": spec["material"].get("youngs_modulus_factor", 1.0),
        "friction_mode": spec["numerics"]["friction_mode"],
        "spring_reset": spec["numerics"].get("spring_reset", "total"),  # runs from before the key had total
        "early_stop": spec["numerics"]["early_stop"]["enabled"],
        "collision_energy_J": energy,
        "separation_energy_J": e_sep,
        "E_over_Esep": energy / e_sep,
        "final_time_s": summary.get("final_time"),
        "final_X": summary.get("final_X"),
        "final_Ns": summary.get("final_Ns"),
        "N1": summary.get("N1"),
        "N2": summary.get("N2"),
        "n_fragments": summary.get("n_fragments"),
        "outcome": summary.get("outcome"),
        "closure_error": summary.get("closure_error"),
        "table1_time_s": table1.get("time"),
        **{column: table1.get(key) for column, key in TABLE1_COLUMNS.items()},
        "projectile_grains": n_p,
        "mass_ratio": n_p / n,
        "outcome_class": summary.get("outcome_class"),
        "remnant_mass_kg": fate.get("remnant_mass"),
        "transferred_mass_kg": fate.get("transferred_mass"),
        "target_mass_lost_kg": fate.get("target_mass_lost"),
        "target_mass_change": fate["target_mass_change"] / fate["target_mass"] if fate else None,
    }


def campaign_table(store: Store, run_ids: list[str] | None = None, campaign: str | None = None) -> pd.DataFrame:
    """One row per done run among `run_ids` (default: every run of `campaign`, else of every campaign in
    the store); damaged runs are left out (`table_and_skipped` says which)."""
    return table_and_skipped(store, run_ids, campaign)[0]


def table_and_skipped(store: Store, run_ids: list[str] | None = None,
                      campaign: str | None = None) -> tuple[pd.DataFrame, dict[str, str]]:
    """(campaign_table, run id -> why it was left out, for each damaged run among `run_ids`). The
    campaign column is `campaign`, else the store's campaigns that hold the run ("+" between two)."""
    found, skipped = store_results(store, campaign, run_ids)
    return table_of([row_of(r["run_id"], r["spec"], r["summary"], campaign if campaign is not None else r["campaign"])
                     for r in found]), skipped


COUNT_COLUMNS = ("n_grains", "orientation_seed", "N1", "N2", "n_fragments")  # whole numbers, printed as such


def table_of(rows: list[dict]) -> pd.DataFrame:
    """Table rows (row_of) as the campaign table, in its order; counts are integers (pandas' Int64 where a
    run has none, so that a missing N1 does not turn every N1 into 1474.0)."""
    table = pd.DataFrame(rows, columns=TABLE_COLUMNS)
    for column in COUNT_COLUMNS:
        values = table[column]
        if len(values) and values.notna().all():
            table[column] = values.astype("int64")
        elif len(values):
            table[column] = values.astype("Int64")
    order = ["campaign", "n_grains", "projectile_grains", "velocity", "damping_ratio", "impact_parameter",
             "orientation_seed", "timestep"]
    return table.sort_values(order).reset_index(drop=True)


def run_series(store: Store, run_ids: list[str]) -> dict[str, dict[str, list]]:
    """The time series of each finished run among run_ids (from the cached summaries)."""
    return {run_id: run_summary(store, run_id)["series"] for run_id in run_ids if store.state(run_id) == "done"}


def write_table(table: pd.DataFrame, path: Path) -> Path:
    """The table as CSV at full precision (each float as the shortest text that reads back to it)."""
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False)
    return path


def table_records(table: pd.DataFrame) -> list[dict]:
    """The rows as JSON-ready dicts at full precision (NaN as None; numpy scalars as Python numbers)."""
    records = []
    for row in table.to_dict(orient="records"):
        record = {}
        for column, value in row.items():
            value = value.item() if hasattr(value, "item") else value
            value = None if value is pd.NA else value
            record[column] = None if isinstance(value, float) and not math.isfinite(value) else value
        records.append(record)
    return records


def records_table(records: list[dict]):
    """The campaign table (TABLE_COLUMNS) of these records, each row of its record's campaign."""
    return table_of([row_of(r["run_id"], r["spec"], r["summary"], r.get("campaign")) for r in records])


def records_series(records: list[dict]) -> dict[str, dict[str, list]]:
    """Run id -> its frame series (as run_series gives them), for the figures."""
    return {r["run_id"]: r["series"] for r in records}
