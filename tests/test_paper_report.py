"""`campaign report` (paper_report.build_report) against a second route: the run records read straight from
their .json.gz files with gzip, json and pandas, E/E_sep from the spec's material by the paper's formulas,
and the collapse-quality fit and its bootstrap written out again here, without the package's records reader,
results table or scaling code. The report's alpha, beta (and their bootstrap errors), X and N_s per set and
Table 1 cells must be those numbers; every figure it lists must be a non-blank PNG.
"""

from __future__ import annotations

import gzip
import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread
from scipy.optimize import minimize_scalar

from dustcampaign.report.paper_report import build_report
from dustcampaign.report.paper_values import PAPER_TABLE1
from dustcampaign.store.integrity import json_digest

RESULTS = Path(__file__).resolve().parent.parent / "results"
SCALING = RESULTS / "scaling" / "runs"
SAMPLES = 6
SET = ["n", "np", "v", "a"]  # np: the projectile's grains (n for equal sizes)


# ---------------------------------------------------------------------------
# the second route
# ---------------------------------------------------------------------------
def _read(path: Path) -> dict:
    return json.loads(gzip.decompress(path.read_bytes()))["record"]


def second_table(campaign_dir: Path) -> pd.DataFrame:
    """One row per record: set, seed, final X and N_s, E/E_sep = (pi/3) r^3 rho v^2 / E_break (Eqs. 13-15,
    N_c = N, E_break with the measured Y), in the order (N, N_p, v, A, b, seed, dt). Two sizes: E of the reduced
    mass, N_mu (pi/3) r^3 rho v^2 with N_mu = 2 N_t N_p / (N_t + N_p), over the E_sep of the mean size
    (N_t + N_p) / 2, so E/E_sep is the equal sizes' times 4 N_t N_p / (N_t + N_p)^2."""
    rows = []
    for path in sorted((campaign_dir / "runs").glob("*.json.gz")):
        rec = _read(path)
        spec, mat, summ = rec["spec"], rec["spec"]["material"], rec["summary"]
        modulus = mat["youngs_modulus"] / (1.0 - mat["poisson_ratio"] ** 2)
        k = 12.0 / 5.0 * 1.5 ** (2.0 / 3.0) * math.pi ** (5.0 / 3.0)
        e_break = k * (mat["surface_energy"] ** 5 * mat["grain_radius"] ** 4 / modulus ** 2) ** (1.0 / 3.0)
        e_grain = math.pi / 3.0 * mat["grain_radius"] ** 3 * mat["density"] * spec["velocity"] ** 2
        n, n_p = spec["n_grains"], spec.get("projectile_grains", spec["n_grains"])
        rows.append({"run_id": rec["run_id"], "n": n, "np": n_p, "v": spec["velocity"], "a": spec["damping_ratio"],
                     "b": spec["impact_parameter"], "seed": spec["orientation_seed"],
                     "dt": spec["numerics"]["timestep"], "e": e_grain / e_break * 4 * n * n_p / (n + n_p) ** 2,
                     "Ns": summ["final_Ns"],
                     "X": summ["final_X"], "table1": summ["table1"],
                     "cpu_s": rec["timing"].get("engine_cpu_time"), "wall_s": rec["timing"].get("wall_time"),
                     "frames": list(zip(rec["series"]["time"], rec["series"]["Ns"], strict=True))})
    frame = pd.DataFrame(rows)
    # the report's part: the seeds that every set has (a next orientation under way is held back)
    common = set.intersection(*(set(g) for _, g in frame.groupby(SET)["seed"]))
    frame = frame[frame.seed.isin(common)]
    return frame.sort_values([*SET, "b", "seed", "dt"]).reset_index(drop=True)


