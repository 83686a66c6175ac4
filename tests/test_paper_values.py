"""The paper's numbers in one module (report.paper_values), and its design read from campaigns/paper.yaml: the
design the report holds the `paper` campaign against is the sweep that is run, and both are the paper's."""

from __future__ import annotations

import re
from pathlib import Path

from dustcampaign.paths import PACKAGE_DIR
from dustcampaign.report import paper_values
from dustcampaign.workflow.sweep import load_sweep

# Sect. 2.2-2.3: N = 1250, 2500 and 3750; v = 10-30 m/s "in steps of 5 m/s"; "each simulation is repeated 10
# times"; Sect. 3: the friction parameter A at 0.5, 0.75 and 1 A_orig
PAPER_SECT_2_3 = {"n_grains": [1250, 2500, 3750], "velocity": [10.0, 15.0, 20.0, 25.0, 30.0],
                  "damping_ratio": [0.5, 0.75, 1.0], "orientations": 10}


def test_the_design_is_campaigns_paper_yaml_and_the_papers(repo_root):
    assert paper_values.PAPER_SWEEP_FILE.resolve() == (repo_root / "campaigns" / "paper.yaml").resolve()
    axes = load_sweep(repo_root / "campaigns" / "paper.yaml").axes
    design = paper_values.paper_design()
    assert design == {"n_grains": axes.n_grains, "velocity": axes.velocity, "damping_ratio": axes.damping_ratio,
                      "orientations": len(axes.repeats)}
    assert design == PAPER_SECT_2_3


def test_the_design_follows_the_sweep_file(tmp_path, monkeypatch):
    """An edited sweep file is the design the report uses: nothing restates it."""
    text = (paper_values.PAPER_SWEEP_FILE.read_text()
            .replace("n_grains: [1250, 2500, 3750]", "n_grains: [1250, 2500]").replace("repeats: 10", "repeats: 4"))
    (tmp_path / "paper.yaml").write_text(text)
    monkeypatch.setattr(paper_values, "PAPER_SWEEP_FILE", tmp_path / "paper.yaml")
    paper_values.paper_design.cache_clear()
    try:
        design = paper_values.paper_design()
    finally:
        paper_values.paper_design.cache_clear()
    assert design == {**PAPER_SECT_2_3, "n_grains": [1250, 2500], "orientations": 4}


def test_the_papers_numbers_are_named_in_one_module():
    """Every module-level name PAPER_* or FIG<n>_* of the package is defined in report/paper_values.py."""
    pattern = re.compile(r"^(PAPER|FIG[0-9]+)_\w*\s*=", re.MULTILINE)
    where = {path.relative_to(PACKAGE_DIR).as_posix() for path in PACKAGE_DIR.rglob("*.py")
             if pattern.search(path.read_text())}
    assert where == {"report/paper_values.py"}
    assert Path(paper_values.__file__).name == "paper_values.py"
