"""Read a user's YAML file with yaml.safe_load; every failure is one DustError naming the file.

Reading only: what the data must contain is checked by the caller (materials, sweeps).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from .errors import DustError


def read_yaml(path: Path, kind: str) -> tuple[str, object]:
    """(text, data) of the `kind` file at `path` ('material', 'sweep', ...)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise DustError(f"{path}: cannot read {kind} file ({exc.strerror})") from None
    try:
        return text, yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DustError(f"{path}: not valid YAML ({exc})") from None
