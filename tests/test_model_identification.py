"""benchmarks/model_identification.py: the score and ranking of the readings on numbers made up to have known
answers, the cells of the statements on runs made up the same way, the timestep each reading runs at, the
dry run's counting of shared runs, and (engine, slow) the whole script on a tiny scene: real runs scored,
and a second call that runs nothing again."""

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import identification_plan as plan  # noqa: E402
import identification_statements as statements  # noqa: E402
from identification_score import Cell, rank, reading_score, relative  # noqa: E402

from dustcampaign.report.paper_values import PAPER_TABLE1  # noqa: E402


def _cell(value, paper=None, low=None, high=None, role="identify", **kw):
    return Cell("S", "c", role, value, 0.0, paper, low, high, **kw)


def _reading(ratios_met: list[float], timestep_ok: bool, not_run: int = 0, validate: list[float] = ()) -> list[Cell]:
    """Cells with paper value 1 and a bound of 10 %, at the given ratios; a timestep cell met or not."""
    cells = [_cell(r, 1.0, 0.9, 1.1) for r in ratios_met]
    cells += [_cell(r, 1.0, 0.9, 1.1, role="validate") for r in validate]
    cells += [_cell(None, 1.0, 0.9, 1.1) for _ in range(not_run)]
    cells.append(_cell(0.01 if timestep_ok else 0.05, None, -0.02, 0.02, role="numerics"))
    return cells


def test_score_counts_cells_met_and_the_rms_of_log_ratios():
    cells = _reading([1.05, 0.8, 1.0], True, not_run=1, validate=[-2.0])
    cells.append(_cell(7.0))  # not scored: left out of everything
    score = reading_score(cells)
    # met: 1.05, 1.0 and the timestep cell; the 0.8, the negative one and the one not run are not
    assert (score["met"], score["scored"], score["not_run"]) == (3, 6, 1)
    assert (score["met_identify"], score["scored_identify"]) == (2, 4)
    assert (score["met_validate"], score["scored_validate"]) == (0, 1)
    # rms over the 4 cells with a paper value that ran (not the timestep cell): the negative ratio counts 1e-3
    logs = [math.log(1.05), math.log(0.8), 0.0, math.log(1e-3)]
    assert score["rms_log_ratio"] == pytest.approx(math.sqrt(sum(x * x for x in logs) / 4), rel=1e-12)
    assert score["converged_in_dt"] is True


def test_ranking_puts_converged_readings_first_then_cells_met_then_rms():
    scores = {
        "unconverged-but-perfect": reading_score(_reading([1.0] * 5, False)),  # 5 met, not converged
        "four-met": reading_score(_reading([1.0, 1.0, 1.05, 2.0], True)),  # with the timestep cell
        "five-met-far": reading_score(_reading([1.09, 1.09, 0.91, 0.91, 3.0], True)),
        "five-met-near": reading_score(_reading([1.01, 1.0, 1.0, 1.0, 3.0], True)),  # the smaller rms
    }
    assert [scores[n]["met"] for n in scores] == [5, 4, 5, 5]
    assert rank(scores) == ["five-met-near", "five-met-far", "four-met", "unconverged-but-perfect"]


def test_bounds_relative_of_either_sign_and_open_at_zero():
    low, high, text = relative(-200.0, 0.1)
    assert (low, high, text) == (pytest.approx(-220.0), pytest.approx(-180.0), "within 10 %")
    assert _cell(-185.0, -200.0, low, high).met and not _cell(-175.0, -200.0, low, high).met
    assert not _cell(0.0, None, 0.0, None, low_open=True).met and _cell(1e-9, None, 0.0, None, low_open=True).met
    assert _cell(0.0, None, 0.0, 0.0).met  # a closed bound includes its end


