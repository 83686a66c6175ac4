"""Where the project's non-Python parts live: deck templates, the native engine, materials.

Paths only; nothing here runs or reads anything.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
# The package is installed editable (`make setup`); the repository holds the templates and engine.
REPO_ROOT = PACKAGE_DIR.parents[1]
TEMPLATE_DIR = REPO_ROOT / "liggghts_templates"
NATIVE_DIR = REPO_ROOT / "native"
MATERIALS_DIR = REPO_ROOT / "materials"
CAMPAIGNS_DIR = REPO_ROOT / "campaigns"
