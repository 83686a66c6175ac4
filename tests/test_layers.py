"""The package's layers import only downward, and no dustcampaign modules import each other in a cycle.

Every `import` and `from ... import` of every module under src/dustcampaign is read with `ast` (those
inside functions and under TYPE_CHECKING included), resolved to the dustcampaign module it names, and
checked against LAYERS: a module may import its own layer and the layers below it, never one above.
A module in no layer fails the test: a new module must be placed.
"""

from __future__ import annotations

import ast
from pathlib import Path

from dustcampaign.paths import PACKAGE_DIR

PACKAGE = "dustcampaign"

# bottom to top; a subpackage (its name) is one layer, a top-level module is listed by its own name
LAYERS: list[tuple[str, set[str]]] = [
    # exceptions, where files are, input bounds, the names of the energy channels
    ("foundation", {"errors", "paths", "limits", "channels"}),
    ("io", {"io"}),  # file formats: YAML, dumps, thermo, run.h5
    ("model", {"model"}),  # materials and their derived quantities, contact parameters, timestep bounds
    # build and launch liggghts-dust, render the model's parameters into decks, the contact graph of
    # libdustgraph.so, the two-grain checks of the engine against the model, code digests
    ("engine", {"engine"}),
    ("assembly", {"assembly"}),  # aggregates, relaxation, their cache, the collision scene, data files
    ("analysis", {"analysis"}),  # fragments, energy, density, per-run summary
    ("store", {"store"}),  # run store, integrity, locks, records, cached summaries
    ("workflow", {"workflow"}),  # sweep, runner, campaign, cost, executors
    ("report", {"report"}),  # campaign table, scaling fit, plots, figures
    # the command line; the Python interface (api, exposed by the package's __init__); helpers for tests
    ("interface", {"cli", "__main__", "api", "__init__", "testing"}),
]


def _modules() -> dict[str, Path]:
    """Dotted name (dustcampaign.x.y; a package by its own name) -> source file."""
    found = {}
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        parts = [PACKAGE, *path.relative_to(PACKAGE_DIR).with_suffix("").parts]
        if parts[-1] == "__init__" and len(parts) > 2:
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


MODULES = _modules()


def _layer(module: str) -> int:
    first = module.split(".")[1] if "." in module else "__init__"
    for index, (_, members) in enumerate(LAYERS):
        if first in members:
            return index
    raise AssertionError(f"{module} is in no layer: move it into a subpackage, or add it to LAYERS in {__file__}")


def _is_package(module: str) -> bool:
    return MODULES[module].name == "__init__.py"


def _resolve(target: str, names: list[str]) -> set[str]:
    """The dustcampaign modules `from target import names` loads: target.name where that is a module,
    else target itself."""
    hits = {f"{target}.{name}" for name in names if f"{target}.{name}" in MODULES}
    if len(hits) < len(names):
        hits.add(target)  # a module that does not exist is named, and imports_of refuses it
    return hits


def imports_of(module: str) -> set[str]:
    """The dustcampaign modules `module` imports, anywhere in its code."""
    tree = ast.parse(MODULES[module].read_text(), filename=str(MODULES[module]))
    package = module.split(".") if _is_package(module) else module.split(".")[:-1]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.split(".")[0] == PACKAGE}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                assert base, f"{module}: an import above the package"
                target = ".".join([*base, *([node.module] if node.module else [])])
            elif (node.module or "").split(".")[0] == PACKAGE:
                target = node.module
            else:
                continue
            found |= _resolve(target, [alias.name for alias in node.names])
    unknown = {name for name in found if name not in MODULES}
    assert not unknown, f"{module} imports {sorted(unknown)}, which do not exist"
    return found - {module}


GRAPH = {module: imports_of(module) for module in MODULES}


def test_every_module_is_in_a_layer():
    for module in MODULES:
        _layer(module)


def test_layers_import_only_downward():
    upward = [f"{module} ({LAYERS[_layer(module)][0]}) imports {target} ({LAYERS[_layer(target)][0]})"
              for module, targets in GRAPH.items() for target in sorted(targets) if _layer(target) > _layer(module)]
    assert not upward, "upward imports:\n" + "\n".join(upward)


def test_no_import_cycle_between_modules():
    """Depth-first search for a back edge; the first cycle found is named."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(module: str) -> list[str] | None:
        state[module] = 1
        path.append(module)
        for target in sorted(GRAPH[module]):
            if state.get(target) == 1:
                return path[path.index(target):] + [target]
            if target not in state and (cycle := visit(target)):
                return cycle
        path.pop()
        state[module] = 2
        return None

    for module in sorted(GRAPH):
        if module not in state:
            cycle = visit(module)
            assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_checker_sees_relative_imports_at_every_depth():
    assert "dustcampaign.errors" in GRAPH["dustcampaign.assembly.aggregate"]  # from ..errors import
    assert "dustcampaign.assembly.aggregate" in GRAPH["dustcampaign.assembly.cache"]  # from .aggregate import
    assert "dustcampaign.workflow.poolworker" in GRAPH["dustcampaign.workflow.executors"]  # from . import x
    assert "dustcampaign.workflow.campaign" in GRAPH["dustcampaign.cli"]  # inside a function


def test_the_checker_refuses_an_import_of_no_module(tmp_path, monkeypatch):
    import pytest

    path = tmp_path / "moved.py"
    path.write_text("def f():\n    from .materials import SILICA\n")  # model/materials.py, seen from engine/
    monkeypatch.setitem(MODULES, "dustcampaign.engine.moved", path)
    with pytest.raises(AssertionError, match=r"imports \['dustcampaign.engine.materials'\], which do not exist"):
        imports_of("dustcampaign.engine.moved")
