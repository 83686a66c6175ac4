"""The paper's inputs (Sect. 2.2-2.3) that follow from the material and N alone: grain mass, E per grain at
10 m/s, aggregate radius R and E_sep, within the paper's rounding."""

from __future__ import annotations

import pandas as pd

from ..model.materials import Material
from .paper_values import PAPER_CONTACTS, PAPER_E_PER_GRAIN_10, PAPER_INPUTS
from .section import Section

__all__ = ["add_inputs"]


def add_inputs(sec: Section, table: pd.DataFrame, by_id: dict) -> None:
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