def _points(frame: pd.DataFrame, q: str) -> list[tuple]:
    """[(n + np, a, log e sorted, mean, sigma)] per curve (n, np, a): sigma = max(std/sqrt(k), 1/(n + np)); n + np
    is 2N for equal sizes, the N of N^alpha (N_t + N_p for two sizes)."""
    curves = []
    for (n, n_p, a), c in frame.groupby(["n", "np", "a"], sort=True):
        xs, ys, ss = [], [], []
        for e, g in sorted(c.groupby("e"), key=lambda item: item[0]):
            vals = g[q].to_numpy(dtype=float)
            sd = vals.std(ddof=1) if len(vals) > 1 else 0.0
            xs.append(math.log(e))
            ys.append(vals.mean())
            ss.append(max(sd / math.sqrt(len(vals)), 1.0 / (n + n_p)))
        curves.append((n + n_p, a, np.array(xs), np.array(ys), np.array(ss)))
    return curves


def _quality(curves, alpha, beta, by_a) -> float:
    shifted = [(c[1] if by_a else 0.0, c[2] - alpha * math.log(c[0]) - beta * math.log(c[1]), c[3], c[4])
               for c in curves]
    num = tot = poss = 0.0
    for i, (sp, xp, yp, ep) in enumerate(shifted):
        for sq, xq, yq, eq in shifted[i + 1:]:
            if sp != sq or len(xp) < 2 or len(xq) < 2:
                continue
            poss += min(xp[-1] - xp[0], xq[-1] - xq[0])
            lo, hi = max(xp[0], xq[0]), min(xp[-1], xq[-1])
            if hi <= lo:
                continue
            u = np.linspace(lo, hi, 33)
            chi = (np.interp(u, xp, yp) - np.interp(u, xq, yq)) ** 2 / (np.interp(u, xp, ep ** 2)
                                                                        + np.interp(u, xq, eq ** 2))
            num += (hi - lo) * chi.mean()
            tot += hi - lo
    return num / tot if tot > 0 and tot >= 0.3 * poss else math.inf


def _argmin(f, lo, hi, step) -> float | None:
    grid = np.arange(lo, hi + 0.5 * step, step)
    vals = np.array([f(x) for x in grid])
    if not np.isfinite(vals).any():
        return None
    k = int(np.argmin(np.where(np.isfinite(vals), vals, np.inf)))
    left, right = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = minimize_scalar(f, bounds=(left, right), method="bounded", options={"xatol": 1e-4})
    return float(res.x) if res.fun <= vals[k] else float(grid[k])


def _alpha(frame, q="Ns"):
    c = _points(frame, q)
    return _argmin(lambda x: _quality(c, x, 0.0, True), 0.0, 1.5, 0.02)


def _beta(frame, alpha=None, q="Ns"):
    alpha = _alpha(frame, q) if alpha is None else alpha
    c = _points(frame, q)
    return None if alpha is None else _argmin(lambda x: _quality(c, alpha, x, False), -1.0, 3.0, 0.04)


def _bootstrap(frame: pd.DataFrame, fit, samples: int) -> dict:
    """fit(frame): value, bootstrap std and 16-84 % interval; the bootstrap draws the orientation seeds
    (sorted) with replacement and takes every run of each drawn seed, with draws from default_rng(0)."""
    seeds = np.array(sorted(frame["seed"].unique()))
    rng = np.random.default_rng(0)
    boot = []
    for _ in range(samples):
        drawn = rng.choice(seeds, size=len(seeds), replace=True)
        value = fit(pd.concat([frame[frame.seed == seed] for seed in drawn]))
        if value is not None:
            boot.append(value)
    return {"value": fit(frame), "stderr": float(np.std(boot, ddof=1)),
            "interval": [float(v) for v in np.percentile(boot, [16, 84])]}


def second_fit(frame: pd.DataFrame, samples: int) -> dict:
    """alpha, beta (alpha refitted), beta at 2/3, each bootstrapped afresh (_bootstrap)."""
    return {name: _bootstrap(frame, fit, samples)
            for name, fit in (("alpha", _alpha), ("beta", _beta),
                              ("beta_at_paper_alpha", lambda f: _beta(f, 2.0 / 3.0)))}


