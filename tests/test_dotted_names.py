"""Every dotted name `dustcampaign.x.y` the sources, templates, engine and READMEs give resolves: the module
imports and each further part is an attribute of what precedes it (importlib, getattr)."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOTTED = re.compile(r"\bdustcampaign(?:\.[A-Za-z_][A-Za-z0-9_]*)+")
SUFFIXES = {".py", ".j2", ".md", ".h", ".cpp", ".txt", ".toml", ""}  # "": Makefile


def _files() -> list[Path]:
    folders = [ROOT / "src", ROOT / "liggghts_templates", ROOT / "native", ROOT / "benchmarks"]
    found = [p for folder in folders for p in folder.rglob("*") if p.is_file() and p.suffix in SUFFIXES
             and "build" not in p.relative_to(ROOT).parts and "__pycache__" not in p.parts
             and not p.name.startswith("liggghts-dust") and p.suffix != ".so"]
    readmes = [p for p in ROOT.rglob("README.md") if ".git" not in p.parts]
    return sorted(set(found) | set(readmes) | set((ROOT / "docs").glob("*.md")))


def resolves(name: str) -> bool:
    """Whether `name` (dustcampaign.a.b...) is a module, or a module followed by attributes."""
    parts = name.split(".")
    for split in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:split]))
        except ModuleNotFoundError:
            continue
        for attribute in parts[split:]:
            if not hasattr(obj, attribute):
                return False
            obj = getattr(obj, attribute)
        return True
    return False


def named_where() -> dict[str, list[str]]:
    """Each dotted name -> the files (relative) that give it."""
    names: dict[str, list[str]] = {}
    for path in _files():
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        for name in set(DOTTED.findall(text)):
            names.setdefault(name, []).append(str(path.relative_to(ROOT)))
    return names


def test_the_resolver_tells_a_stale_name():
    assert resolves("dustcampaign.model.contact_model.contact_params")
    assert resolves("dustcampaign.channels.ENERGY_COLUMNS")
    assert not resolves("dustcampaign.contact_model.contact_params")  # the module before the re-layout
    assert not resolves("dustcampaign.model.contact_model.no_such_function")


# names that are not of a module: a file format's tag (assembly/aggregate.py FORMAT, in every aggregate file)
NOT_MODULES = {"dustcampaign.aggregate": ["src/dustcampaign/assembly/aggregate.py"]}

def test_every_dotted_name_resolves():
    names = named_where()
    assert len(names) > 30  # the sources name many of their modules this way
    for name, files in NOT_MODULES.items():
        names[name] = [f for f in names.get(name, []) if f not in files]
    stale = {name: files for name, files in names.items() if files and not resolves(name)}
    assert not stale, "names that do not resolve:\n" + "\n".join(f"{n}  ({', '.join(f)})" for n, f in sorted(stale.items()))
