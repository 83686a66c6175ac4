"""Forces, torques and energy channels of every compiled variant of the contact loop against a
committed reference, on the fixed scene of tests/_force_scene.py (40 steps of 192 grains).

native/pair_gran_dust.cpp compiles its loop per (friction mode, ENERGY, UPDATE). The dumps at step 0
check UPDATE = 0 (setup's recomputation, always with ENERGY = 2 when energy is on), those at steps
20 and 40 UPDATE = 1; the energy settings reach ENERGY = 0 (off), 1 (on, thermo only at the dump
steps: the work columns alone between them) and 2 (on, thermo every step). Every value must match
the reference to 1e-12 of the largest of its kind in that frame (forces, torques, each energy
column), and the energy channels must not change the forces at all. After a change of the physics,
rewrite the reference with tests/data/make_force_reference.py.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from _force_scene import (
    DUMP_EVERY,
    ENERGY_COLUMNS,
    ENERGY_SETTINGS,
    MATERIAL,
    REFERENCE_FILE,
    STEPS,
    VARIANTS,
    contact,
    run_scene,
    run_variant,
)
from dustcampaign.model.contact_model import contact_params

RTOL = 1e-12
GROUPS = {"force": slice(0, 3), "torque": slice(3, 6)}


pytestmark = pytest.mark.engine


@pytest.fixture(scope="module")
def reference():
    with np.load(REFERENCE_FILE) as ref:
        return {key: ref[key] for key in ref.files}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each (variant, energy setting) run once for the module, when first asked for."""
    workdir = tmp_path_factory.mktemp("forces")
    cache: dict[tuple[str, str], dict] = {}

    def get(variant: str, setting: str) -> dict:
        if (variant, setting) not in cache:
            cache[variant, setting] = run_variant(variant, setting, workdir)
        return cache[variant, setting]

    return get


def worst_mismatch(actual: np.ndarray, expected: np.ndarray, groups: dict[str, slice]) -> tuple[float, str]:
    """The largest |actual - expected| over the atoms, relative to the largest |expected| of the same
    kind in the same frame, and where it is ('torque at frame 2'); a kind that is zero must stay zero."""
    worst, where = 0.0, ""
    for frame in range(expected.shape[0]):
        for name, cols in groups.items():
            diff = np.abs(actual[frame, :, cols] - expected[frame, :, cols]).max()
            scale = np.abs(expected[frame, :, cols]).max()
            rel = diff / scale if scale > 0 else (np.inf if diff > 0 else 0.0)
            if rel > worst:
                worst, where = rel, f"{name} at step {frame * DUMP_EVERY}"
    return worst, where


ENERGY_GROUPS = {name: slice(k, k + 1) for k, name in enumerate(
    ("w_fn", "w_fs", "w_tr", "w_ts", "w_tt", "e_pot", "e_spring"))}
assert len(ENERGY_GROUPS) == len(ENERGY_COLUMNS)


@pytest.mark.parametrize("setting", list(ENERGY_SETTINGS))
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_forces_match_reference(variant, setting, runs, reference):
    result = runs(variant, setting)
    assert list(result["steps"]) == list(reference[f"{variant}/steps"]) == list(range(0, STEPS + 1, DUMP_EVERY))
    worst, where = worst_mismatch(result["forces"], reference[f"{variant}/forces"], GROUPS)
    assert worst <= RTOL, f"{variant}, energy {setting}: {where} differs by {worst:.2e} of its largest"
    if "energy" in result:
        worst, where = worst_mismatch(result["energy"], reference[f"{variant}/energy"], ENERGY_GROUPS)
        assert worst <= RTOL, f"{variant}, energy {setting}: {where} differs by {worst:.2e} of its largest"


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_energy_channels_leave_forces_unchanged(variant, runs):
    off = runs(variant, "off")["forces"]
    for setting in ("sparse", "every_step"):
        on = runs(variant, setting)["forces"]
        assert np.array_equal(on, off), f"{variant}: energy {setting} changes the forces (not bit-identical)"


