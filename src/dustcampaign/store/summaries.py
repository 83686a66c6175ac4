"""The analysed summary of a done run, kept as summary.json beside its run.h5 in the store.

It runs analysis.summary.analyze_run on a verified run.h5 and caches the result under the digest of
the analysis code and of the run.h5; it never runs the engine and never builds a table.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..analysis.summary import analyze_run
from ..engine.code_digest import analysis_code_digest
from ..io.atomic import write_json_atomic
from .store import FILES_KEY, RUN_FILE, SPEC_FILE, Store, verify_run_dir

SUMMARY_FILE = "summary.json"


def run_summary(store: Store, run_id: str) -> dict:
    """analyze_run of one finished run, with its time series (frame times, N_s, X, E_kin, ...), kept
    as summary.json in its directory and computed again whenever the digest of the analysis code that
    made it, or of the run.h5 it was made from, differs. run.h5 is verified before it is analysed."""
    run_dir = store.run_dir(run_id)
    cached = run_dir / SUMMARY_FILE
    key = {"analysis_code": analysis_code_digest(), "run_sha256": _run_digest(run_dir)}
    try:
        kept = json.loads(cached.read_text())
        if {k: kept.get(k) for k in key} == key and "series" in kept["summary"]:
            return kept["summary"]
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        pass  # no cache, or a damaged one: computed again
    verify_run_dir(run_dir)
    summary = analyze_run(run_dir / RUN_FILE, series=True)
    write_json_atomic(cached, {**key, "summary": summary})
    return summary


def _run_digest(run_dir: Path) -> str | None:
    try:
        return json.loads((run_dir / SPEC_FILE).read_text())[FILES_KEY][RUN_FILE]["sha256"]
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        return None
