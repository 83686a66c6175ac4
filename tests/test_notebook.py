"""docs/example.ipynb runs on a few committed records (40 of results/scaling and the run of results/paper
whose frames are kept), with nbclient when it is installed, else its code cells as one script; what it
prints is what the package gives by another path (the records read directly, the fit called directly)."""

from __future__ import annotations

import ast
import contextlib
import gzip
import io
import json
import os
import shutil
from pathlib import Path

import pytest

import dustcampaign
from dustcampaign.report.results import records_table
from dustcampaign.report.scaling import fit_scaling
from dustcampaign.store.records import campaign_records

FIGURE_RUN = "5d746148b49c2d38"  # results/paper/frames/<id>.h5
SAMPLES = 20  # bootstrap resamples: few, to stay quick


def _few_records(repo_root: Path, into: Path) -> Path:
    """N = 150 and 300, orientations 0 and 1 of results/scaling (40 runs), and paper's figure run with its frames."""
    runs = into / "scaling" / "runs"
    runs.mkdir(parents=True)
    for path in sorted((repo_root / "results" / "scaling" / "runs").glob("*.json.gz")):
        spec = json.loads(gzip.open(path).read())["record"]["spec"]
        if spec["n_grains"] in (150, 300) and spec["orientation_seed"] in (0, 1):
            shutil.copy(path, runs / path.name)
    (into / "paper" / "runs").mkdir(parents=True)
    (into / "paper" / "frames").mkdir()
    shutil.copy(repo_root / "results" / "paper" / "runs" / f"{FIGURE_RUN}.json.gz", into / "paper" / "runs")
    shutil.copy(repo_root / "results" / "paper" / "frames" / f"{FIGURE_RUN}.h5", into / "paper" / "frames")
    return into


def _cells(repo_root: Path, records: Path, out: Path):
    import nbformat

    nb = nbformat.read(repo_root / "docs" / "example.ipynb", as_version=4)
    parameters = nb.cells[1]
    assert parameters.source.startswith("# where the records are")
    parameters.source = parameters.source.replace('"../results"', repr(str(records))).replace(
        '"example_figures"', repr(str(out))).replace("SAMPLES = 50", f"SAMPLES = {SAMPLES}")
    return nb


def _run_with_nbclient(nb, workdir: Path, monkeypatch) -> dict[str, str]:
    """Execute in a Jupyter kernel; the text each code cell printed or displayed, by the cell's first line."""
    from nbclient import NotebookClient

    package_parent = str(Path(dustcampaign.__file__).parents[1])  # the kernel imports this package
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [package_parent, os.environ.get("PYTHONPATH")])))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": str(workdir)}}).execute()
    texts = {}
    for cell in nb.cells:
        if cell.cell_type == "code":
            parts = [o.get("text", "") if o.output_type == "stream" else o.get("data", {}).get("text/plain", "")
                     for o in cell.outputs]
            texts[cell.source.splitlines()[0]] = "\n".join(parts)
    return texts


def _run_as_script(nb, workdir: Path, monkeypatch) -> dict[str, str]:
    """Each code cell in one namespace; what it printed, and the repr of its last expression."""
    monkeypatch.chdir(workdir)
    namespace: dict = {}
    texts = {}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        tree = ast.parse(cell.source)
        last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(tree, "cell", "exec"), namespace)
            value = eval(compile(ast.Expression(last.value), "cell", "eval"), namespace) if last else None
        texts[cell.source.splitlines()[0]] = printed.getvalue() + ("" if value is None else repr(value))
    return texts


def test_the_example_notebook_runs_on_a_few_records(repo_root, tmp_path, monkeypatch):
    pytest.importorskip("nbformat")
    records = _few_records(repo_root, tmp_path / "records")
    out = tmp_path / "figures"
    nb = _cells(repo_root, records, out)
    try:
        import ipykernel  # noqa: F401
        import nbclient  # noqa: F401
        texts = _run_with_nbclient(nb, tmp_path, monkeypatch)
    except ImportError:
        texts = _run_as_script(nb, tmp_path, monkeypatch)

    loaded, damaged = campaign_records(records, "scaling")
    table = records_table(loaded)
    assert (len(loaded), damaged) == (40, {})
    assert texts["table = campaigns.table(CAMPAIGN)"].startswith("40 runs")
    fits = fit_scaling(table, samples=SAMPLES)
    shown = ast.literal_eval(texts["fits = campaigns.scaling_fit(CAMPAIGN, samples=SAMPLES)"])
    assert shown == {name: f"{fit.value:.3f} ± {fit.stderr:.3f} (S = {fit.quality:.3g})" for name, fit in fits.items()}
    assert {"fig6_vs_E_over_Esep.png", "table1_energy_balance.md", "scaling_fit.md"} <= {p.name for p in out.iterdir()}
    frames = texts['from pathlib import Path']
    assert frames.startswith(f"Run({FIGURE_RUN}: N = 3750, v = 10 m/s") and "7500 grains present" not in frames
    assert "frames; the last at t = " in frames
