"""fix nve/sphere/dust (native/fix_dust_nve_sphere.h) against LIGGGHTS's own fix nve/sphere, the
reference it must equal bit for bit: the force regression's scene (tests/_force_scene.py, 192
grains in contact, sliding, rolling and twisting) run for 400 steps with each integrator, the final
positions, velocities and spins written with 17 digits and compared as text. Once for the whole
group (the campaigns' decks) and once for half of the grains (the masked loop: the others stay put).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from _force_scene import DT, MATERIAL, SCENE_FILE, contact
from dustcampaign.engine import launch as engine
from dustcampaign.engine.decks import render_deck

pytestmark = pytest.mark.engine

STEPS = 400
STATE = "id x y z vx vy vz omegax omegay omegaz"


def final_state(workdir: Path, integrator: str, group: str | None) -> list[str]:
    """The scene's last frame (one line per grain, by id) integrated by `integrator` over the grains
    of `group` (a `group` command's arguments; none: all)."""
    params = {"data_file": SCENE_FILE, "skin": 0.3 * MATERIAL.grain_radius, "dt": DT, "steps": STEPS,
              "thermo_every": STEPS, "dump_file": Path("final.txt"), "contact": contact("static_elastic", True),
              "builtin": None}
    deck = render_deck("cluster_scene.j2", params)
    integrate = "fix             dust_integrate all nve/sphere/dust"
    assert integrate in deck
    fix = f"fix             dust_integrate all {integrator}"
    if group is not None:
        fix = f"group           movers {group}\nfix             dust_integrate movers {integrator}"
    deck = deck.replace(integrate, fix)
    deck = deck.replace("id x y z\n", f"{STATE}\n").replace('format "%d %.17g %.17g %.17g"',
                                                              'format "%d' + " %.17g" * 9 + '"')
    run = engine.run_deck(deck, workdir, engine=None)
    assert run.ok, engine.first_error(run.log_path)
    lines = (workdir / "final.txt").read_text().splitlines()
    last_frame = max(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))  # at step 0 and STEPS
    assert lines[last_frame].split()[2:] == STATE.split()
    return lines[last_frame + 1:]


@pytest.mark.parametrize("group", [None, "id <= 96"], ids=["all", "half"])
def test_nve_sphere_dust_equals_nve_sphere_bit_for_bit(tmp_path, group):
    ours = final_state(tmp_path / "dust", "nve/sphere/dust", group)
    reference = final_state(tmp_path / "liggghts", "nve/sphere", group)
    assert len(ours) == len(reference) == 192
    assert ours == reference
    initial = final_state(tmp_path / "none", "nve/noforce", "id <= 0")  # nobody moves: the start
    moved = [a != b for a, b in zip(ours, initial, strict=True)]
    assert sum(moved) == (192 if group is None else 96)  # the grains of the group moved, the others not