def second_fit_x_and_sizes(frame: pd.DataFrame, samples: int) -> dict:
    """alpha and beta at 2/3 of X; beta at 2/3 of N_s for each N alone."""
    return {"X": {"alpha": _bootstrap(frame, lambda f: _alpha(f, "X"), samples),
                  "beta_at_paper_alpha": _bootstrap(frame, lambda f: _beta(f, 2.0 / 3.0, "X"), samples)},
            "sizes": {int(n): _bootstrap(part, lambda f: _beta(f, 2.0 / 3.0), samples)
                      for n, part in frame.groupby("n")}}


# ---------------------------------------------------------------------------
# a small records directory: part of results/scaling, and a "paper" campaign of four relabelled records
# ---------------------------------------------------------------------------
def _write(path: Path, record: dict) -> None:
    data = {"format": "dustcampaign-run-record", "format_version": 1, "sha256": json_digest(record), "record": record}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(gzip.compress(json.dumps(data).encode()))


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    if not SCALING.is_dir():
        pytest.skip("results/scaling/ is not in this checkout")
    root = tmp_path_factory.mktemp("records")
    for path in sorted(SCALING.glob("*.json.gz")):
        spec = _read(path)["spec"]
        # orientations 0-2 of N = 150 and 300, and orientation 3 of one set: a next part under way
        next_part = spec["orientation_seed"] == 3 and (spec["n_grains"], spec["velocity"]) == (150, 5.0)
        if spec["n_grains"] in (150, 300) and (spec["orientation_seed"] < 3 or next_part):
            (root / "scaling" / "runs").mkdir(parents=True, exist_ok=True)
            shutil.copy(path, root / "scaling" / "runs" / path.name)
        if spec["n_grains"] == 1200 and spec["velocity"] == 20.0 and spec["orientation_seed"] < 2:
            rec = _read(path)
            rec["spec"]["n_grains"], rec["campaign"] = 1250, "paper"
            _write(root / "paper" / "runs" / path.name, rec)
    out = build_report(root, root / "REPORT.md", samples=SAMPLES, jobs=1)
    return root, out, json.loads(out["json"].read_text())


def test_campaigns_in_order_and_design_named(report):
    root, out, data = report
    assert [c["campaign"] for c in data["campaigns"]] == ["paper", "scaling"]
    text = out["output"].read_text()
    assert text.index("## Campaign `paper`") < text.index("## Campaign `scaling`")
    assert data["campaigns"][1]["design"]["orientations_per_set"] == [3]
    held_back = len(list((root / "scaling" / "runs").glob("*.json.gz"))) - data["campaigns"][1]["design"]["runs"]
    assert data["campaigns"][1]["design"]["held_back"] == held_back > 0  # orientation 3 of one (N, v) only
    assert "of orientation(s) 3, which not every set has yet" in text
    assert data["campaigns"][0]["design"]["orientations_per_set"] == [2]
    assert "3 orientations per set" in text and "2 orientations per set" in text
    # the paper campaign lacks Fig. 9c's set (N = 3750 at 10 m/s) and Fig. 11's N = 2500: said, not failed
    assert "(c) N = 3750, v = 10 m/s, A = 1 A_orig: no runs in this campaign" in text
    assert "not in this campaign" in text.split("### Fig. 11")[1].split("###")[0]
    assert "Figs. 2-5" in text