def test_jackknife_of_a_mean_is_its_standard_error():
    values = {0: 1.0, 1: 2.0, 2: 4.0, 3: 8.0}
    value, se = statements.jackknife(list(values), lambda seeds: float(np.mean([values[s] for s in seeds])))
    a = np.array(list(values.values()))
    assert value == pytest.approx(3.75) and se == pytest.approx(a.std(ddof=1) / 2.0, rel=1e-12)


def _run(seed: int, damping: float, scale: float, velocity: float = 20.0, final_x: float = 0.5) -> dict:
    """A made-up run of Table 1's scene: the paper's Table 1 (pJ) times `scale`, a N_s series with its
    maximum 0.95 at 2 us and 0.6 at the end, and an X series at 0.1 at 3 us that ends at `final_x`."""
    table1 = {key: PAPER_TABLE1[damping][f"{q}_pJ"] * 1e-12 * scale
              for q, key in statements.TABLE1_SUMMARY_KEY.items()}
    series = {"time": [0.0, 1e-6, 2e-6, 3e-6, 6e-6], "Ns": [0.0, 0.5, 0.95, 0.8, 0.6],
              "N1": [2500, 1500, 100, 200, 300], "X": [0.0, 0.05, 0.05, 0.1, final_x]}
    return {"spec": {"orientation_seed": seed, "damping_ratio": damping, "velocity": velocity, "n_grains": 1250},
            "summary": {"table1": table1, "series": series, "final_X": final_x}}


def test_table1_and_fig10_cells_of_made_up_runs():
    # orientation 0 at 0.9 x the paper, orientation 1 at 1.1 x: means are the paper's at both dampings
    runs = [_run(s, a, k) for s, k in ((0, 0.9), (1, 1.1)) for a in (1.0, 0.5)]
    cells = {(c.name): c for c in statements.table1_cells(runs)}
    f_n = cells["f_n, A_orig [pJ]"]
    assert f_n.value == pytest.approx(-192.83) and f_n.met
    assert f_n.se == pytest.approx(0.1 * 192.83, rel=1e-9)  # two values at -/+ 10 %: sd / sqrt(2) = 10 %
    ratios = {c.name: c for c in statements.fig10_cells(runs)}
    # each orientation scales every channel alike, so every ratio is the paper's with no scatter
    for c in ratios.values():
        assert c.value == pytest.approx(c.paper, rel=1e-12) and c.se == pytest.approx(0.0, abs=1e-12) and c.met
    assert ratios["f_n(0.5 A_orig) / f_n(A_orig)"].paper == pytest.approx(147.11 / 192.83)
    fig9 = {c.name: c for c in statements.fig9_cells(runs)}
    assert fig9["N_s maximum in 1-3.5 us, A_orig"].value == pytest.approx(0.95)
    assert fig9["its time [us], A_orig"].value == pytest.approx(2.0)
    assert fig9["fall after the maximum, A_orig"].value == pytest.approx(0.35)
    assert not fig9["fall at A_orig minus fall at 0.5 A_orig"].met  # equal falls: not larger at A_orig


def test_section31_and_fig6_cells_of_made_up_runs():
    runs = [_run(s, 1.0, 1.0, velocity=10.0) for s in (0, 1)]
    cells = {c.name: c for c in statements.section31_cells(runs)}
    # N_1 / 2N of 2N = 2500: 200 at 3 us, 300 at the end
    assert cells["N_1/2N at 10 m/s, at 3 us"].value == pytest.approx(0.08)
    assert cells["N_1/2N at 10 m/s, at the end"].value == pytest.approx(0.12)
    assert cells["N_1/2N at 30 m/s, at 3 us"].value is None
    # Fig. 6: per damping two sets (10 and 20 m/s); at 0.5 A_orig both fragment, at A_orig one
    fig6 = [_run(s, a, 1.0, velocity=v, final_x=x) for s in (0, 1)
            for a, v, x in ((0.5, 10.0, 0.1), (0.5, 20.0, 0.05), (1.0, 10.0, 0.6), (1.0, 20.0, 0.1))]
    shares = {c.name: c for c in statements.fig6_cells(fig6)}
    assert shares["share of sets at X < 0.15, 0.5 A_orig"].value == 1.0
    assert shares["share of sets at X < 0.15, A_orig"].value == 0.5
    assert shares["share at 0.5 A_orig minus share at A_orig"].value == 0.5
    # read at 3 us every set is at X = 0.1: all fragment, at either damping (shown, not scored)
    at_3us = [shares[f"share of sets at X < 0.15 at 3 us, {a}"] for a in ("0.5 A_orig", "A_orig")]
    assert [c.value for c in at_3us] == [1.0, 1.0] and not any(c.scored for c in at_3us)


