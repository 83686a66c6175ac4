"""The Python interface for notebooks and scripts: what `import dustcampaign` exposes (its __all__).

    import dustcampaign as dc

    campaigns = dc.open_campaigns("results")      # a store (campaign run's) or a records folder (export's)
    campaigns.names                               # ['paper', 'scaling']
    table = campaigns.table("scaling")            # pandas DataFrame, one row per run (as `campaign table`)
    run = campaigns.run(table.run_id[0])          # one run: spec, summary, series, thermo, frames
    run.series                                    # DataFrame: time [s], X, N_s, N1, N2, fragments, E_kin, E_rot
    fits = campaigns.scaling_fit("scaling")       # {'alpha': ExponentFit, 'beta': ..., ...}
    files = campaigns.figures("scaling", "figs")  # every figure and table of `campaign figures`
    run = dc.open_run("store/runs/<run-id>")      # a run of a store by its directory
    u = dc.universe("store/runs/<run-id>")        # an MDAnalysis Universe of one run, SI units

The classes are exported too: Campaigns and Run (above), ExponentFit (a fitted exponent: value, stderr,
interval, quality S, curves) and DustError (every error of the package: a message for people).

Everything is read-only: nothing here runs the engine or writes into a store or a records folder (figures
go where they are told). Values are SI (m, s, J, kg) unless a column's name says otherwise.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import cached_property
from pathlib import Path

import pandas as pd

from .errors import DustError
from .io.runfile import RunFile, RunFrame, thermo_name
from .io.universe import universe
from .report.figures import campaign_figures
from .report.plots import plot_run
from .report.results import records_series, records_table, run_series, table_and_skipped
from .report.scaling import ExponentFit, fit_scaling
from .store.frames import excerpt_dir
from .store.records import Records, campaign_records
from .store.store import SPEC_FILE, Store
from .store.summaries import run_summary

__all__ = ["open_campaigns", "open_run", "universe", "Campaigns", "Run", "ExponentFit", "DustError"]

# a run's frame series (analysis.summary) by the names of the campaign table and the figures
SERIES_COLUMNS = {"time": "time", "X": "X", "Ns": "N_s", "N1": "N1", "N2": "N2", "n_fragments": "fragments",
                  "E_kin": "E_kin", "E_rot": "E_rot", "E_kin_rel": "E_kin_rel"}


class Run:
    """One finished run: from a store (its directory, with run.h5: every frame) or from a run record (its
    series and thermo; frames only where the records folder keeps its frame excerpt)."""

    def __init__(self, run_id: str, spec: dict, summary: dict, thermo: dict | None = None,
                 run_file: Path | None = None) -> None:
        self.run_id = run_id
        self.spec = spec  # the fully resolved spec (material, N, v, A, seed, numerics)
        self.summary = summary  # final X, N_s, N1, N2, fragments, Table 1, closure, notes (SI units)
        self._thermo = thermo
        self.run_file = run_file  # run.h5, or the record's frame excerpt, or None

    def __repr__(self) -> str:
        return (f"Run({self.run_id}: N = {self.spec['n_grains']}, v = {self.spec['velocity']:g} m/s, "
                f"A = {self.spec['damping_ratio']:g} A_orig, seed {self.spec['orientation_seed']})")

    @property
    def series(self) -> pd.DataFrame:
        """One row per frame: time [s] after the first frame, X, N_s, N1, N2, fragments, E_kin and E_rot [J]."""
        series = self.summary["series"]
        return pd.DataFrame({name: series[key] for key, name in SERIES_COLUMNS.items() if key in series})

    @property
    def thermo(self) -> pd.DataFrame:
        """One row per thermo line: Time [s], the energies and the work of each channel [J], the fragment
        counts, by their full names (run.h5's /thermo; a record keeps them rounded to 6 digits, maybe only
        every k-th line)."""
        if self._thermo is None:
            if self.run_file is None:
                raise DustError(f"run {self.run_id}: no thermo (neither a run.h5 nor a record)")
            with RunFile(self.run_file) as rf:
                self._thermo = rf.thermo()
        return pd.DataFrame({thermo_name(name): values for name, values in self._thermo.items()})

    @property
    def n_frames(self) -> int:
        """Frames this run has at hand: all of run.h5's, those of a record's excerpt, or 0."""
        if self.run_file is None:
            return 0
        with RunFile(self.run_file) as rf:
            return rf.n_frames

    def frame(self, index: int) -> RunFrame:
        """Frame `index`: step, time [s], ids, positions [m], velocities [m/s], omegas [rad/s]; a row of NaN
        (id -1) for a grain absent from it."""
        return next(self._frames([index]))

    def frames(self) -> Iterator[RunFrame]:
        """Every frame at hand, one in memory at a time."""
        return self._frames(None)

    def _frames(self, indices: list[int] | None) -> Iterator[RunFrame]:
        if self.run_file is None:
            raise DustError(f"run {self.run_id}: no frames here (a run record keeps frames only for the "
                            "figure run of its campaign; open the store for the others)")
        with RunFile(self.run_file) as rf:
            for index in range(rf.n_frames) if indices is None else indices:
                yield rf.frame(index)

    def universe(self):
        """The run as an MDAnalysis Universe (dustcampaign.universe), from its run.h5."""
        if self.run_file is None or self.run_file.name != "run.h5":
            raise DustError(f"run {self.run_id}: a Universe needs the run's run.h5 (in a store)")
        return universe(self.run_file)

    def plot(self, out_dir: str | Path | None = None) -> dict[str, Path]:
        """The run's PNGs (`campaign plot`): fragments.png, energy.png, density.png; needs its run.h5."""
        if self.run_file is None or self.run_file.name != "run.h5":
            raise DustError(f"run {self.run_id}: its plots need the run's run.h5 (in a store)")
        return plot_run(self.run_file.parent, out_dir)["files"]


