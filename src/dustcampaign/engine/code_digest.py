"""Digests of the code that shapes a result, so that a cache key changes whenever that code does.

A run id covers `run_code_digest()` (with the engine's version, see `campaign.versions`): the
templates of the collision and relaxation decks and every template they import, and the Python
modules that build and relax the aggregates, set up the scene, write the data file and the deck,
and turn the engine's output into run.h5. The aggregates cached in a store are keyed on it too, so
a run with a new id never reuses an aggregate made by older code. A cached summary (summary.json)
covers `analysis_code_digest()`: the modules that compute it from run.h5. The engine's own sources
have `engine_source_digest()`, which names the user cache directory an installed engine is built in.

Each digest is the SHA-256 of the files' names and bytes, the same for a source checkout and an
installed wheel of one commit. It is deliberately coarse: any edit of a listed file (a comment
included) makes the campaigns run again. tests/test_code_digest.py checks that every module a
listed one imports is listed, or named there as shaping no result.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
from pathlib import Path

import jinja2.meta

from ..errors import DustError
from ..paths import NATIVE_SOURCE_DIR, TEMPLATE_DIR

RUN_TEMPLATES = ("collision.lmp.j2", "relax.lmp.j2")
RUN_MODULES = (
    "assembly.aggregate", "assembly.relax", "assembly.cache",  # the aggregate: construction, relaxation, its cache
    "assembly.scene", "assembly.datafile", "workflow.runner",  # the collision set-up and the deck's numbers
    "analysis.settle",  # the early stop's tolerance in grains
    # deck rendering, contact parameters, derived quantities
    "engine.decks", "model.contact_model", "model.materials", "engine.contact_graph", "workflow.sweep",
    "io.dumps", "io.runfile", "channels",  # engine output into run.h5, the names of its energy columns
)
ANALYSIS_MODULES = ("analysis.summary", "analysis.energy", "analysis.fragments", "analysis.mass_transfer",
                    "engine.contact_graph", "io.runfile", "io.dumps", "channels")
PACKAGE = __name__.partition(".")[0]


def module_path(name: str) -> Path:
    """The source file of dustcampaign.<name> (dotted below the package), found without importing it."""
    spec = importlib.util.find_spec(f"{PACKAGE}.{name}")
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        raise DustError(f"{PACKAGE}.{name}: no such module to take the digest of (code_digest.py lists it)")
    return Path(spec.origin)


def module_file(name: str) -> str:
    """The name a module's file has in a digest: its path below the package ("assembly/aggregate.py")."""
    return name.replace(".", "/") + ".py"


def template_closure(names: tuple[str, ...], template_dir: Path = TEMPLATE_DIR) -> list[str]:
    """`names` and every template they import or include, directly or not, sorted."""
    env = jinja2.Environment()  # parsing only: what a template references
    seen: set[str] = set()
    todo = list(names)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        source = (template_dir / name).read_text()
        todo.extend(ref for ref in jinja2.meta.find_referenced_templates(env.parse(source)) if ref)
    return sorted(seen)


def files_digest(files: dict[str, Path]) -> str:
    """SHA-256 (16 hex digits) of the named files' names and bytes."""
    h = hashlib.sha256()
    for name in sorted(files):
        data = files[name].read_bytes()
        h.update(f"{name}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()[:16]


@functools.cache
def run_code_digest() -> str:
    files = {module_file(m): module_path(m) for m in RUN_MODULES}
    files.update({f"templates/{t}": TEMPLATE_DIR / t for t in template_closure(RUN_TEMPLATES)})
    return files_digest(files)


@functools.cache
def analysis_code_digest() -> str:
    return files_digest({module_file(m): module_path(m) for m in ANALYSIS_MODULES})


ENGINE_SOURCE_PATTERNS = ("Makefile", "*.cpp", "*.h")  # what the engine's build reads (and the wheel ships)


def engine_source_digest(source_dir: Path = NATIVE_SOURCE_DIR) -> str:
    """The digest of the engine's sources (native/ of a checkout, or the copy an installed package ships)."""
    return files_digest({p.name: p for pattern in ENGINE_SOURCE_PATTERNS for p in source_dir.glob(pattern)
                         if p.is_file()})