def test_fit_agrees_with_the_second_route(report):
    root, out, data = report
    scaling = data["campaigns"][1]
    frame = second_table(root / "scaling")
    ours = second_fit(frame, SAMPLES)
    for name in ("alpha", "beta", "beta_at_paper_alpha"):
        fit = scaling["fit"][name]
        assert fit["value"] == pytest.approx(ours[name]["value"], abs=1e-9), name
        assert fit["stderr"] == pytest.approx(ours[name]["stderr"], abs=1e-9), name
        assert fit["interval"] == pytest.approx(ours[name]["interval"], abs=1e-9), name
        assert 0.0 < fit["stderr"] < 1.0
    text = out["output"].read_text()
    alpha = scaling["fit"]["alpha"]
    assert f"{alpha['value']:.3f} ± {alpha['stderr']:.3f}" in text
    # Fig. 8a's X fitted alike, and beta of each size alone
    more = second_fit_x_and_sizes(frame, SAMPLES)
    assert set(scaling["beta_per_size"]) == {str(n) for n in more["sizes"]} == {"150", "300"}
    for fit, ref in [*((scaling["fit_X"][k], more["X"][k]) for k in ("alpha", "beta_at_paper_alpha")),
                     *((scaling["beta_per_size"][str(n)], more["sizes"][n]) for n in more["sizes"])]:
        for key in ("value", "stderr", "interval"):
            assert fit[key] == pytest.approx(ref[key], abs=1e-9), key
    assert "#### The same fit of X (Fig. 8a)" in text and "#### beta at each size" in text
    # one size only: the paper campaign's fit is not determined, and the report says so
    assert "fit" not in data["campaigns"][0] or not data["campaigns"][0]["fit"]


def test_sets_agree_with_the_second_route(report):
    root, out, data = report
    frame = second_table(root / "scaling")
    means = frame.groupby(SET, sort=True)[["Ns", "X"]].mean().reset_index()
    sets = data["campaigns"][1]["sets"]
    assert len(sets) == len(means) == 20
    for row, ref in zip(sets, means.itertuples(), strict=True):
        assert (row["n_grains"], row["velocity"], row["damping_ratio"]) == (ref.n, ref.v, ref.a)
        assert row["runs"] == 3
        assert row["Ns"] == pytest.approx(ref.Ns, abs=1e-12)
        assert row["X"] == pytest.approx(ref.X, abs=1e-12)
        assert row["E_over_Esep"] == pytest.approx(frame[(frame.n == ref.n) & (frame.v == ref.v)]["e"].iloc[0],
                                                   rel=1e-12)
    text = out["output"].read_text()
    first = sets[0]
    assert f"{first['Ns']:.3f} ± {first['Ns_se']:.3f}" in text


def test_table1_cells_are_the_records_means(report):
    root, out, data = report
    frame = second_table(root / "paper")
    cells = data["campaigns"][0]["table1"]
    assert {c["damping_ratio"] for c in cells} == {0.5, 1.0}
    assert len(cells) == 2 * len(PAPER_TABLE1[1.0])
    key = {"W_f_n_pJ": "f_n", "W_f_s_pJ": "f_s", "W_t_r_pJ": "t_r", "W_t_s_pJ": "t_s", "W_t_t_pJ": "t_t",
           "collision_energy_pJ": None, "E_kin_pJ": "E_kin", "E_rot_pJ": "E_rot", "E_diss_pJ": "E_diss",
           "E_fin_pJ": "E_fin"}
    for cell in cells:
        runs = frame[frame.a == cell["damping_ratio"]]
        assert cell["runs"] == len(runs) == 2
        assert cell["paper_pJ"] == PAPER_TABLE1[cell["damping_ratio"]][cell["quantity"]]
        if key[cell["quantity"]] is None:  # E of Eq. 13 for N = 1250 at 20 m/s
            assert cell["ours_pJ"] == pytest.approx(459.69, rel=2e-4)
            continue
        values = np.array([t[key[cell["quantity"]]] for t in runs["table1"]]) * 1e12
        assert cell["ours_pJ"] == pytest.approx(values.mean(), rel=1e-12)
        assert cell["ours_se_pJ"] == pytest.approx(values.std(ddof=1) / np.sqrt(len(values)), rel=1e-9)
        # the difference's error: our mean's and that of the paper's mean of 10 runs scattering as ours
        sd = values.std(ddof=1)
        z = (values.mean() - cell["paper_pJ"]) / np.sqrt(sd**2 / len(values) + sd**2 / 10)
        assert cell["z"] == pytest.approx(z, rel=1e-9)
        assert cell["differs"] == (abs(z) > 2)
    text = out["output"].read_text()
    assert "### Table 1" in text and "paper [pJ]" in text


