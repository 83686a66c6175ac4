"""Where the project's non-Python parts live: deck templates, the native engine's sources, materials.

Installed from a wheel, they are package data beside this file (pyproject.toml maps the repository's
top-level liggghts_templates/, native/, materials/ and campaigns/ into the package); run from a source checkout
(editable install, or PYTHONPATH=src), they are the repository's own folders. Paths only; nothing
here runs or reads a file.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parents[1]  # the checkout, when the package runs from one
# the wheel ships native/ inside the package; a checkout has it at the top level
IN_CHECKOUT = not (PACKAGE_DIR / "native").is_dir()
DATA_ROOT = REPO_ROOT if IN_CHECKOUT else PACKAGE_DIR
TEMPLATE_DIR = DATA_ROOT / "liggghts_templates"
NATIVE_SOURCE_DIR = DATA_ROOT / "native"  # the engine's C++ sources and Makefile
MATERIALS_DIR = DATA_ROOT / "materials"
CAMPAIGNS_DIR = DATA_ROOT / "campaigns"  # the sweep files of the studies (campaigns/paper.yaml: the paper's design)
