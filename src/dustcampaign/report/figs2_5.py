"""Figs. 2-5 of a campaign: the snapshots (Fig. 2) and density maps (Figs. 3-5) of its figure run, drawn from
the run's frames, the peaks of the maps, and Figs. 3-4's statements on them."""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.atomic import write_bytes_atomic, write_text_atomic
from ..io.runfile import RunFile
from ..store.frames import figure_run
from .paper_values import PAPER_DENSITY_TIMES
from .plots import density_figure, resolve_run_file
from .section import Section
from .snapshot import snapshot_run
from .text import md_table as _md_table

__all__ = ["figure_run_of", "figure2", "figures_2_to_5", "add_figs2_5"]

_US, _PJ = 1e6, 1e12


def figure_run_of(table, run_dirs: Mapping[str, Path]) -> str | None:
    """The figure run (store.frames.figure_run: the paper's own Fig. 2 collision, else Table 1's) among
    the table's runs that have a directory (or run file) in `run_dirs`; None if none is in those sets."""
    rows = table[table["run_id"].isin(list(run_dirs))]
    return figure_run({row["run_id"]: row for row in rows.to_dict("records")})


def figure2(table, run_dirs: Mapping[str, Path], path: Path, renderer: str = "auto") -> Path | None:
    """Fig. 2 (snapshots.png of snapshot_run) of the figure run (figure_run_of), written to `path`; None
    if the table has none."""
    run_id = figure_run_of(table, run_dirs)
    if run_id is None:
        return None
    with tempfile.TemporaryDirectory(prefix=".fig2-", dir=path.parent) as tmp:
        result = snapshot_run(run_dirs[run_id], tmp, renderer=renderer, panels=False, heading="Fig. 2: ")
        return write_bytes_atomic(path, Path(result["row"]).read_bytes())


def figures_2_to_5(table: pd.DataFrame, run_dirs: dict[str, Path], out_dir: Path) -> dict[str, Path]:
    """Fig. 2 (figure2) and Figs. 3-5 (plots.density_figure at the paper's times within the
    run) of the figure run, with the density maps' numbers in fig3_5_densities.json; {} without one."""
    run_id = figure_run_of(table, run_dirs)
    if run_id is None:
        return {}
    files = {"fig2": figure2(table, run_dirs, out_dir / "fig2_snapshots.png")}
    with RunFile(resolve_run_file(run_dirs[run_id])) as rf:
        t = rf.times - rf.times[0]
    half = 0.5 * float(np.min(np.diff(t))) if len(t) > 1 else 0.0
    times = [w for w in PAPER_DENSITY_TIMES if w <= t[-1] + half]
    files["fig3_5"], facts = density_figure(run_dirs[run_id], out_dir / "fig3_5_densities.png", times)
    files["fig3_5_json"] = write_text_atomic(out_dir / "fig3_5_densities.json",
                                             json.dumps({"run_id": run_id, **facts}, indent=1))
    return files


def add_figs2_5(sec: Section, files: dict, damaged_excerpts: list[str]) -> None:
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


def _figs3_5_statements(sec: Section, us: list[float], grains: list[float], contacts: list[float]) -> None:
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
