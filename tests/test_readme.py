"""The README's sweep example: it is a valid sweep, and it marks every default. Each key line says
`(default)` (its value is the schema's default), `(default: X)` (X is the default; its value is not), or
`required`; each is checked against the schema (workflow/sweep.py), so the example and the code agree."""

from __future__ import annotations

import re

import pytest
import yaml
from pydantic import BaseModel

from dustcampaign.workflow.sweep import Sweep, load_sweep

MARK = re.compile(r"\(default(?:: (?P<value>[^;)]*?))?(?:[;,)]| that is)")


def _example(repo_root) -> str:
    text = (repo_root / "README.md").read_text()
    section = text.split("\n## Sweep files\n", 1)[1]
    return section.split("```yaml\n", 1)[1].split("\n```", 1)[0]


def _field(path: list[str]):
    """(the schema's default, whether the key is required) at a dotted key path of Sweep."""
    model = Sweep
    for key in path[:-1]:
        model = model.model_fields[key].annotation
    info = model.model_fields[path[-1]]
    if info.is_required():
        return None, True
    default = info.get_default(call_default_factory=True)
    return (default.model_dump() if isinstance(default, BaseModel) else default), False


def _key_lines(example: str):
    """(key path, the YAML value text, the comment) of every key line, nested keys by indentation."""
    stack: list[tuple[int, str]] = []
    for line in example.splitlines():
        match = re.match(r"^( *)([a-z_]+):(.*)$", line)
        if not match:
            continue
        indent, key, rest = len(match[1]), match[2], match[3]
        value, _, comment = rest.partition("#")
        stack = [(i, k) for i, k in stack if i < indent]
        yield [k for _, k in stack] + [key], value.strip(), comment
        if not value.strip():
            stack.append((indent, key))


def test_the_example_is_a_valid_sweep(repo_root, tmp_path):
    path = tmp_path / "mystudy.yaml"
    path.write_text(_example(repo_root))
    sweep = load_sweep(path)
    assert sweep.numerics.timestep == pytest.approx(100e-12) and sweep.numerics.remove_departed


def _schema_keys(model=Sweep, prefix=()) -> set[tuple[str, ...]]:
    """Every key a sweep may give, nested models' keys under theirs (channels is one value)."""
    keys = set()
    for name, info in model.model_fields.items():
        nested = info.annotation
        if isinstance(nested, type) and issubclass(nested, BaseModel) and name != "channels":
            keys |= _schema_keys(nested, (*prefix, name))
        else:
            keys.add((*prefix, name))
    return keys


def test_the_example_marks_every_default(repo_root):
    checked = 0
    shown = {tuple(path) for path, value, _ in _key_lines(_example(repo_root)) if value}
    assert shown == _schema_keys(), f"keys the example leaves out: {sorted(_schema_keys() - shown)}"
    for path, value, comment in _key_lines(_example(repo_root)):
        if not value:  # a block (axes:, numerics:, early_stop:, cluster:): its keys are checked
            continue
        default, required = _field(path)
        given = yaml.safe_load(value)
        given = given if not isinstance(default, dict) else {**default, **given}
        where = ".".join(path)
        if comment.strip().startswith("required"):
            assert required, f"{where} is said to be required but has a default"
            checked += 1
            continue
        mark = MARK.search(comment)
        assert mark, f"{where}: no (default) mark"
        if mark["value"] is None:
            assert given == default, f"{where}: marked (default), but the default is {default!r}"
        else:
            stated = yaml.safe_load(mark["value"])
            assert stated == default, f"{where}: says default {stated!r}, the schema {default!r}"
            assert given != default, f"{where}: its value is the default; mark it (default)"
        checked += 1
    assert checked == len(shown)
