"""Read a user's YAML file safely; every failure is one DustError naming the file (and line).

Refused before anything is built from it: a file over MAX_YAML_BYTES, a binary or non-UTF-8 file,
more than MAX_YAML_NODES nodes once aliases are expanded (an alias bomb), an alias that refers to
itself, and a key given twice in one mapping. Plain scalars such as 50e-12 or 5e9 are numbers
(YAML 1.2; YAML 1.1 reads them as strings), so that a quoted "50" stays a string.

What the data must contain is the caller's pydantic model (materials, sweeps); `validated` checks
data against it and names the file, each key and its line in the one DustError.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from ..errors import DustError
from ..limits import MAX_YAML_BYTES, MAX_YAML_NODES

_BASE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_MERGE_TAG = "tag:yaml.org,2002:merge"
M = TypeVar("M", bound=BaseModel)


class _Loader(_BASE_LOADER):  # type: ignore[misc, valid-type]
    """The safe loader, with YAML 1.2 floats (no dot or exponent sign needed)."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def read_yaml(path: Path, kind: str) -> tuple[yaml.Node | None, object]:
    """(node, data) of the `kind` file at `path` ('material', 'sweep', ...): the composed node
    (with line marks) and the Python data built from it."""
    return parse_yaml(read_text(Path(path), kind), path, kind)


def parse_yaml(text: str, path: Path, kind: str) -> tuple[yaml.Node | None, object]:
    """read_yaml of `text`, the content of the `kind` file at `path` (which messages name)."""
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None, None
        _check_nodes(node, path)
        return node, loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise DustError(f"{path}:{where}not valid YAML ({problem})") from None
    except RecursionError:
        raise DustError(f"{path}: nested too deeply to be a {kind} file") from None
    finally:
        loader.dispose()


def read_text(path: Path, kind: str) -> str:
    """The text of the `kind` YAML file at `path`; DustError if it cannot be one (too large, binary, not UTF-8)."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_YAML_BYTES + 1)
    except OSError as exc:
        raise DustError(f"{path}: cannot read {kind} file ({exc.strerror})") from None
    if len(raw) > MAX_YAML_BYTES:
        raise DustError(f"{path}: larger than {MAX_YAML_BYTES / 2**20:g} MiB, too large for a {kind} file; "
                        f"give the {kind} YAML file itself")
    if b"\0" in raw:
        raise DustError(f"{path}: a binary file, not a {kind} YAML file (NUL byte at offset {raw.index(0)})")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DustError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
                        f"a {kind} file is YAML text") from None


def _check_nodes(root: yaml.Node, path: Path) -> None:
    """Count the nodes with aliases expanded and look for repeated keys, visiting each node once."""
    expanded: dict[int, int] = {}  # id(node) -> its node count with aliases expanded
    open_nodes: set[int] = set()

    def count(node: yaml.Node) -> int:
        key = id(node)
        if key in expanded:
            return expanded[key]
        if key in open_nodes:
            raise DustError(f"{path}:line {node.start_mark.line + 1}: an alias refers to the node that holds it")
        open_nodes.add(key)
        total = 1
        if isinstance(node, yaml.MappingNode):
            _check_unique_keys(node, path)
            children = [child for pair in node.value for child in pair]
        elif isinstance(node, yaml.SequenceNode):
            children = node.value
        else:
            children = []
        for child in children:
            total += count(child)
            if total > MAX_YAML_NODES:
                raise DustError(f"{path}: more than {MAX_YAML_NODES} values once its aliases are expanded "
                                "(an alias bomb?); write the values out or use fewer aliases")
        open_nodes.discard(key)
        expanded[key] = total
        return total

    count(root)


def _check_unique_keys(node: yaml.MappingNode, path: Path) -> None:
    first_line: dict[tuple[str, str], int] = {}
    for key_node, _ in node.value:
        if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == _MERGE_TAG:
            continue
        line = key_node.start_mark.line + 1
        key = (key_node.tag, key_node.value)
        if key in first_line:
            raise DustError(f"{path}:line {line}: key '{key_node.value}' given twice (first on line "
                            f"{first_line[key]}); keep one")
        first_line[key] = line


# ---------------------------------------------------------------------------
# validation with line numbers (sweeps, materials)
# ---------------------------------------------------------------------------
def key_lines(node: yaml.Node, path: tuple = ()) -> dict[tuple, int]:
    """Map each key path (as pydantic reports it) to its 1-based line in the file."""
    lines: dict[tuple, int] = {}
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key_path = path + (key_node.value,)
            lines[key_path] = key_node.start_mark.line + 1
            lines.update(key_lines(value_node, key_path))
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines[path + (i,)] = item.start_mark.line + 1
            lines.update(key_lines(item, path + (i,)))
    return lines


def _is_union_tag(part: object) -> bool:
    """pydantic names the member of a union it tried ('int', 'constrained-int', 'list[int]') in the
    error's location; that is not a key of the file."""
    return isinstance(part, str) and ("[" in part or part in ("int", "constrained-int"))


def _line_for(loc: tuple, lines: dict[tuple, int]) -> int | None:
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return None


def validated(model: type[M], data: object, source: str | Path, node: yaml.Node | None = None) -> M:
    """`model.model_validate(data)`; its errors become one DustError naming `source` (a file), each
    key and, with the YAML `node` the data came from, the key's line."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        lines = key_lines(node) if node is not None else {}
        messages = []
        for err in exc.errors():
            loc = tuple(p for p in err["loc"] if not _is_union_tag(p))
            key = ".".join(str(p) for p in loc) or "(top level)"
            line = _line_for(loc, lines)
            where = (f":line {line}" if line else ":top level") if node is not None else ""
            msg = str(err["ctx"]["error"]) if err["type"] == "value_error" else err["msg"]
            if err["type"] == "extra_forbidden":
                msg = "unknown key"
            messages.append(f"{source}{where}: key '{key}': {msg}")
        raise DustError("; ".join(dict.fromkeys(messages))) from None