def test_each_reading_runs_at_the_largest_timestep_its_springs_allow():
    from dustcampaign.model.timestep_limits import spring_constants
    from dustcampaign.workflow.runner import deck_parameters

    assert plan.candidate_timestep({}) == 50e-12
    assert plan.candidate_timestep(plan.stiffness_keys(5.0, 3.0)) == 50e-12
    # the critical sliding spring's dashpot relaxes in m*/c = 124 ps at A_orig (native/README.md): 25 ps is
    # just above 20 % of it, so the step is 12.5 ps
    spec = plan._spec({**plan.CRITICAL, "timestep": 25e-12})
    k, driven = spring_constants(spec.material_obj(), deck_parameters(spec, 2)["contact"])["sliding"]
    relaxation = driven / (k * spec.damping_a)
    assert relaxation == pytest.approx(124e-12, rel=0.01) and 25e-12 > 0.2 * relaxation > 12.5e-12
    assert plan.candidate_timestep(plan.CRITICAL) == 12.5e-12


def test_dry_run_counts_each_shared_run_once(tmp_path, capsys):
    import model_identification

    model_identification.main(["--dry-run", "--tiny", "--candidates", "default", "--store", str(tmp_path / "s")])
    rows = {line.split()[1]: line.split() for line in capsys.readouterr().out.splitlines()
            if line.startswith("default ")}
    # tiny: 2 orientations; Table 1 is 2 dampings; beta 3 velocities x 3 dampings holds Table 1's 4 runs, and
    # Fig. 6 is beta's runs alone; Fig. 9, Fig. 10 are Table 1's; §3.1's 2 velocities at A_orig (at N = 40
    # beta's runs too); the timestep study 2 dt
    expected = {"table1": (4, 4), "fig9": (4, 0), "fig10": (4, 0), "beta": (18, 14), "fig6": (18, 0),
                "section31": (4, 0), "timestep": (4, 4)}
    assert {k: (int(v[3]), int(v[5])) for k, v in rows.items()} == expected
    assert all(float(rows[k][6]) > 0 for k in ("table1", "beta", "timestep"))


@pytest.mark.engine
@pytest.mark.slow
def test_tiny_identification_scores_real_runs_and_resumes(tmp_path):
    import model_identification

    from dustcampaign.model.materials import resolve_material
    from dustcampaign.store.store import Store

    store, out = tmp_path / "store", tmp_path / "out"
    args = ["--tiny", "--candidates", "default", "--store", str(store), "--workers", "1", "--output", str(out)]
    model_identification.main(args)
    first = json.loads(out.with_suffix(".json").read_text())
    cells = first["readings"]["default"]["cells"]
    assert all(c["value"] is not None for c in cells), [c["name"] for c in cells if c["value"] is None]
    by_name = {c["name"]: c for c in cells}
    # the collision energy of two aggregates of N grains meeting at v: N m v^2 / 4
    m = resolve_material("silica").grain_mass
    energy_pj = plan.TINY_GRAINS * m * 20.0**2 / 4.0 * 1e12
    assert by_name["collision_energy, A_orig [pJ]"]["value"] == pytest.approx(energy_pj, rel=1e-6)
    assert by_name["E_fin, A_orig [pJ]"]["value"] == pytest.approx(energy_pj, rel=0.01)  # the closure
    score = first["readings"]["default"]["score"]
    met = sum(1 for c in cells if (c["low"] is not None or c["high"] is not None)
              and (c["low"] is None or c["value"] >= c["low"]) and (c["high"] is None or c["value"] <= c["high"])
              and not (c["low_open"] and c["value"] == c["low"]))
    assert score["met"] == met and score["scored"] == 39
    runs_before = sorted(Store(store).done_runs())
    model_identification.main(args)  # everything done: nothing runs again, and the table is the same
    assert sorted(Store(store).done_runs()) == runs_before
    assert json.loads(out.with_suffix(".json").read_text())["readings"] == first["readings"]


