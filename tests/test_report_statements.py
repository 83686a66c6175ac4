"""The report's verdict lines on the paper's statements, against numbers worked out here from the run records
alone (gzip, json, numpy; no package code but the verdict rule under test): Sect. 3.1's largest fragment at the
end and at 2 and 3 us, Fig. 6's counts of fragmenting sets and its orderings, the collapse at alpha = 0, the
inputs of Sect. 2.2-2.3; the rule that sorts a difference into material and only detectable; and a small
campaign, which must say what it could not compare instead of filling the paper's panels from one set.
"""

from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import numpy as np
import pytest

from dustcampaign.report import paper_report
from dustcampaign.report.paper_report import campaign_section, write_report
from dustcampaign.report.statements import AGREES, DETECTABLE, DIFFERS, number_verdict
from dustcampaign.store.integrity import json_digest

RESULTS = Path(__file__).resolve().parents[1] / "results"
REPORT_JSON = RESULTS / "report" / "report.json"


def _records(campaign: str) -> list[dict]:
    return [json.loads(gzip.decompress(p.read_bytes()))["record"]
            for p in sorted((RESULTS / campaign / "runs").glob("*.json.gz"))]


def _at(record: dict, key: str, t_us: float | None) -> float:
    """`key` of the record's frames at the first frame at least t_us after the first (its last if none), or the
    summary's final value (t_us None)."""
    if t_us is None:
        return float(record["summary"][{"X": "final_X", "Ns": "final_Ns", "N1": "N1"}[key]])
    times, values = record["series"]["time"], record["series"][key]
    for time, value in zip(times, values, strict=True):
        if (time - times[0]) * 1e6 >= t_us - 1e-6:
            return float(value)
    return float(values[-1])


def _sets(records: list[dict], key: str, t_us: float | None) -> dict[tuple, tuple[float, float]]:
    """(N, v, A) -> (mean, standard error of the mean) of `key` over the set's runs."""
    values: dict[tuple, list[float]] = {}
    for r in records:
        s = r["spec"]
        values.setdefault((s["n_grains"], s["velocity"], s["damping_ratio"]), []).append(_at(r, key, t_us))
    return {k: (float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(len(v)))) for k, v in values.items()}


@pytest.fixture(scope="module")
def paper():
    if not REPORT_JSON.is_file() or not (RESULTS / "paper" / "runs").is_dir():
        pytest.skip("no committed paper report and records")
    data = json.loads(REPORT_JSON.read_text())
    section = next(c for c in data["campaigns"] if c["campaign"] == "paper")
    return section, _records("paper")


# ---------------------------------------------------------------------------
# the rule
# ---------------------------------------------------------------------------
def test_the_rule_splits_detectable_from_material():
    assert number_verdict(1.0, 0.1, 1.15) == AGREES  # 1.5 errors
    assert number_verdict(1.0, 0.001, 1.04) == DETECTABLE  # 40 errors, but 3.8 % of the paper's
    assert number_verdict(1.0, 0.001, 1.06) == DIFFERS  # 5.7 %
    assert number_verdict(459.28, 0.004, 460.86, accuracy=4.597) == DETECTABLE  # E_fin within 1 % of E
    assert number_verdict(0.688, 0.017, (0.6, 0.7)) == AGREES  # inside the paper's range
    assert number_verdict(0.917, 0.024, 0.8) == DIFFERS  # beta: 4.9 errors and 14.6 %
    assert number_verdict(0.626, None, 0.63, rounding=0.005) == AGREES  # within the paper's last digit
    assert number_verdict(91.92, None, 92.0, rounding=0.05) == DETECTABLE


# ---------------------------------------------------------------------------
# the committed report's new statements against the records
# ---------------------------------------------------------------------------
def test_section31_is_the_largest_fragment_of_the_records(paper):
    section, records = paper
    found = section["section31"]
    for v, paper_value in ((10.0, 0.48), (30.0, 0.034)):
        runs = [r for r in records if (r["spec"]["n_grains"], r["spec"]["velocity"], r["spec"]["damping_ratio"])
                == (3750, v, 1.0)]
        assert found[f"{v:g}"]["runs"] == len(runs) == 10 and found[f"{v:g}"]["paper"] == paper_value
        for when, t_us in (("end", None), ("2 us", 2.0), ("3 us", 3.0)):
            share = np.array([_at(r, "N1", t_us) / 7500.0 for r in runs])
            assert found[f"{v:g}"][when]["mean"] == pytest.approx(share.mean(), abs=1e-12), (v, when)
            assert found[f"{v:g}"][when]["se"] == pytest.approx(share.std(ddof=1) / math.sqrt(10), rel=1e-9)
    # the numbers the study found: kept at the end, ejected at the snapshots' 3 us
    assert found["10"]["end"]["mean"] == pytest.approx(0.892, abs=5e-4)
    assert found["10"]["3 us"]["mean"] == pytest.approx(0.482, abs=5e-4)
    assert found["30"]["end"]["mean"] == pytest.approx(0.126, abs=5e-4)
    verdicts = {(s["where"], s["claim"][:20]): s["verdict"] for s in section["statements"]
                if s["where"].startswith("Sect. 3.1,")}
    assert verdicts[("Sect. 3.1, at the end of the runs", "N = 3750, 10 m/s, A_")] == DIFFERS
    assert verdicts[("Sect. 3.1, read at 3 us", "N = 3750, 10 m/s, A_")] == AGREES
    assert verdicts[("Sect. 3.1, read at 2 us", "N = 3750, 30 m/s, A_")] == AGREES
    assert verdicts[("Sect. 3.1, read at 3 us", "N = 3750, 30 m/s, A_")] == DIFFERS