def test_reference_scene_exercises_the_model(reference):
    # the variants differ from each other, so each is tested for its own physics: the springs slip
    # (total and elastic resets differ), kinetic is not static, and no force vanishes or explodes
    forces = {v: reference[f"{v}/forces"] for v in VARIANTS}
    for a, b in (("static_elastic", "static_total"), ("static_elastic", "kinetic"),
                 ("static_elastic", "static_history"), ("static_elastic", "cdt_static_sliding"),
                 ("kinetic", "cdt_kinetic_sliding"), ("static_elastic", "critical_springs"),
                 ("static_total", "stiffness_factors")):
        assert worst_mismatch(forces[a][1:], forces[b][1:], GROUPS)[0] > 1e-3
    for v, f in forces.items():
        assert np.all(np.isfinite(f))
        assert (np.abs(f[..., :3]).max(axis=2) > 0).mean() > 0.9, v  # nearly every grain is in contact
        assert 1e-6 < np.abs(f[..., :3]).max() < 1e-3, v  # [N]: about the adhesive force (2.4e-7 N) to 100x it


def test_a_part_in_a_billion_is_seen(runs, reference, tmp_path):
    # the tolerance is tight enough to catch a change of Y by 1e-9 (a bug far smaller than any formula error)
    nudged = dataclasses.replace(MATERIAL, youngs_modulus_factor=MATERIAL.youngs_modulus_factor * (1 + 1e-9))
    params = contact_params(nudged, energy=False, **VARIANTS["static_elastic"])
    assert params != contact("static_elastic", False)
    result = run_scene(params, STEPS, tmp_path)
    worst, _ = worst_mismatch(result["forces"], reference["static_elastic/forces"], GROUPS)
    assert worst > 100 * RTOL


@pytest.mark.parametrize("variant", ["static_elastic", "kinetic"])
def test_history_survives_neighbour_list_builds(variant, reference, tmp_path):
    # The engine keeps the contacts' history in its own arrays between neighbour-list builds and hands
    # it to LIGGGHTS (fix dust/history) before each build and exchange. With a skin of r/200 the lists
    # are rebuilt every few steps, so every spring and every last-step channel force must cross many
    # builds (and, on two ranks, exchanges): the forces must stay those of the reference (skin 0.3 r, no
    # build in the window). A lost history changes them by tens of percent.
    for ranks in (1, 2):
        result = run_scene(contact(variant, True), STEPS, tmp_path / f"np{ranks}", skin=0.005, ranks=ranks)
        worst, where = worst_mismatch(result["forces"], reference[f"{variant}/forces"], GROUPS)
        assert worst <= RTOL, f"{variant} on {ranks} rank(s), skin r/200: {where} differs by {worst:.2e}"
    # the energy columns too, where no contact leaves the list before its last step is tallied
    result = run_scene(contact(variant, True), STEPS, tmp_path / "np2-wide", ranks=2)
    worst, where = worst_mismatch(result["energy"], reference[f"{variant}/energy"], ENERGY_GROUPS)
    assert worst <= RTOL, f"{variant} on 2 ranks: {where} differs by {worst:.2e}"


def test_history_survives_a_new_run_whose_lists_differ(tmp_path):
    # A deck that runs in chunks (the collision deck does) rebuilds the neighbour lists in each run's
    # setup, and LIGGGHTS restarts its count of builds there; a change between the runs (here the
    # neighbour bins, as the collision deck resizes them) reorders the lists. The contacts' history must
    # follow: with the bins changed between two runs of 20 steps, the forces at step 40 are those of the
    # same two runs with the bins kept (a history that followed the old order differs by tens of percent).
    kept = run_scene(contact("static_elastic", True), STEPS, tmp_path / "kept", split="")
    split = f"neigh_modify    binsize {1.7 * MATERIAL.grain_radius:g}"
    changed = run_scene(contact("static_elastic", True), STEPS, tmp_path / "changed", split=split)
    worst, where = worst_mismatch(changed["forces"][-1:], kept["forces"][-1:], GROUPS)
    assert worst <= RTOL, f"bins changed between two runs: {where} differs by {worst:.2e}"