def test_every_listed_figure_is_a_nonblank_png(report):
    root, out, data = report
    text = out["output"].read_text()
    links = re.findall(r"\]\(([^)]+\.png)\)", text)
    assert len(links) >= 12
    for link in links:
        path = out["output"].parent / link
        assert path.is_file(), link
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        image = imread(path)
        assert image.shape[0] > 200 and image.shape[1] > 200
        assert float(image[..., :3].std()) > 0.02, link  # not blank


def test_committed_report_matches_its_records():
    """The committed results/REPORT.md: per-set N_s, X and the point values of alpha and beta are those of
    the second route on the committed records (the bootstrap errors: the test above, on a subset)."""
    path = RESULTS / "report" / "report.json"
    if not path.is_file():
        pytest.skip("no committed report")
    data = json.loads(path.read_text())
    for campaign in data["campaigns"]:
        frame = second_table(RESULTS / campaign["campaign"])
        assert campaign["design"]["runs"] == len(frame)
        means = frame.groupby(SET, sort=True)[["Ns", "X"]].mean().reset_index()
        for row, ref in zip(campaign["sets"], means.itertuples(), strict=True):
            assert (row["n_grains"], row["velocity"], row["damping_ratio"]) == (ref.n, ref.v, ref.a)
            assert row.get("projectile_grains", row["n_grains"]) == ref.np  # two sizes: each N_p its own set
            assert row["Ns"] == pytest.approx(ref.Ns, abs=1e-12)
            assert row["X"] == pytest.approx(ref.X, abs=1e-12)
        # what each orientation cost here: engine CPU time, or wall time where some record lacks it
        measure = "cpu_s" if frame["cpu_s"].notna().all() else "wall_s"
        hours = frame.groupby("seed")[measure].sum() / 3600.0
        cost = campaign["reading"]["cost"]
        assert cost["measure"] == {"cpu_s": "engine_cpu_time", "wall_s": "wall_time"}[measure]
        assert cost["core_hours_per_orientation"] == pytest.approx({str(s): h for s, h in hours.items()}, rel=1e-12)
        if campaign.get("fit", {}).get("alpha"):
            alpha = _alpha(frame)
            assert campaign["fit"]["alpha"]["value"] == pytest.approx(alpha, abs=1e-9)
            jackknife = campaign["fit"]["alpha"].get("jackknife")
            if jackknife:  # alpha without each orientation, by the second route, and the jackknife's error
                without = [_alpha(frame[frame.seed != seed]) for seed in jackknife["left_out"]]
                assert jackknife["values"] == pytest.approx(without, abs=1e-9)
                k = len(without)
                assert jackknife["stderr"] == pytest.approx(np.sqrt((k - 1) / k * np.var(without) * k), rel=1e-9)
            if "beta" in campaign["fit"]:
                assert campaign["fit"]["beta"]["value"] == pytest.approx(_beta(frame, alpha), abs=1e-9)
        for label, row in campaign.get("exponents_by_time", {}).items():  # N_s read at t instead of the end
            if label != "end of the run":
                t = float(label)  # the first frame at or after t; a run that ended before keeps its last
                at_t = frame.assign(Ns=[next((ns for time, ns in f if (time - f[0][0]) * 1e6 >= t - 1e-6), f[-1][1])
                                        for f in frame["frames"]])
            else:
                at_t = frame
            assert row["alpha"] == pytest.approx(_alpha(at_t), abs=1e-9), label
            assert row["beta_at_paper_alpha"] == pytest.approx(_beta(at_t, 2.0 / 3.0), abs=1e-9), label
            assert row["mean_Ns"] == pytest.approx(at_t["Ns"].mean(), abs=1e-12), label
        if "fit_X" in campaign:  # point values; the bootstrap errors: the fixture test above
            assert campaign["fit_X"]["alpha"]["value"] == pytest.approx(_alpha(frame, "X"), abs=1e-9)
            assert campaign["fit_X"]["beta_at_paper_alpha"]["value"] == pytest.approx(
                _beta(frame, 2.0 / 3.0, "X"), abs=1e-9)
            for n, part in frame.groupby("n"):
                assert campaign["beta_per_size"][str(int(n))]["value"] == pytest.approx(
                    _beta(part, 2.0 / 3.0), abs=1e-9)


