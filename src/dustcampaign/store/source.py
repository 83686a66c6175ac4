"""Run sources: where the commands find a campaign's runs and their state, behind one interface.

Three implement it: the store (store.py `Store`), a records folder (records.py `Records`) and a store seen
through a records folder (`RecordsOverStore` here: a run with a valid record is done, whatever the store
says). `campaign status` and a campaign's counts take any of them; `campaign table` and `campaign figures`
read finished runs, which a records folder and a store (`StoreResults` here, which reads their cached
summaries) give alike (`ResultSource`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Protocol

from ..errors import DustError
from .records import Records, export_campaign, status
from .store import SPEC_FILE, Store, damage
from .summaries import run_summary


class RunSource(Protocol):
    """The runs of some campaigns and their state."""

    def places(self) -> list[str]:
        """Its folders, as messages name them."""

    def campaign_names(self) -> list[str]:
        """The campaigns it holds, sorted."""

    def state(self, run_id: str) -> str:
        """Run `run_id`'s state: done, failed, pending or damaged (store.STATES)."""

    def notes(self) -> list[str]:
        """Warnings on what of it cannot be counted (unreadable manifests, damaged records, ...)."""

    def status(self, run_ids: list[str] | None = None) -> dict[str, int]:
        """Counts of done / failed / pending / damaged runs among `run_ids` (default: of every campaign),
        their total, and how many are running now."""

    def damaged(self, run_ids: list[str] | None = None) -> dict[str, str]:
        """Run id -> why it is damaged, for each damaged run among `run_ids` (default: every one here)."""

    def export(self, name: str) -> dict | None:
        """Write the record of each done run of campaign `name` that the source keeps records of apart from
        the store (records.export_campaign's counts, and `to`, the folder); None where it keeps none."""


class ResultSource(RunSource, Protocol):
    """A run source whose finished runs can be read: the store or a records folder."""

    where: str  # its folder, as messages name it
    held: str  # what a campaign without any finished run has none of, for people
    tables_dir: Path  # where `campaign table` writes by default

    def check(self, need_campaigns: bool = False) -> None:
        """DustError if there is nothing to read here (with `need_campaigns`: no campaign)."""

    def warnings(self) -> list[str]:
        """Warnings to give before reading: what looks like a campaign and is not read."""

    def check_found(self, results: list[dict], skipped: dict[str, str]) -> None:
        """DustError if `results` (and `skipped`, the damaged), all the campaigns asked for gave, are too few
        for a table of this source."""

    def finished(self, name: str) -> tuple[list[dict], dict[str, str]]:
        """(each finished run of campaign `name` as its record holds it: run_id, campaign, spec, summary,
        series, and run_dir, its directory in a store or None; run id -> why, for each one left out as
        damaged). DustError if the campaign cannot be read."""


class RecordsOverStore:
    """A store seen through a records folder: a run with a valid record there is done, whatever the store
    says (`campaign run --records`, `campaign status --records`)."""

    def __init__(self, records: Records, store: Store) -> None:
        self.records = records
        self.store = store

    def places(self) -> list[str]:
        return [*self.store.places(), *self.records.places()]

    def campaign_names(self) -> list[str]:
        return sorted({*self.records.campaign_names(), *self.store.campaign_names()})

    def state(self, run_id: str) -> str:
        """done if the run has a valid record (looked at once), else its state in the store."""
        return "done" if self.records.is_done(run_id) else self.store.state(run_id)

    def notes(self) -> list[str]:
        return [*self.records.notes(), *self.store.notes()]

    def status(self, run_ids: list[str] | None = None) -> dict[str, int]:
        """The store's counts in which a run with a valid record counts as done (records.status)."""
        return status(self.records.root, self.store, run_ids)

    def damaged(self, run_ids: list[str] | None = None) -> dict[str, str]:
        """The store's damaged runs (Store.damaged), which `campaign run` runs again."""
        return self.store.damaged(run_ids)

    def export(self, name: str) -> dict:
        """The campaign's records written from the store into the records folder (records.export_campaign)."""
        return {**export_campaign(self.store, name, self.records.root), "to": self.records.where}


