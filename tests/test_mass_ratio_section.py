"""The report's section on a campaign of two sizes (report/mass_ratio_section.py, through paper_report's
build_report) on real records: tests/data/records_two_sizes/tiny_two_sizes, a target of 60 grains against
projectiles of 60, 30 and 20 at 0.5, 2, 4 and 15 m/s, A_orig, 2 orientations (24 runs of the sweep beside it).
The outcome map, the target's mass change and the sets are checked against the records' JSON read straight
with gzip and json; the companions of the collapse fit against records relabelled here; the verdict rule on
numbers chosen around its limit."""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dustcampaign.report.mass_ratio import CollapseFit, collapse_onto_equal
from dustcampaign.report.mass_ratio_section import COLLAPSE_FACTOR, collapses, equal_size_companions
from dustcampaign.report.paper_report import build_report
from dustcampaign.report.results import records_table
from dustcampaign.report.scaling import ExponentFit
from dustcampaign.store.integrity import json_digest
from dustcampaign.store.records import campaign_records

FIXTURE = Path(__file__).resolve().parent / "data" / "records_two_sizes"
NAME = "tiny_two_sizes"
SAMPLES = 4


def _raw(campaign_dir: Path) -> pd.DataFrame:
    """One row per record, read with gzip and json only: N_t, N_p, v, seed, class, G / M_t, X, N_s."""
    rows = []
    for path in sorted((campaign_dir / "runs").glob("*.json.gz")):
        rec = json.loads(gzip.decompress(path.read_bytes()))["record"]
        spec, summ = rec["spec"], rec["summary"]
        fate = summ["target_fate"]
        rows.append({"n": spec["n_grains"], "np": spec.get("projectile_grains", spec["n_grains"]),
                     "v": spec["velocity"], "seed": spec["orientation_seed"], "cls": summ["outcome_class"],
                     "gain": (fate["remnant_mass"] - fate["target_mass"]) / fate["target_mass"],
                     "X": summ["final_X"], "Ns": summ["final_Ns"]})
    return pd.DataFrame(rows)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    root = tmp_path_factory.mktemp("records")
    shutil.copytree(FIXTURE / NAME, root / NAME)
    out = build_report(root, root / "REPORT.md", samples=SAMPLES, jobs=1)
    return root, out["output"].read_text(), json.loads(out["json"].read_text())["campaigns"][0]


def test_the_fixture_is_the_sweep_beside_it():
    raw = _raw(FIXTURE / NAME)
    assert len(raw) == 24 and set(raw["np"]) == {60, 30, 20} and set(raw["v"]) == {0.5, 2.0, 4.0, 15.0}
    assert set(raw["seed"]) == {0, 1} and set(raw["n"]) == {60}


def test_sets_keep_each_projectile_apart(report):
    _root, text, data = report
    raw = _raw(FIXTURE / NAME)
    means = raw.groupby(["n", "np", "v"], sort=True)[["Ns", "X"]].mean().reset_index()
    assert data["design"]["sets"] == 12 and data["design"]["projectile_grains"] == [20, 30, 60]
    assert "24 run records, 12 sets (N_t, N_p, v, A)" in text
    assert len(data["sets"]) == len(means) == 12
    for row, ref in zip(data["sets"], means.itertuples(), strict=True):
        assert (row["n_grains"], row["projectile_grains"], row["velocity"]) == (ref.n, ref.np, ref.v)
        assert row["runs"] == 2  # the two orientations, not the 6 runs of three projectiles
        assert row["Ns"] == pytest.approx(ref.Ns, abs=1e-12) and row["X"] == pytest.approx(ref.X, abs=1e-12)
    # the paper's statements on the equal sizes alone: Fig. 6's steps in v are those of the one N_p = 60 line
    steps = data["statements"]
    fig6 = next(s for s in steps if "increasing velocity" in s["claim"])
    assert "N_s 3 of 3" in fig6["ours"]


def _runs_of(raw, cell):
    """The records' runs of one (mass ratio, velocity) cell of the section (projectiles of N_p of 60)."""
    return raw[(raw.np == round(cell["mass_ratio"] * 60)) & (raw.v == cell["velocity"])]


def test_outcome_map_cells_are_the_records_classes(report):
    _root, text, data = report
    raw = _raw(FIXTURE / NAME)
    cells = data["mass_ratio"]["outcome_map"]
    assert len(cells) == 12
    for cell in cells:
        runs = _runs_of(raw, cell)
        counts = runs["cls"].value_counts()
        assert cell["runs"] == len(runs) == 2
        assert cell["majority"] == counts.index[0] and cell["share"] == counts.iloc[0] / len(runs)
        share = f"{cell['majority']} {100 * cell['share']:.0f} % ({counts.iloc[0]}/{len(runs)})"
        assert share in text.split("#### The outcome map")[1].split("####")[0]
    # measured on these records: every projectile sticks at 0.5 m/s and the target is broken at 15 m/s
    by = {(round(c["mass_ratio"] * 60), c["velocity"]): c["majority"] for c in cells}
    assert {by[(n, 0.5)] for n in (20, 30, 60)} == {"sticking"}
    assert {by[(n, 15.0)] for n in (20, 30, 60)} == {"fragmentation"}