def test_fig11_counts_the_kinetic_energy_of_the_deleted_grains():
    """Once the deck deletes departed grains (n_left > 0) the thermo's e_kin leaves them out (here 30 % of
    E_kin); Fig. 11 takes the frames' E_kin, which keeps them at their last state, from then on."""
    from dustcampaign.report.fig11 import _kinetic_series

    t = np.round(np.arange(0.0, 2.01e-6, 1e-7), 12)
    every_grain = 1e-12 * np.exp(-t / 1e-6)
    gone = t > 1e-6 + 1e-15
    frames = np.round(np.arange(0.0, 2.01e-6, 5e-7), 12)
    record = {"run_id": "r", "thermo": {"Time": t.tolist(), "e_kin": np.where(gone, 0.7, 1.0) * every_grain,
                                        "n_left": np.where(gone, 5.0, 0.0)},
              "series": {"time": frames.tolist(), "E_kin": (1e-12 * np.exp(-frames / 1e-6)).tolist()}}
    series = _kinetic_series([record])["r"]
    np.testing.assert_allclose(series["time"], np.concatenate([t[~gone], frames[frames > 1e-6 + 1e-15]]))
    np.testing.assert_allclose(series["E_kin"], 1e-12 * np.exp(-series["time"] / 1e-6), rtol=1e-12)
    record["thermo"]["n_left"] = np.zeros_like(t)  # nothing deleted: the thermo throughout
    np.testing.assert_array_equal(_kinetic_series([record])["r"]["time"], t)


def test_committed_fig11_ends_are_the_kinetic_energy_of_every_grain():
    """Fig. 11 of the committed report: E_kin/E at the end of each line is the mean over its runs of the
    records' last frame (every grain, the deleted ones at their last state) over E = N (pi/3) r^3 rho v^2."""
    path = RESULTS / "report" / "report.json"
    paper = next((c for c in json.loads(path.read_text())["campaigns"] if c["campaign"] == "paper"), None) \
        if path.is_file() else None
    if paper is None or "a" not in paper.get("fig11", {}):
        pytest.skip("no committed paper report with Fig. 11a")
    ends = {}
    reported = set(second_table(RESULTS / "paper")["run_id"])  # the report's part (second_table holds back)
    for rec in map(_read, sorted((RESULTS / "paper" / "runs").glob("*.json.gz"))):
        if rec["run_id"] not in reported:
            continue
        spec, mat = rec["spec"], rec["spec"]["material"]
        energy = spec["n_grains"] * math.pi / 3.0 * mat["grain_radius"] ** 3 * mat["density"] * spec["velocity"] ** 2
        key = (spec["n_grains"], spec["velocity"], spec["damping_ratio"])
        ends.setdefault(key, []).append(rec["series"]["E_kin"][-1] / energy)
    fixed = paper["fig11"]["a"]["fixed"]
    lines = paper["fig11"]["a"]["lines"]
    assert len(lines) == 5
    for line in lines:
        mine = ends[(fixed["n_grains"], line["velocity"], fixed["damping_ratio"])]
        assert line["runs"] == len(mine)
        assert line["Ekin_over_E_end"] == pytest.approx(np.mean(mine), rel=2e-5)


def test_core_hours_of_a_small_campaign_are_not_zero():
    from dustcampaign.report.design import core_hours_text

    assert core_hours_text(23.531) == "23.53" and core_hours_text(0.15) == "0.15"
    assert core_hours_text(0.0012) == "0.0012" and core_hours_text(0.049) == "0.049"
