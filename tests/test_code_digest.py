"""Cache keys cover the code that shapes a result: run ids (and cached aggregates) the templates and
the set-up code, cached summaries the analysis code."""

import ast
import json
import shutil

import pytest

from dustcampaign.assembly import aggregate
from dustcampaign.engine import code_digest
from dustcampaign.engine.code_digest import (
    ANALYSIS_MODULES,
    RUN_MODULES,
    RUN_TEMPLATES,
    module_file,
    module_path,
    template_closure,
)
from dustcampaign.model.materials import SILICA
from dustcampaign.paths import TEMPLATE_DIR
from dustcampaign.store import summaries
from dustcampaign.store.store import Store
from dustcampaign.testing import committed_run
from dustcampaign.workflow.campaign import plan_campaign

# Modules that run-shaping or analysis code imports but that shape no result, and why.
SHAPES_NO_RESULT = {
    "errors": "exception classes",
    "paths": "where files are",
    "engine.launch": "launches the engine; the engine itself is keyed by its version",
    "engine.native": "where the engine is",
    "engine.code_digest": "these digests",
    "workflow.executors": "scheduling",
    "workflow.deadline": "how long a worker may take; a run past it fails, never gives a different result",
    "store.store": "the store's layout and integrity records",
    "store.runlock": "the lock a worker holds on a run, and its host name",
    "io.yamlfile": "reading YAML safely (a bad file is an error, never a different result)",
    "io.atomic": "writes a file whole by a rename; never changes its bytes",
    "limits": "bounds on input",
    "model.timestep_limits": "refuses a timestep; never changes one",
}

SWEEP = """\
name: t
store: store
axes: {n_grains: [12], velocity: [5.0], damping_ratio: [1.0], repeats: 2}
numerics: {duration: 0.4e-6}
"""


def _imported_modules(name: str) -> set[str]:
    """The dustcampaign modules `name` imports (relative imports, at any depth of its code), named as
    code_digest names them (dotted below the package)."""
    tree = ast.parse(module_path(name).read_text())
    package = name.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level >= 1:
            base = package[: len(package) - node.level + 1]
            if node.module:
                found.add(".".join([*base, node.module]))
            else:
                found |= {".".join([*base, alias.name]) for alias in node.names}
    return found


@pytest.mark.parametrize("listed", [RUN_MODULES, ANALYSIS_MODULES], ids=["run", "analysis"])
def test_every_module_the_listed_code_imports_is_listed_or_shapes_no_result(listed):
    for name in listed:
        unlisted = _imported_modules(name) - set(listed) - set(SHAPES_NO_RESULT)
        assert not unlisted, f"{name} imports {sorted(unlisted)}: add them to code_digest.py or SHAPES_NO_RESULT"


def test_the_run_templates_include_what_they_import():
    assert template_closure(RUN_TEMPLATES) == ["collision.lmp.j2", "contact_model.j2", "relax.lmp.j2"]


@pytest.fixture(autouse=True)
def digests_of_the_code_as_it_is():
    """Each digest taken afresh, and forgotten after the test (once monkeypatch has undone its edits)."""
    code_digest.run_code_digest.cache_clear()
    yield
    code_digest.run_code_digest.cache_clear()


@pytest.fixture
def templates(tmp_path, monkeypatch):
    """An editable copy of liggghts_templates/ that the run digest reads."""
    copy = tmp_path / "templates"
    shutil.copytree(TEMPLATE_DIR, copy)
    monkeypatch.setattr(code_digest, "TEMPLATE_DIR", copy)
    return copy


def _run_ids(tmp_path) -> list[str]:
    code_digest.run_code_digest.cache_clear()
    sweep = tmp_path / "t.yaml"
    sweep.write_text(SWEEP)
    return plan_campaign(sweep, need_engine=False).run_ids


@pytest.mark.parametrize("template", ["collision.lmp.j2", "contact_model.j2", "relax.lmp.j2"])
def test_editing_a_template_of_a_run_changes_its_run_id(tmp_path, templates, template):
    before = _run_ids(tmp_path)
    assert len(set(before)) == 2
    assert _run_ids(tmp_path) == before, "the same code gives the same ids"
    deck = templates / template
    deck.write_text(deck.read_text() + "# one more comment\n")
    after = _run_ids(tmp_path)
    assert not set(after) & set(before)


def test_editing_a_template_no_run_uses_keeps_the_run_ids(tmp_path, templates):
    before = _run_ids(tmp_path)
    scene = templates / "grain_scene.j2"
    scene.write_text(scene.read_text() + "# one more comment\n")
    assert _run_ids(tmp_path) == before


def test_editing_the_set_up_code_changes_the_run_id_and_the_aggregates_cache_key(tmp_path, monkeypatch):
    before = _run_ids(tmp_path)
    build = aggregate.build_spec(12, 0.28, 0, SILICA)
    package = tmp_path / "dustcampaign"  # a copy of the package, with assembly/scene.py edited
    shutil.copytree(module_path("assembly.scene").parents[1], package, ignore=shutil.ignore_patterns("__pycache__"))
    (package / "assembly" / "scene.py").write_text((package / "assembly" / "scene.py").read_text() + "# one more comment\n")
    monkeypatch.setattr(code_digest, "module_path", lambda name: package / module_file(name))
    assert not set(_run_ids(tmp_path)) & set(before)
    assert aggregate.spec_hash(aggregate.build_spec(12, 0.28, 0, SILICA)) != aggregate.spec_hash(build)


def test_a_cached_summary_is_computed_again_when_the_analysis_code_changes(tmp_path, monkeypatch):
    store = Store(tmp_path / "store")
    run_id = committed_run(store)
    analysed = []
    real = summaries.analyze_run
    monkeypatch.setattr(summaries, "analyze_run", lambda *a, **k: analysed.append(1) or real(*a, **k))
    first = summaries.run_summary(store, run_id)
    assert summaries.run_summary(store, run_id) == first and len(analysed) == 1, "read from summary.json"
    monkeypatch.setattr(summaries, "analysis_code_digest", lambda: "edited-analysis")
    assert summaries.run_summary(store, run_id) == first and len(analysed) == 2
    kept = json.loads((store.run_dir(run_id) / summaries.SUMMARY_FILE).read_text())
    assert kept["analysis_code"] == "edited-analysis"
