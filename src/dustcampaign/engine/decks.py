"""Render LIGGGHTS decks from the Jinja templates in liggghts_templates/.

Only typed numbers, booleans and whitelisted words reach a deck: a string from a sweep
file can never become a LIGGGHTS command (LIGGGHTS has `shell`). No engine runs here.
The templates type no name of an energy column or optional keyword: every template sees the
lists of DECK_VOCABULARY, taken from channels.py and model/contact_model.py.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Mapping
from pathlib import Path

import jinja2

from .. import channels
from ..errors import DustError
from ..model.contact_model import KEYWORD_CHOICES, OPTIONAL_DEFAULTS, THERMO_VARIABLES
from ..paths import TEMPLATE_DIR

# Words a deck may contain that come from user input: enum values and file names we make.
_SAFE_WORD = re.compile(r"^[A-Za-z0-9_.\-/]+$")
ALLOWED_WORDS = frozenset({"on", "off", "yes", "no"}.union(*KEYWORD_CHOICES.values()))

# The names every template sees (Jinja globals), so that none types them:
DECK_VOCABULARY = {
    "energy_columns": channels.ENERGY_COLUMNS,  # fix dust_energy's columns in order: .engine, .per_atom
    "work_channels": channels.WORK_CHANNELS,  # the work channels, whose sum e_total subtracts
    "potential": channels.POTENTIAL,  # the stored elastic + adhesive energy
    "frame_columns": channels.FRAME_COLUMNS,  # the energy columns a collision frame dumps
    "thermo_variables": THERMO_VARIABLES,  # what cm.energy_thermo() prints, each as v_<name>
    "optional_keywords": OPTIONAL_DEFAULTS,  # keyword -> the engine's default; cm.pair() writes it otherwise
}


def _check_value(key: str, value: object) -> None:
    if isinstance(value, bool) or value is None:
        return
    if isinstance(value, int):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise DustError(f"deck parameter '{key}' must be finite, got {value!r}")
        return
    if isinstance(value, Path):
        if not _SAFE_WORD.match(str(value)):
            raise DustError(f"deck parameter '{key}': path {str(value)!r} has characters a deck cannot hold")
        return
    if isinstance(value, str):
        if value not in ALLOWED_WORDS:
            raise DustError(
                f"deck parameter '{key}' = {value!r} is not one of {sorted(ALLOWED_WORDS)}; "
                "only numbers and known words reach a deck"
            )
        return
    if isinstance(value, Mapping):
        for k, v in value.items():
            _check_value(f"{key}.{k}", v)
        return
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_value(f"{key}[{i}]", v)
        return
    raise DustError(f"deck parameter '{key}' has type {type(value).__name__}, which a deck cannot hold")


@functools.lru_cache(maxsize=4)
def _environment(template_dir: Path) -> jinja2.Environment:
    """One Jinja environment per template folder: it caches the compiled templates."""
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(template_dir)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
    )
    env.filters["g"] = lambda x: repr(float(x))  # full precision float in a deck
    env.globals.update(DECK_VOCABULARY)
    return env


def render_deck(template_name: str, params: Mapping[str, object], template_dir: Path = TEMPLATE_DIR) -> str:
    """Render `template_name` with `params` after checking that every value is deck-safe."""
    for key, value in params.items():
        _check_value(key, value)
    try:
        return _environment(template_dir).get_template(template_name).render(**params)
    except jinja2.UndefinedError as exc:
        raise DustError(f"template {template_name}: {exc.message}") from None
    except jinja2.TemplateNotFound:
        raise DustError(f"template {template_name} not found in {template_dir}") from None
