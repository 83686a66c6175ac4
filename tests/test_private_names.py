"""No module of the package uses another's private names (a leading underscore): what one module needs of
another is public there. Every module under src/dustcampaign is read with `ast`, and two forms are looked for:
`from <a dustcampaign module> import _name` (relative or absolute, inside functions too) and `module._name`
where `module` is a dustcampaign module bound by `import dustcampaign.x as module` or `from . import module`.
Dunder names (`__version__`) are public; a module's own private names, and other packages', are not looked at.
"""

from __future__ import annotations

import ast

from test_layers import MODULES, PACKAGE  # dotted name -> source file, of every module of the package


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def _target(module: str, node: ast.ImportFrom) -> str | None:
    """The dustcampaign module or package `node` imports from, or None for another package's."""
    if node.level:
        # a package's __init__ is named by the package (dustcampaign.x), the top one's as dustcampaign.__init__
        is_package = MODULES[module].name == "__init__.py"
        package = module.removesuffix(".__init__").split(".") if is_package else module.split(".")[:-1]
        base = package[: len(package) - node.level + 1]
        return ".".join([*base, *([node.module] if node.module else [])])
    return node.module if (node.module or "").split(".")[0] == PACKAGE else None


def private_uses(module: str, source: str) -> list[str]:
    """Each use in `source` (the code of `module`) of another dustcampaign module's private name, as
    "module:line: what"."""
    tree = ast.parse(source)
    found, bound = [], {}  # bound: a local name -> the dustcampaign module it is
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and (target := _target(module, node)) is not None:
            for alias in node.names:
                if f"{target}.{alias.name}" in MODULES:  # from . import module
                    bound[alias.asname or alias.name] = f"{target}.{alias.name}"
                if _private(alias.name) and f"{target}.{alias.name}" not in MODULES:
                    found.append(f"{module}:{node.lineno}: from {target} import {alias.name}")
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == PACKAGE and alias.asname:
                    bound[alias.asname] = alias.name
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and _private(node.attr) and isinstance(node.value, ast.Name):
            other = bound.get(node.value.id)
            if other is not None and other != module:
                found.append(f"{module}:{node.lineno}: {node.value.id}.{node.attr} ({other})")
    return found


def test_no_module_uses_another_modules_private_names():
    uses = [use for module, path in MODULES.items() for use in private_uses(module, path.read_text())]
    assert not uses, "private names used across modules (make them public, or move them):\n" + "\n".join(uses)


def test_the_scan_sees_both_forms_and_leaves_the_rest_alone():
    """The scan on a made-up module of the report: each private use found, every public or foreign one not."""
    source = (
        "import os\n"
        "import dustcampaign.analysis.summary as summary\n"
        "from ..analysis.summary import _grain_constants, analyze_run\n"
        "from . import figures\n"
        "from .figures import __all__\n"
        "from .text import fmt as _fmt\n"
        "def f():\n"
        "    from .plots import _frame_indices\n"
        "    os._exit(0)\n"
        "    return figures._set_mean_series, summary._interp, figures.campaign_figures, _fmt\n"
    )
    uses = private_uses("dustcampaign.report.paper_report", source)
    assert uses == ["dustcampaign.report.paper_report:3: from dustcampaign.analysis.summary import _grain_constants",
                    "dustcampaign.report.paper_report:8: from dustcampaign.report.plots import _frame_indices",
                    "dustcampaign.report.paper_report:10: figures._set_mean_series (dustcampaign.report.figures)",
                    "dustcampaign.report.paper_report:10: summary._interp (dustcampaign.analysis.summary)"]