def test_fig6_counts_and_orderings_are_those_of_the_records(paper):
    section, records = paper
    data = section["fig6_statements"]
    for label, t_us in (("end", None), ("2", 2.0), ("3", 3.0)):
        sets = _sets(records, "X", t_us)
        for a in (0.5, 0.75, 1.0):
            of_a = [m for (n, v, aa), m in sets.items() if aa == a]
            want = {"sets": len(of_a), "fragmenting": sum(x < 0.15 for x, _ in of_a),
                    "surely": sum(x + 2 * se < 0.15 for x, se in of_a),
                    "possibly": sum(x - 2 * se < 0.15 for x, se in of_a)}
            assert data["fragmenting"][label][str(a)] == want, (label, a)
    # the numbers: 7 of 15 at every A at the end; 15 of 15 at 0.5 A_orig at 2 and 3 us
    assert [data["fragmenting"]["end"][a]["fragmenting"] for a in ("0.5", "0.75", "1.0")] == [7, 7, 7]
    assert [data["fragmenting"][t]["0.5"]["fragmenting"] for t in ("2", "3")] == [15, 15]
    assert [data["fragmenting"][t]["1.0"]["fragmenting"] for t in ("2", "3")] == [9, 6]
    # steps: more fragmentation (N_s up, X down) with v up, N down, A down
    for quantity in ("Ns", "X"):
        sets = _sets(records, quantity, None)
        for along, grows in (("velocity", 1), ("n_grains", -1), ("damping_ratio", -1)):
            axis = {"n_grains": 0, "velocity": 1, "damping_ratio": 2}[along]
            direction = grows if quantity == "Ns" else -grows
            steps = in_order = reversed_ = 0
            for key, (y, se) in sets.items():
                later = sorted(k for k in sets if all(k[i] == key[i] for i in range(3) if i != axis)
                               and k[axis] > key[axis])
                if later:
                    y2, se2 = sets[later[0]]
                    steps += 1
                    in_order += direction * (y2 - y) > 0
                    reversed_ += direction * (y2 - y) < -2 * math.hypot(se, se2)
            assert data["steps"][along][quantity] == {"steps": steps, "in_order": in_order, "reversed": reversed_}
    verdicts = [s["verdict"] for s in section["statements"] if s["where"].startswith("Sect. 3.2, Fig. 6")]
    assert verdicts == ["holds", "holds", "holds", "holds", "**does not hold**", "holds", "holds"]


def test_fig6_no_collapse_is_the_collapse_quality_at_alpha_zero(paper):
    from test_paper_report import _points, _quality, second_table

    section, _ = paper
    frame = second_table(RESULTS / "paper")
    curves = _points(frame, "Ns")
    collapse = section["fig6_statements"]["collapse"]
    assert collapse["S_alpha0"] == pytest.approx(_quality(curves, 0.0, 0.0, True), rel=1e-6)
    assert collapse["S_alpha_paper"] == pytest.approx(_quality(curves, 2.0 / 3.0, 0.0, True), rel=1e-6)
    assert collapse["S_alpha0"] > 10 * collapse["S_alpha_paper"] and collapse["holds"]