class StoreResults(Store):
    """A store whose finished runs are read, each with its summary (summaries.run_summary)."""

    held = "finished runs yet"  # what a campaign without any has none of (`campaign figures`)

    @property
    def tables_dir(self) -> Path:
        return self.root / "tables"

    def check(self, need_campaigns: bool = False) -> None:
        """DustError if there is no store here (or, with `need_campaigns`, no campaign in it)."""
        if not self.root.is_dir():
            raise DustError(f"{self.where}: no store here (run `campaign run SWEEP` first)")
        if need_campaigns and not self.campaign_names():
            raise DustError(f"{self.where}: no campaign recorded in this store (run `campaign run SWEEP` first)")

    def warnings(self) -> list[str]:
        """Nothing before reading: an unreadable campaign is said as it is read."""
        return []

    def check_found(self, results: list[dict], skipped: dict[str, str]) -> None:
        """Nothing: a store without finished runs yet gives an empty table."""

    def finished(self, name: str | None = None, run_ids: list[str] | None = None) -> tuple[list[dict], dict[str, str]]:
        """ResultSource.finished of campaign `name` or of the runs `run_ids` (store_results)."""
        return store_results(self, name, run_ids)


def store_results(store: Store, name: str | None = None,
                  run_ids: list[str] | None = None) -> tuple[list[dict], dict[str, str]]:
    """(the done runs among `run_ids` (default: of campaign `name`) as ResultSource.finished gives them, their
    campaign the store's campaigns that hold the run ("+" between two); run id -> why it was left out, for
    each damaged one, in the runs' order). DustError if campaign `name` cannot be read."""
    ids = list(dict.fromkeys(store.campaign_run_ids(name) if run_ids is None else run_ids))
    states = [store.inspect(run_id) for run_id in ids]
    skipped = damage(states)
    holders = campaigns_holding(store)
    found = []
    for state in states:
        if state.state != "done":
            continue
        run_dir = store.run_dir(state.run_id)
        try:  # damaged since the look at its state, or unreadable by the analysis
            spec = json.loads((run_dir / SPEC_FILE).read_text())["spec"]
            summary = run_summary(store, state.run_id)
        except DustError as exc:
            skipped[state.run_id] = str(exc)
            continue
        found.append({"run_id": state.run_id, "campaign": holders.get(state.run_id), "spec": spec,
                      "summary": summary, "series": summary["series"], "run_dir": run_dir})
    return found, {run_id: skipped[run_id] for run_id in ids if run_id in skipped}


def campaigns_holding(store: Store) -> dict[str, str]:
    """Run id -> the names of the store's readable campaigns that hold it, joined by "+"."""
    held: dict[str, list[str]] = {}
    for name in store.campaign_names():
        try:
            ids = store.campaign_run_ids(name)
        except DustError:
            continue
        for run_id in ids:
            held.setdefault(run_id, []).append(name)
    return {run_id: "+".join(names) for run_id, names in held.items()}


def counting_source(store: Store, records_dir: str | Path | None = None) -> RunSource:
    """The store, or with `records_dir` the store seen through that records folder."""
    return store if records_dir is None else RecordsOverStore(Records(records_dir), store)


def reading_source(store_dir: str | Path, records_dir: str | Path | None = None) -> ResultSource:
    """The records folder `records_dir` if given (no store is read then), else the store at `store_dir`."""
    return StoreResults(store_dir) if records_dir is None else Records(records_dir)


def campaigns_results(source: ResultSource, names: list[str]) -> tuple[list[dict], dict[str, str], dict[str, str]]:
    """(the finished runs of campaigns `names` of `source`, each as of the campaign it is read for (a run two
    campaigns share is in each); run id -> why it was left out, of each damaged run; campaign -> why it
    cannot be read, of each such campaign)."""
    results, skipped, unreadable = [], {}, {}
    for name in names:
        try:
            found, damaged = source.finished(name)
        except DustError as exc:
            unreadable[name] = str(exc)
            continue
        results.extend({**result, "campaign": name} for result in found)
        skipped.update(damaged)
    return results, skipped, unreadable
