"""The report's words on small or odd campaigns: one orientation is singular and judges no step of Fig. 6,
a run without a final X or N_s is left out and named (a set's mean and its count of runs are of the same
runs), and a Fig. 11 line whose kinetic energy never falls to half in the run says so instead of printing
nan."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest

from dustcampaign.report.paper_report import campaign_section
from dustcampaign.store.integrity import json_digest

SCALING = Path(__file__).resolve().parents[1] / "results" / "scaling" / "runs"


def records_of(root: Path, name: str, keep, change=lambda record: None) -> list[str]:
    """Records of results/scaling matching `keep(spec)`, each passed to `change` and sealed again, as
    campaign `name` in `root`; their run ids."""
    if not SCALING.is_dir():
        pytest.skip("results/scaling/ is not in this checkout")
    ids = []
    for path in sorted(SCALING.glob("*.json.gz")):
        record = json.loads(gzip.decompress(path.read_bytes()))["record"]
        if keep(record["spec"]):
            change(record)
            data = {"format": "dustcampaign-run-record", "format_version": 1, "sha256": json_digest(record),
                    "record": record}
            (root / name / "runs").mkdir(parents=True, exist_ok=True)
            (root / name / "runs" / path.name).write_bytes(gzip.compress(json.dumps(data).encode()))
            ids.append(record["run_id"])
    return ids


def section(root: Path, name: str) -> dict:
    return campaign_section(root, name, root / "report", root, samples=5)


def test_one_orientation_per_set_is_singular(tmp_path):
    records_of(tmp_path, "one", lambda s: s["n_grains"] == 150 and s["orientation_seed"] == 0)
    assert "**1 orientation per set**" in section(tmp_path, "one")["markdown"]


def test_a_run_without_a_final_ns_is_left_out_and_named(tmp_path):
    first, runs = [], {}

    def no_ns(record):
        key = (record["spec"]["n_grains"], record["spec"]["velocity"], record["spec"]["damping_ratio"])
        runs[key] = runs.get(key, 0) + 1
        if not first:
            first.append((record["run_id"], key))
            record["summary"]["final_Ns"] = None  # a record keeps a non-finite value as null

    records_of(tmp_path, "odd", lambda s: s["n_grains"] == 150 and s["orientation_seed"] < 3, no_ns)
    ((run_id, _),) = first
    out = section(tmp_path, "odd")
    assert out["problems"] == [f"campaign odd: run {run_id} left out: its final_Ns is not a number"]
    sets = {(s["n_grains"], s["velocity"], s["damping_ratio"]): s["runs"] for s in out["data"]["sets"]}
    # its orientation is then missing from its set, and so held back from every set: two orientations each
    assert sets.keys() == runs.keys() and set(sets.values()) == {2} and set(runs.values()) == {3}
    assert "nan" not in json.dumps(out["data"]["sets"]).lower()


def test_a_fig11_line_that_never_falls_to_half_says_so(tmp_path):
    def first_10_ns(record):
        n = sum(t <= 10e-9 for t in record["thermo"]["Time"])
        record["thermo"] = {k: v[:n] for k, v in record["thermo"].items()}

    records_of(tmp_path, "short", lambda s: s["n_grains"] == 150 and s["orientation_seed"] == 0, first_10_ns)
    markdown = section(tmp_path, "short")["markdown"]
    fig11 = markdown[markdown.index("### Fig. 11"):].split("\n### ")[0]
    # panel (b) (20 m/s, A_orig, every N) has N = 150; (a) and (c) are of N = 2500, which nothing here stands in for
    lines = [line for line in fig11.splitlines() if line.startswith("| b ")]
    assert lines and all("| not within the run |" in line for line in lines), lines
    assert not any("nan" in line for line in lines)


def _fig6_step_verdicts(out: dict) -> list[str]:
    return [s["verdict"] for s in out["data"]["statements"]
            if s["where"] == "Sect. 3.2, Fig. 6" and "no step the wrong way" in s["claim"]]


def test_one_orientation_per_set_judges_no_step_of_fig6(tmp_path):
    # one orientation: a set's standard error is none, so a step the wrong way cannot be told from the scatter
    records_of(tmp_path, "one", lambda s: s["n_grains"] in (150, 300) and s["orientation_seed"] == 0)
    one = _fig6_step_verdicts(section(tmp_path, "one"))
    assert one and set(one) == {"not compared"}
    # two orientations of the same sets: every step is judged
    records_of(tmp_path, "two", lambda s: s["n_grains"] in (150, 300) and s["orientation_seed"] < 2)
    two = _fig6_step_verdicts(section(tmp_path, "two"))
    assert len(two) == len(one) and set(two) <= {"holds", "**does not hold**"}