def test_reading_4_takes_the_grid_point_nearest_the_paper_and_its_jackknife_choices():
    import identification_stiffness as stiffness

    def runs_at(scale_of):  # Table 1's scene, 4 orientations, every channel at `scale` x the paper's
        return {p: [_run(s, a, scale) for s in range(4) for a in (1.0, 0.5)] for p, scale in scale_of.items()}

    coarse = runs_at({p: (1.0 if p == (5.0, 3.0) else 0.6) for p in plan.coarse_grid()})
    refined_points = []

    def refined(points):
        refined_points.extend(points)
        return runs_at({p: (1.02 if p == (7.5, 3.0) else 0.8) for p in points})
    result = stiffness.identify(coarse, refined)
    assert result["coarse_best"] == (5.0, 3.0)
    assert sorted(refined_points) == [(s, t) for s in (3.3, 5.0, 7.5) for t in (2.0, 3.0, 4.5)]
    assert result["identified"] == (7.5, 3.0) and result["jackknife_choices"] == [(7.5, 3.0)] * 4
    # a coarse point without its runs: nothing is chosen yet
    assert "identified" not in stiffness.identify({**coarse, (8.0, 5.0): []}, refined)


def test_a_statement_is_scored_only_on_all_its_runs():
    """Table 1's 8 runs are also 8 of beta's (and Fig. 6's) 60: with only those done, Table 1 is scored and
    Fig. 6 is not run, instead of being read from one set per damping."""
    import model_identification

    table1_runs = [_run(s, a, 1.0) for s in range(4) for a in (1.0, 0.5)]

    class Runs:  # the store as reading_cells sees it: the planned runs of a set and those done
        versions = {"engine": None}

        def planned(self, run_set, candidate):
            return [None] * (8 if run_set.scene == "table1" else 60 if run_set.scene == "beta" else 4)

        def done(self, run_set, candidate, execute=True):
            return table1_runs if run_set.scene in ("table1", "beta") else []

    cells = model_identification.reading_cells(Runs(), "default", {}, 50e-12, set(), "paper")
    by_statement = {}
    for c in cells:
        by_statement.setdefault(c.statement, []).append(c.value)
    assert all(v is not None for v in by_statement["Table 1"])
    assert by_statement["Fig. 6"] and all(v is None for v in by_statement["Fig. 6"])
    assert all(v is None for v in by_statement["§3.1"])


