"""The analysed summary of a done run, kept as summary.json beside its run.h5 in the store.

It runs analysis.summary.analyze_run on a verified run.h5 and caches the result under the digest of
the analysis code and of the run.h5, with the summary's own digest; it never runs the engine and never
builds a table.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

from ..analysis.summary import analyze_run
from ..engine.code_digest import analysis_code_digest
from ..errors import DustWarning
from ..io.atomic import write_json_atomic
from .integrity import json_digest
from .store import FILES_KEY, RUN_FILE, SPEC_FILE, Store, verify_run_dir

SUMMARY_FILE = "summary.json"
DIGEST_KEY = "summary_sha256"  # in summary.json: json_digest of its summary


def run_summary(store: Store, run_id: str) -> dict:
    """analyze_run of one finished run, with its time series (frame times, N_s, X, E_kin, ...), kept
    as summary.json in its directory and computed again whenever the digest of the analysis code that
    made it, or of the run.h5 it was made from, differs, or the summary does not match its own digest
    (a DustWarning says so). run.h5 is verified before it is analysed."""
    run_dir = store.run_dir(run_id)
    cached = run_dir / SUMMARY_FILE
    key = {"analysis_code": analysis_code_digest(), "run_sha256": _run_digest(run_dir)}
    try:
        kept = json.loads(cached.read_text())
        if {k: kept.get(k) for k in key} == key and "series" in kept["summary"]:
            if kept.get(DIGEST_KEY) == json_digest(kept["summary"]):
                return kept["summary"]
            if DIGEST_KEY in kept:
                warnings.warn(DustWarning(f"{cached}: its summary does not match its SHA-256 (edited since it was "
                                          f"written); computed again from {RUN_FILE}"), stacklevel=2)
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, RecursionError):
        pass  # no cache, an older one without a digest, or a damaged one: computed again
    verify_run_dir(run_dir)
    summary = analyze_run(run_dir / RUN_FILE, series=True)
    write_json_atomic(cached, {**key, "summary": summary, DIGEST_KEY: json_digest(summary)})
    return summary


def _run_digest(run_dir: Path) -> str | None:
    try:
        return json.loads((run_dir / SPEC_FILE).read_text())[FILES_KEY][RUN_FILE]["sha256"]
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError):
        return None