def open_run(path: str | Path) -> Run:
    """A run of a store from its directory (store/runs/<run-id>) or its run.h5."""
    path = Path(path)
    run_dir = path.parent if path.name == "run.h5" else path
    store = Store(run_dir.parent.parent)
    spec = _read_spec(run_dir)
    return Run(run_dir.name, spec, run_summary(store, run_dir.name), run_file=run_dir / "run.h5")


def _read_spec(run_dir: Path) -> dict:
    import json

    try:
        return json.loads((run_dir / SPEC_FILE).read_text())["spec"]
    except (OSError, ValueError, KeyError) as exc:
        raise DustError(f"{run_dir}: not a finished run of a store ({exc})") from None


class Campaigns:
    """The campaigns of a store or of a records folder (`open_campaigns`), read-only."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if (self.path / "runs").is_dir() and (self.path / "campaigns").is_dir():
            self.kind, self._store, self._records = "store", Store(self.path), None
        elif self.path.is_dir() and Records(self.path).campaign_names():
            self.kind, self._store, self._records = "records", None, Records(self.path)
        else:
            raise DustError(f"{self.path}: neither a store (runs/, campaigns/) nor a records folder "
                            "(<campaign>/runs/*.json.gz)")
        self._loaded: dict[str, list[dict]] = {}

    def __repr__(self) -> str:
        return f"Campaigns({str(self.path)!r}, {self.kind}: {', '.join(self.names)})"

    @cached_property
    def names(self) -> list[str]:
        """The campaigns held here, sorted."""
        return self._store.campaign_names() if self._store is not None else self._records.campaign_names()

    def _known(self, campaign: str) -> str:
        if campaign not in self.names:
            raise DustError(f"{self.path}: no campaign {campaign!r} here (there are: {', '.join(self.names)})")
        return campaign

    def _records_of(self, campaign: str) -> list[dict]:
        if campaign not in self._loaded:
            found, _damaged = campaign_records(self.path, self._known(campaign))  # damaged ones are left out
            self._loaded[campaign] = [{**record, "campaign": campaign} for record in found]
        return self._loaded[campaign]

    def table(self, campaign: str | None = None) -> pd.DataFrame:
        """The campaign table (`campaign table`): one row per finished run and campaign, of `campaign` or of
        every one; damaged runs are left out."""
        names = [self._known(campaign)] if campaign is not None else self.names
        if self._store is not None:
            tables = [table_and_skipped(self._store, campaign=name)[0] for name in names]
            return pd.concat(tables, ignore_index=True) if len(tables) > 1 else tables[0]
        return records_table([record for name in names for record in self._records_of(name)])

    def run_ids(self, campaign: str) -> list[str]:
        """The ids of the finished runs of `campaign`, in the table's order."""
        return list(self.table(campaign)["run_id"])

    def run(self, run_id: str, campaign: str | None = None) -> Run:
        """One finished run by its id (of `campaign`, else of whichever campaign holds it)."""
        if self._store is not None:
            return open_run(self._store.run_dir(run_id))
        for name in [self._known(campaign)] if campaign is not None else self.names:
            for record in self._records_of(name):
                if record["run_id"] == run_id:
                    excerpt = excerpt_dir(self.path, name) / f"{run_id}.h5"
                    summary = {**record["summary"], "series": record["series"]}
                    return Run(run_id, record["spec"], summary, record["thermo"],
                               excerpt if excerpt.is_file() else None)
        raise DustError(f"{self.path}: no valid record of run {run_id}")

    def scaling_fit(self, campaign: str, quantity: str = "final_Ns", samples: int = 200) -> dict[str, ExponentFit]:
        """The fit of alpha (and beta, with more than one damping) of `campaign`'s `quantity` (final_Ns or
        final_X), with bootstrap errors over the orientations (`samples` resamples)."""
        return fit_scaling(self.table(campaign), quantity=quantity, samples=samples)

    def figures(self, campaign: str, out_dir: str | Path, samples: int = 200) -> dict[str, Path]:
        """Every figure and table of `campaign figures` for `campaign`, into `out_dir`: name -> file."""
        table = self.table(campaign)
        if self._store is not None:
            run_ids = list(table["run_id"])
            return campaign_figures(table, Path(out_dir), campaign, samples=samples,
                                    series=run_series(self._store, run_ids),
                                    run_dirs={run_id: self._store.run_dir(run_id) for run_id in run_ids})
        return campaign_figures(table, Path(out_dir), campaign, samples=samples,
                                series=records_series(self._records_of(campaign)))


def open_campaigns(path: str | Path = "store") -> Campaigns:
    """The campaigns of a store (the folder `campaign run` fills) or of a records folder (`campaign export`'s,
    such as the committed results/)."""
    return Campaigns(path)