def test_inputs_are_the_papers_formulas(paper):
    section, records = paper
    mat = records[0]["spec"]["material"]
    lines = {s["claim"]: s for s in section["statements"] if s["where"] == "Sect. 2.2-2.3"}
    radius = mat["grain_radius"] * (1250 / 0.28) ** (1 / 3) * 1e6
    assert lines["aggregate radius R at N = 1250"]["ours"] == f"{radius:.2f} um" == "12.51 um"
    mass = 4 / 3 * math.pi * mat["grain_radius"] ** 3 * mat["density"]
    assert lines["grain mass m"]["ours"] == f"{mass * 1e15:.2f}e-15 kg"
    # E_sep = N E_break, E_break of Eq. 14 with the measured Y; the paper's 171.6 fJ is of its 2506 contacts
    modulus = mat["youngs_modulus"] / (1 - mat["poisson_ratio"] ** 2)
    e_break = 12 / 5 * 1.5 ** (2 / 3) * math.pi ** (5 / 3) * (mat["surface_energy"] ** 5 * mat["grain_radius"] ** 4
                                                               / modulus ** 2) ** (1 / 3)
    assert lines["E_sep at N = 2500 (ours: N_c = N contacts, Sect. 2.3)"]["ours"] == f"{2500 * e_break * 1e15:.1f} fJ"
    assert lines["E_sep at N = 2500 (ours: N_c = N contacts, Sect. 2.3)"]["verdict"] == DETECTABLE


def test_committed_report_lists_material_apart_from_detectable(paper):
    section, _ = paper
    text = (RESULTS / "REPORT.md").read_text().split("## Campaign `paper`")[1].split("\n## Campaign `")[0]
    material = text.split("#### Material differences")[1].split("#### Only detectable")[0]
    detectable = text.split("#### Only detectable")[1].split("## ")[0]
    # Table 1's f_n at A_orig: 1.1 % off, 4.6 errors: detectable only; t_s: 35 % off: material
    assert "Table 1, A = 1 A_orig, f_n:" in detectable and "Table 1, A = 1 A_orig, f_n:" not in material
    assert "Table 1, A = 1 A_orig, t_s:" in material
    assert "Table 1, A = 1 A_orig, E_fin:" in detectable  # within the paper's 1 %
    assert len(section["differences"]) == material.count("\n- ")
    assert "within 5 % of the paper's value" in text


# ---------------------------------------------------------------------------
# a small campaign
# ---------------------------------------------------------------------------
def _small_campaign(root: Path) -> None:
    """Orientations 0 and 1 of N = 150 and 300 of results/scaling, as campaign `small`."""
    for path in sorted((RESULTS / "scaling" / "runs").glob("*.json.gz")):
        record = json.loads(gzip.decompress(path.read_bytes()))["record"]
        if record["spec"]["n_grains"] in (150, 300) and record["spec"]["orientation_seed"] < 2:
            record["campaign"] = "small"
            data = {"format": "dustcampaign-run-record", "format_version": 1, "sha256": json_digest(record),
                    "record": record}
            (root / "small" / "runs").mkdir(parents=True, exist_ok=True)
            (root / "small" / "runs" / path.name).write_bytes(gzip.compress(json.dumps(data).encode()))


def test_a_small_campaign_says_what_it_could_not_compare(tmp_path, monkeypatch):
    if not (RESULTS / "scaling" / "runs").is_dir():
        pytest.skip("results/scaling/ is not in this checkout")
    _small_campaign(tmp_path)
    section = campaign_section(tmp_path, "small", tmp_path / "report", tmp_path, samples=4)
    text = section["markdown"]
    # no set near N = 1250: Figs. 9-10 (a) and (b) and Table 1 are not filled from N = 300
    for panel in ("a", "b"):
        assert f"({panel}) N = 1250, v = 20 m/s" in text.split("### Fig. 9")[1].split("### Fig. 10")[0]
    assert "N = 300, v = 20 m/s, A = 0.5 A_orig (stands in)" not in text
    assert "| a | N = 300" not in text and "| b | N = 300" not in text
    assert "Not compared: this campaign has no set at v = 20 m/s with N within 10 % of 1250" in text
    uncompared = section["data"]["not_compared"]
    assert {"N_s(t) of N = 1250, v = 20 m/s, A = 0.5 A_orig", "N_s(t) of N = 1250, v = 20 m/s, A = 1 A_orig",
            "the power per channel of N = 1250, v = 20 m/s, A = 0.5 A_orig",
            "the energy balance at 2 us of N = 1250, 20 m/s"} <= set(uncompared)
    assert "nothing found beyond our error" not in text
    assert "#### Not compared" in text
    assert f"of the paper's statements compared, {len(uncompared)} not." in text
    # a pip install has no tests or make targets: the report names none
    monkeypatch.setattr(paper_report, "_source_checkout", lambda: None)
    write_report(tmp_path, tmp_path / "REPORT.md", 4, [section], ["small"], 0.0)
    whole = (tmp_path / "REPORT.md").read_text()
    assert "make " not in whole and "tests/" not in whole
    assert "the paper's own sizes (N = 1250, 2500, 3750) have not been run" in whole