def test_mass_change_is_the_records_mean_with_its_error(report):
    _root, _text, data = report
    raw = _raw(FIXTURE / NAME)
    rows = data["mass_ratio"]["mass_change"]
    assert len(rows) == 12
    for row in rows:
        gains = _runs_of(raw, row)["gain"].to_numpy()
        assert row["mass_change"] == pytest.approx(gains.mean(), abs=1e-12)
        assert row["mass_change_se"] == pytest.approx(gains.std(ddof=1) / np.sqrt(2), abs=1e-12)
    sticking = [r for r in rows if r["velocity"] == 0.5]  # the whole projectile on the target: G = N_p / N_t
    assert [r["mass_change"] for r in sticking] == pytest.approx([r["mass_ratio"] for r in sticking], abs=1e-12)


def test_collapse_fits_both_choices_and_says_which_runs_entered(report):
    root, text, data = report
    collapse = data["mass_ratio"]["collapse"]
    table = records_table(campaign_records(root, NAME)[0])
    for size in ("total", "smaller"):
        fit = collapse_onto_equal(table, size=size, samples=SAMPLES)
        assert collapse[size]["alpha"]["value"] == pytest.approx(fit.fit.value, abs=1e-12)
        assert collapse[size]["alpha"]["quality"] == pytest.approx(fit.fit.quality, rel=1e-12)
        ok, limit = collapses(fit, None)
        assert collapse[size]["collapses"] == ok and limit == COLLAPSE_FACTOR
    assert collapse["runs"] == 24 and collapse["companion_runs"] == []
    assert "equal-size runs of another campaign: none: the records folder has no `paper` campaign" in text
    assert "one equal size only (N = 60)" in text
    lines = text.split("The verdict lines:")[1].split("![")[0]
    assert lines.count("N = N_t + N_p: alpha = ") == 1 and lines.count("N = 2 min(N_t, N_p): alpha = ") == 1
    assert ("**collapses**" in lines) or ("**does not collapse**" in lines)


def _relabelled(record: dict, run_id: str, **spec) -> dict:
    rec = json.loads(json.dumps(record))
    rec["run_id"], rec["campaign"] = run_id, "paper"
    for key, value in spec.items():
        if key == "timestep":
            rec["spec"]["numerics"]["timestep"] = value
        else:
            rec["spec"][key] = value
    return rec


def _write(path: Path, record: dict) -> None:
    data = {"format": "dustcampaign-run-record", "format_version": 1, "sha256": json_digest(record), "record": record}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(gzip.compress(json.dumps(data).encode()))


def test_companions_are_other_equal_collisions_of_the_same_settings(tmp_path):
    records, _ = campaign_records(FIXTURE, NAME)
    equal = [r for r in records if "projectile_grains" not in r["spec"]]
    assert len(equal) == 8
    table = records_table(records)
    # the campaign's own equal collisions under other run ids; the same at N = 120 (new collisions); at
    # 0.5 A_orig, of orientation seed 5, of another timestep: not of this campaign's design or settings
    made = {}
    for k, rec in enumerate(equal):
        made[f"{k:016x}"] = _relabelled(rec, f"{k:016x}")
        made[f"{k + 100:016x}"] = _relabelled(rec, f"{k + 100:016x}", n_grains=120)
    made["a" * 16] = _relabelled(equal[0], "a" * 16, n_grains=120, damping_ratio=0.5)
    made["b" * 16] = _relabelled(equal[0], "b" * 16, n_grains=120, orientation_seed=5)
    made["c" * 16] = _relabelled(equal[0], "c" * 16, n_grains=120, timestep=25e-12)
    for run_id, rec in made.items():
        _write(tmp_path / "paper" / "runs" / f"{run_id}.json.gz", rec)
    found, sentence, shared = equal_size_companions(tmp_path, NAME, table, [r["spec"] for r in records], "paper")
    assert sorted(found["run_id"]) == sorted(f"{k + 100:016x}" for k in range(8))
    assert set(found["n_grains"]) == {120} and set(found["damping_ratio"]) == {1.0}
    assert shared == {"shared": 8, "max_Ns_difference": 0.0}
    assert sentence.startswith("8 runs of `paper`, N = 120 at v = 0.5, 2, 4, 15 m/s (8 runs)")
    assert "8 more of its runs are collisions this campaign ran itself" in sentence
    # with a second equal size both choices of N see 2N there, and the fit has the 32 runs
    fits = {size: collapse_onto_equal(pd.concat([table, found]), size=size, samples=0, jackknife=False)
            for size in ("total", "smaller")}
    assert all(f.fit is not None and f.fit.n_curves == 4 for f in fits.values())


def _fit(quality: float, per_ratio: dict[float, float]) -> CollapseFit:
    empty = np.zeros(0)
    fit = ExponentFit("alpha", 0.6, 0.05, (0.55, 0.65), quality, 1.0, 3, empty, empty, empty, empty)
    return CollapseFit("total", fit, 0.05, 2.0 * quality, per_ratio)


def test_the_verdict_rule_at_its_limit():
    # the reference: the equal sizes' own S (here 3), but never below 1
    assert collapses(_fit(5.9, {0.5: 5.0}), 3.0) == (True, 6.0)
    assert collapses(_fit(6.1, {0.5: 5.0}), 3.0) == (False, 6.0)
    assert collapses(_fit(5.0, {0.5: 6.5}), 3.0) == (False, 6.0)  # one mass ratio off the equal curves
    assert collapses(_fit(1.5, {0.5: 1.9}), 0.4) == (True, 2.0)
    assert collapses(_fit(1.5, {0.5: 2.1}), None) == (False, 2.0)
    assert collapses(CollapseFit("smaller", None, float("nan"), 9.0, {}, "no overlap"), 1.0) == (False, 2.0)
