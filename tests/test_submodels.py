"""The contact law's sub-models as units (native/dust_submodels.h), checked without LIGGGHTS.

- A reading is its law plus one table row: tests/native/noop_rolling.cpp defines a no-op rolling law
  and its row, runs the kernel with it on a block of random contacts, and must reproduce the stock
  `off` reading exactly while leaving sliding and twisting as the default reading has them.
- The energy columns have one order, in one header: the engine prints it (`--dust-channels`) and it
  must be the order of `dustcampaign.channels`.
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


@pytest.mark.engine
def test_contact_params_defaults_choices_and_ranges_are_the_engines():
    """Python's defaults, allowed names and accepted ranges of each keyword are the engine's: a value
    on the boundary of the engine's range is refused by contact_params exactly when the engine refuses it."""
    import inspect

    from dustcampaign.errors import DustError
    from dustcampaign.model import contact_model
    from dustcampaign.model.materials import SILICA

    keywords = engine_keywords()
    signature = inspect.signature(contact_model.contact_params).parameters
    choices = {"friction": contact_model.FRICTION_MODES, "rolling_twisting_friction": contact_model.TORQUE_FRICTION_MODES,
               "spring_reset": contact_model.SPRING_RESETS, "sliding_stiffness": contact_model.SLIDING_STIFFNESSES,
               "twisting_stiffness": contact_model.TWISTING_STIFFNESSES}
    for name, allowed in choices.items():
        assert tuple(keywords[name]["choices"]) == allowed, name
    for name, default in contact_model.OPTIONAL_DEFAULTS.items():  # what cm.pair() leaves out of a deck
        assert keywords[name]["default"] == default, name
    checked = 0
    for name, k in keywords.items():
        if name not in signature or k["required"]:
            continue  # set from the material, not a parameter of contact_params
        default = signature[name].default
        if k["default"] is not None:
            assert default == k["default"], f"{name}: Python default {default!r}, engine {k['default']!r}"
        if k["kind"] != "number":
            continue
        low, included = k["range"]["min"], k["range"]["min_included"]
        refused_at_min = False
        try:
            contact_model.contact_params(SILICA, **{name: low})
        except DustError:
            refused_at_min = True
        assert refused_at_min == (not included), f"{name} = {low}: Python refuses {refused_at_min}, engine {not included}"
        with pytest.raises(DustError):
            contact_model.contact_params(SILICA, **{name: low - 1.0})
        checked += 1
    assert checked >= 5  # kinetic_reg, spring_damping, the two stiffness factors, tangential_youngs_factor
