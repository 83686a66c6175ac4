"""The contact law's sub-models as units (native/dust_submodels.h), checked without LIGGGHTS.

- A reading is its law plus one table row: tests/native/noop_rolling.cpp defines a no-op rolling law
  and its row, runs the kernel with it on a block of random contacts, and must reproduce the stock
  `off` reading exactly while leaving sliding and twisting as the default reading has them.
- The energy columns have one order, in one header: the engine prints it (`--dust-channels`) and it
  must be the order of `dustcampaign.channels`, which the decks take (tests/test_decks.py).
- The deck's keywords are the engine's table (`--dust-keywords`): contact_params writes exactly them, and
  the user's schemas (the sweep's, a material file's) take their choices, defaults and ranges.
- The history layout is computed from the units' sizes: no hand-numbered slot enum and no literal
  channel count is left in native/.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from dustcampaign.channels import ENERGY_COLUMNS
from dustcampaign.engine.launch import engine_path

ROOT = Path(__file__).resolve().parents[1]
NATIVE = ROOT / "native"
PROGRAM = Path(__file__).resolve().parent / "native" / "noop_rolling.cpp"


@pytest.fixture(scope="module")
def noop_results(tmp_path_factory) -> dict[str, float]:
    compiler = shutil.which("g++") or shutil.which("c++")
    if compiler is None:
        pytest.skip("no C++ compiler")
    binary = tmp_path_factory.mktemp("noop") / "noop_rolling"
    subprocess.run([compiler, "-O2", "-std=c++11", "-fopenmp-simd", "-ffp-contract=off", f"-I{NATIVE}",
                    str(PROGRAM), "-o", str(binary)], check=True, capture_output=True, text=True)
    out = subprocess.run([str(binary)], check=True, capture_output=True, text=True).stdout
    return {name: float(value) for name, value in (line.split() for line in out.splitlines())}


def test_noop_rolling_reading_is_exactly_the_off_reading(noop_results):
    for name in ("f_i", "t_i", "t_j", "history", "channels"):
        assert noop_results[f"noop_vs_off_{name}"] == 0.0, name
    assert noop_results["noop_t_roll"] == 0.0


def test_noop_rolling_reading_leaves_sliding_and_twisting_alone(noop_results):
    assert noop_results["noop_vs_static_f_i"] == 0.0
    assert noop_results["noop_vs_static_sliding_history"] == 0.0
    assert noop_results["noop_vs_static_twisting_history"] == 0.0
    # and rolling does act in that block with the default reading: silica's rolling yield torque is
    # 4 pi gamma r xi_yield = 1.53e-15 N m (Eq. 11), reached by the random springs
    assert noop_results["static_vs_off_t_i"] == pytest.approx(4 * 3.141592653589793 * 0.05 * 0.76e-6 * 3.2e-9, rel=0.05)


def test_history_layout_from_unit_sizes(noop_results):
    # normal 1 (last damping force), sliding 9, rolling 6, twisting 2 (native/README.md "Contact history")
    assert noop_results["history_slots"] == 1 + 9 + 6 + 2


def test_native_has_no_hand_numbered_slots_or_channel_count():
    sources = {path.name: path.read_text() for path in NATIVE.glob("*.[ch]*") if path.suffix in (".h", ".cpp")}
    for name, text in sources.items():
        assert "enum Slot" not in text, name
        assert not re.search(r'"0",\s*"0",\s*"0"', text), f"{name}: a typed-out list of zeros"
        # an array of seven, or a count compared with or set to seven
        assert not re.search(r"\b(double|int)\s+\w+\[\s*7\s*\]|(cols|COLUMNS|columns)\s*(!=|==|=)\s*7\b", text), \
            f"{name}: a literal 7 for the channel count"


@pytest.mark.engine
def test_engine_channel_order_is_the_python_order():
    out = subprocess.run([str(engine_path()), "--dust-channels"], check=True, capture_output=True, text=True)
    assert json.loads(out.stdout) == [column.engine for column in ENERGY_COLUMNS]


# ---- the deck's vocabulary: the engine's table of sub-models (--dust-keywords) against contact_params ----

def engine_keywords() -> dict[str, dict]:
    out = subprocess.run([str(engine_path()), "--dust-keywords"], check=True, capture_output=True, text=True)
    table = json.loads(out.stdout)
    return {k["name"]: {**k, "sub_model": sub["sub_model"]} for sub in table for k in sub["keywords"]}


@pytest.mark.engine
def test_contact_params_writes_exactly_the_engines_keywords():
    """Every keyword of the engine's table is one contact_params writes (the benchmark-only diagnostics
    aside), and nothing else: a keyword added to the C++ table only, or to Python only, fails here."""
    from dustcampaign.model.contact_model import contact_params
    from dustcampaign.model.materials import SILICA

    engine = {name for name, k in engine_keywords().items() if not k["sub_model"].startswith("diagnostics")}
    written = set(contact_params(SILICA, spring_damping=1e-10))
    assert written == engine, f"engine only: {sorted(engine - written)}; Python only: {sorted(written - engine)}"


# The user's key of each engine keyword and the schema that checks it: the one check of a value before the
# engine's own (contact_params checks nothing). A sweep's numerics, its axes (A = damping_ratio x A_orig) or
# a material file; spring_damping [s] is spring_damping_ratio x A, so the two have one range.
USER_KEYS = {
    "youngs_modulus": ("material", "youngs_modulus"), "poisson_ratio": ("material", "poisson_ratio"),
    "surface_energy": ("material", "surface_energy"), "rolling_yield_length": ("material", "rolling_yield_length"),
    "damping_a": ("axes", "damping_ratio"), "youngs_modulus_factor": ("numerics", "youngs_modulus_factor"),
    "spring_damping": ("numerics", "spring_damping_ratio"), "friction": ("numerics", "friction"),
    **{name: ("numerics", name) for name in ("rolling_twisting_friction", "spring_reset", "sliding_stiffness",
                                              "sliding_stiffness_factor", "twisting_stiffness",
                                              "twisting_stiffness_factor", "tangential_youngs_factor", "kinetic_reg")},
}
# where the user's schema refuses a value the engine takes, and why
STRICTER = {"surface_energy": "a dust material is adhesive (the elastic scenes of contact_check pass 0 to contact_params)"}
# the sweep's defaults that are the paper's reading rather than the engine's default
READING_DEFAULTS = {"youngs_modulus_factor": 0.5}


def _accepted(schema: str, key: str, value) -> bool:
    """Whether the user's schema takes `value` for `key` (the rest at silica's or the defaults)."""
    from dataclasses import asdict

    from pydantic import ValidationError

    from dustcampaign.model.materials import SILICA, MaterialFile
    from dustcampaign.workflow.sweep import Axes, Numerics

    value = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else value
    data = {"material": {**asdict(SILICA), key: value}, "axes": {"n_grains": [10], "velocity": [1.0], key: [value]},
            "numerics": {key: value}}[schema]
    model = {"material": MaterialFile, "axes": Axes, "numerics": Numerics}[schema]
    try:
        model.model_validate(data)
    except ValidationError:
        return False
    return True


def _user_default(schema: str, key: str):
    from dustcampaign.model.materials import SILICA
    from dustcampaign.workflow.sweep import Axes, Numerics

    if schema == "material":
        return getattr(SILICA, key)
    return (Numerics.model_fields[key].default if schema == "numerics" else Axes.model_fields[key].default[0])


@pytest.mark.engine
def test_user_schemas_take_the_engines_choices_defaults_and_ranges():
    """The sweep schema and the material file take exactly the engine's choices, in its order, and refuse
    a value at the boundary of the engine's range exactly when the engine does (STRICTER aside); the
    defaults of contact_params and of the sweep are the engine's (READING_DEFAULTS aside)."""
    import inspect
    import typing

    from dustcampaign.model import contact_model
    from dustcampaign.workflow.sweep import Numerics

    keywords = {name: k for name, k in engine_keywords().items()
                if not k["sub_model"].startswith("diagnostics") and k["kind"] != "switch"}
    assert set(keywords) == set(USER_KEYS), f"engine keywords without a user key: {sorted(set(keywords) - set(USER_KEYS))}"
    signature = inspect.signature(contact_model.contact_params).parameters
    checked = 0
    for name, k in keywords.items():
        schema, key = USER_KEYS[name]
        if name in signature and k["default"] is not None:
            assert signature[name].default == k["default"], f"{name}: contact_params default {signature[name].default!r}"
        if k["default"] is not None:
            assert _user_default(schema, key) == READING_DEFAULTS.get(name, k["default"]), f"{key}: default"
        if k["kind"] == "choice":
            assert typing.get_args(Numerics.model_fields[key].annotation) == tuple(k["choices"]), key
            assert contact_model.KEYWORD_CHOICES[name] == tuple(k["choices"]), name
            assert not _accepted(schema, key, "sticky")
            checked += 1
            continue
        bounds = k["range"]
        assert _accepted(schema, key, _user_default(schema, key)), f"{key}: its default is refused"
        for end, included, outside in (("min", bounds["min_included"], -1.0), ("max", bounds["max_included"], 1.0)):
            if bounds[end] is None:
                continue
            expected = included and name not in STRICTER
            assert _accepted(schema, key, bounds[end]) == expected, f"{key} = {bounds[end]}: schema {not expected}"
            assert not _accepted(schema, key, bounds[end] + outside), f"{key} = {bounds[end] + outside} taken"
        checked += 1
    assert checked == len(USER_KEYS) == 16
