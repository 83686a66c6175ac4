"""The decks take their vocabulary from Python: no template types the name of an energy column, a thermo
variable or an optional keyword's default, and the rendered decks list them in channels.py's order."""

from __future__ import annotations

import re

from dustcampaign.channels import ENERGY_COLUMNS, FRAME_COLUMNS, POTENTIAL, SPRING, WORK_CHANNELS
from dustcampaign.engine.decks import render_deck
from dustcampaign.model.contact_model import THERMO_VARIABLES, contact_params
from dustcampaign.model.materials import SILICA
from dustcampaign.paths import TEMPLATE_DIR
from dustcampaign.testing import run_spec
from dustcampaign.workflow.runner import deck_parameters

TEMPLATES = {path.name: path.read_text() for path in TEMPLATE_DIR.glob("*.j2")}


def test_no_template_types_an_energy_column():
    assert len(TEMPLATES) == 5
    for name, text in TEMPLATES.items():
        for column in ENERGY_COLUMNS:
            assert not re.search(rf"\b{column.engine}\b", text), f"{name} types {column.engine}"
            assert column.per_atom not in text, f"{name} types {column.per_atom}"
        assert not re.search(r"f_dust_energy\[\d", text), name


def _grain_scene(contact: dict) -> str:
    grain = {"pos": [0.0, 0.0, 0.0], "vel": [0.0, 0.0, 0.0], "omega": [0.0, 0.0, 0.0], "dynamic": True, "driven": False}
    return render_deck("grain_scene.j2", {"contact": contact, "radius": 1e-6, "density": 2000.0, "box": [-1e-5, 1e-5] * 3,
                                          "skin": 1e-7, "grains": [grain, grain], "dt": 5e-11, "steps": 10,
                                          "thermo_every": 1})


def test_energy_computes_follow_the_channels_order():
    lines = _grain_scene(contact_params(SILICA)).splitlines()
    reduce = next(line for line in lines if line.startswith("compute         dust_ch"))
    assert reduce.split()[5:] == [f"f_dust_energy[{k}]" for k in range(1, 8)]  # 7 columns, 1..7
    assert reduce.split()[5:] == [c.per_atom for c in ENERGY_COLUMNS]
    for k, column in enumerate(ENERGY_COLUMNS, start=1):
        assert f"variable        {column.engine} equal c_dust_ch[{k}]" in lines
    assert "variable        e_total equal v_e_kin+v_e_rot+v_e_pot-(v_w_fn+v_w_fs+v_w_tr+v_w_ts+v_w_tt)" in lines
    thermo = next(line for line in lines if line.startswith("thermo_style"))
    assert thermo.split()[3:3 + len(THERMO_VARIABLES)] == [
        "v_e_kin", "v_e_rot", "v_e_pot", "v_w_fn", "v_w_fs", "v_w_tr", "v_w_ts", "v_w_tt", "v_e_spring", "v_e_total"]
    assert (POTENTIAL.engine, SPRING.engine) == ("e_pot", "e_spring") and len(WORK_CHANNELS) == 5


def test_optional_keywords_written_only_off_their_default():
    default = _grain_scene(contact_params(SILICA))
    assert "sliding_stiffness" not in default and "rolling_twisting_friction" not in default
    changed = _grain_scene(contact_params(SILICA, sliding_stiffness="critical", twisting_stiffness_factor=0.5))
    assert "sliding_stiffness critical &" in changed and "twisting_stiffness_factor 0.5 &" in changed
    assert "twisting_stiffness lubkin" not in changed


def test_collision_deck_banks_and_dumps_the_channels_columns():
    spec = run_spec()
    numerics = spec.numerics.model_copy(update={"remove_departed": True})
    lines = render_deck("collision.lmp.j2", deck_parameters(spec.model_copy(update={"numerics": numerics}), 40)).splitlines()
    for k, column in enumerate(ENERGY_COLUMNS, start=8):  # compute dust/fragments: 7 numbers, then the columns
        assert f"variable        {column.engine}_departing equal c_dust_fragments[{k}]" in lines
        assert f"variable        {column.engine}_left equal ${{{column.engine}_left}}+${{{column.engine}_departing}}" in lines
    dump = lines[next(i for i, line in enumerate(lines) if line.startswith("dump            frames")) + 1]
    assert dump.split() == ["f_dust_energy[1]", "f_dust_energy[2]", "f_dust_energy[3]", "f_dust_energy[4]",
                            "f_dust_energy[5]", "f_dust_energy[6]"]  # the spring energy is not dumped
    assert dump.split() == [c.per_atom for c in FRAME_COLUMNS]