def test_a_record_of_the_same_spec_counts_as_done_whatever_code_made_it(tmp_path, monkeypatch):
    """A run committed as a record by earlier code (another run id) is read, with its summary and series, for
    the planned run of the same spec; a record of another spec is not."""
    import gzip

    import model_identification

    from dustcampaign.io.atomic import gzipped_json
    from dustcampaign.store.integrity import json_digest
    from dustcampaign.store.records import campaign_records

    fixture = Path(__file__).resolve().parent / "data" / "records_two_sizes"
    template = campaign_records(fixture, "tiny_two_sizes")[0][0]
    runs = model_identification.Runs(tmp_path / "store", run=False, workers=None, need_engine=False,
                                     records_dir=tmp_path / "records")
    run_set = model_identification.run_sets({}, 50e-12, "tiny")["table1"][0]
    planned = runs.planned(run_set, "default")
    assert len(planned) >= 2

    def write(run_id: str, spec) -> None:
        record = {**json.loads(json.dumps(template)), "run_id": run_id, "campaign": "id-default-table1-olddigest",
                  "spec": spec.model_dump(mode="json"), "versions": {"code": "0" * 16, "engine": "liggghts-dust-old"}}
        data = {"format": "dustcampaign-run-record", "format_version": 1, "sha256": json_digest(record), "record": record}
        path = tmp_path / "records" / record["campaign"] / "runs" / f"{run_id}.json.gz"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(gzipped_json(data))
        assert gzip.decompress(path.read_bytes())

    first_spec, first_id = planned[0]
    write("0123456789abcdef", first_spec)
    other = first_spec.model_copy(update={"velocity": first_spec.velocity + 1.0})
    write("fedcba9876543210", other)
    done = runs.done(run_set, "default", execute=False)
    assert [r["run_id"] for r in done] == ["0123456789abcdef"] and first_id != "0123456789abcdef"
    assert done[0]["engine"] == "liggghts-dust-old" and runs.engines == {"liggghts-dust-old"}
    assert done[0]["summary"]["series"] == template["series"]
    assert done[0]["summary"]["final_X"] == template["summary"]["final_X"]
    assert runs.is_done(first_spec, first_id) and not runs.is_done(planned[1][0], planned[1][1])

    # running: a set with a run that nothing holds runs (as a whole); once records hold every run, it is not run
    calls = []
    monkeypatch.setattr(model_identification, "run_program_sweep", lambda *a, **k: (calls.append(a[1]), ([], {}))[1])
    runs.run = True
    runs.done(run_set, "default")
    assert calls == [run_set.sweep_name("default")]
    for k, (spec, _) in enumerate(planned[1:], start=1):
        write(f"{k:016x}", spec)
    runs._recorded = None  # read the folder again
    assert len(runs.done(run_set, "default")) == len(planned) and len(calls) == 1


def test_every_committed_identification_record_is_a_planned_run(tmp_path):
    """The records in benchmarks/results/identification_records/ count only for a run the identification still
    plans (same spec): a change to the plan or the protocol that orphans them fails here, not silently."""
    import model_identification

    from dustcampaign.store.records import campaign_records

    folder = BENCHMARKS / "results" / "identification_records"
    if not folder.is_dir():
        pytest.skip("no committed identification records")
    runs = model_identification.Runs(tmp_path / "store", run=False, workers=None, need_engine=False,
                                     records_dir=folder)
    stage = model_identification.stiffness_stage(runs, "paper", execute=False)
    planned = set()
    for name, cand in model_identification.resolve_candidates(list(plan.ALL_CANDIDATES), stage).items():
        for run_sets in model_identification.run_sets(cand["numerics"], cand["timestep"], "paper").values():
            for run_set in run_sets:
                planned.update(model_identification.identity_key(spec) for spec, _ in runs.planned(run_set, name))
    grid = [(plan.coarse_grid(), model_identification.GRID_ORIENTATIONS)]  # reading 4's grid, both stages
    if stage.get("coarse_best"):
        grid.append((plan.refined_grid(stage["coarse_best"]), model_identification.TABLE1_ORIENTATIONS))
    for points, orientations in grid:
        for name, run_set, _ in model_identification.grid_sets(points, orientations, "paper").values():
            planned.update(model_identification.identity_key(spec) for spec, _ in runs.planned(run_set, name))
    recorded = runs.recorded()
    assert recorded, "the folder holds records"
    orphans = [r["run_id"] for key, r in recorded.items() if key not in planned]
    assert not orphans, f"records of no planned run: {orphans}"
    damaged = {name: why for d in folder.iterdir() if d.is_dir() for name, why in campaign_records(folder, d.name)[1].items()}
    assert not damaged, damaged
