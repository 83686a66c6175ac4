"""The dust contact model in the real engine: contact-check on two materials, MPI, bad decks.

Engine tests are marked `engine` (they need `make native`); the missing-binary test is fast.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from dustcampaign.assembly.datafile import write_data_file
from dustcampaign.cli import main
from dustcampaign.engine import launch as engine
from dustcampaign.engine import native as engine_build
from dustcampaign.engine.code_digest import engine_source_digest
from dustcampaign.engine.contact_check import (
    DAMPED_SPEED_FACTOR,
    SCENES,
    contact_check,
    damped_restitution_reference,
    hertz_contact_time,
    sticking_velocity,
)
from dustcampaign.engine.decks import render_deck
from dustcampaign.engine.native import ENGINE_ENV, engine_dir
from dustcampaign.errors import DustError
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import SILICA, load_material

DATA = Path(__file__).parent / "data"
SMALL = DATA / "small_grain.yaml"
ICE = Path(__file__).parents[1] / "materials" / "ice.yaml"


def _engine_built() -> bool:
    try:
        engine.engine_path()
    except DustError:
        return False
    return True


needs_engine = pytest.mark.skipif(not _engine_built(), reason="needs `make native`")


# ---------------------------------------------------------------------------
# fast: finding the engine
# ---------------------------------------------------------------------------
def test_missing_engine_says_campaign_engine_build(monkeypatch, tmp_path):
    monkeypatch.setenv(ENGINE_ENV, str(tmp_path / "nope"))
    with pytest.raises(DustError, match=r"^no engine at .*/nope/liggghts-dust: run `campaign engine build`$"):
        engine.engine_path()


def test_the_engine_is_found_in_dustcampaign_engine_else_in_the_checkout(monkeypatch, tmp_path):
    fake = tmp_path / "liggghts-dust"
    fake.write_text("#!/bin/sh\nexit 0\n")
    fake.chmod(0o755)
    monkeypatch.setenv(ENGINE_ENV, str(tmp_path))
    assert engine.engine_path() == fake
    monkeypatch.setenv(ENGINE_ENV, str(fake))  # the binary itself, not its directory
    with pytest.raises(DustError, match=f"{ENGINE_ENV}=.* is a file; it must name the directory"):
        engine.engine_path()
    monkeypatch.delenv(ENGINE_ENV)
    assert engine_dir() == Path(__file__).resolve().parents[1] / "native"  # tests run from a checkout


def test_an_installed_package_builds_its_engine_in_the_user_cache_per_set_of_sources(monkeypatch, tmp_path):
    sources = tmp_path / "site-packages" / "dustcampaign" / "native"
    sources.mkdir(parents=True)
    (sources / "main.cpp").write_text("int main() {}\n")
    monkeypatch.delenv(ENGINE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(engine_build, "IN_CHECKOUT", False)
    monkeypatch.setattr(engine_build, "engine_source_digest", lambda: engine_source_digest(sources))
    first = engine_dir()
    assert first.parent == tmp_path / "cache" / "dustcampaign" and first.name.startswith("engine-")
    (sources / "main.cpp").write_text("int main() { return 0; }\n")
    assert engine_dir() != first and engine_dir().parent == first.parent


def test_hertz_contact_time_scaling():
    # t_c ~ v^(-1/5) and, for silica at 1 m/s, a few ns
    t1, t32 = hertz_contact_time(SILICA, 1.0), hertz_contact_time(SILICA, 32.0)
    assert t1 / t32 == pytest.approx(2.0, rel=1e-12)
    assert 3e-9 < t1 < 7e-9


def test_damped_restitution_reference_limits():
    # no damping: Eq. 6 is conservative (U(0) = 0 on both sides), so e = 1 however strong the adhesion
    for material in (SILICA, load_material(SMALL)):
        e, _ = damped_restitution_reference(material, 3.0, damping_a=0.0)
        assert e == pytest.approx(1.0, abs=1e-9)
    # no damping and (almost) no adhesion: the Hertz contact time
    weak = dataclasses.replace(SILICA, surface_energy=1e-9)
    e, t_c = damped_restitution_reference(weak, 1.0, damping_a=0.0)
    assert e == pytest.approx(1.0, abs=1e-9)
    assert t_c == pytest.approx(hertz_contact_time(weak, 1.0), rel=1e-6)


@pytest.mark.parametrize("path", [SMALL, ICE], ids=["small_grain", "ice"])
def test_damped_scene_speed_bounces_where_1_m_s_sticks(path):
    # why the damped scene runs at a multiple of v_stick: at 1 m/s these pairs stick
    material = load_material(path)
    assert damped_restitution_reference(material, 1.0) == (0.0, math.inf)
    v_stick = sticking_velocity(material)
    assert v_stick == pytest.approx(math.sqrt(4 * material.e_break / material.grain_mass), rel=1e-12)
    e, t_c = damped_restitution_reference(material, DAMPED_SPEED_FACTOR * v_stick)
    assert 0.2 < e < 0.9 and math.isfinite(t_c)


# ---------------------------------------------------------------------------
# engine: contact-check
# ---------------------------------------------------------------------------
def _by_name(results) -> dict:
    return {res.name: res for res in results}


@pytest.mark.engine
@needs_engine
@pytest.mark.parametrize("material", [SILICA, load_material(SMALL), load_material(ICE)],
                         ids=["silica", "small_grain", "ice"])
def test_contact_check_static(material, tmp_path):
    results = _by_name(contact_check(material, "static", workdir=tmp_path))
    assert set(results) == set(SCENES)
    failed = [res.to_dict() for res in results.values() if not res.passed]
    assert not failed, failed
    # the measured numbers are the analytic ones of materials.py
    assert results["pull_off_work"].measured == pytest.approx(material.e_break, rel=5e-3)
    assert results["equilibrium_overlap"].measured == pytest.approx(material.equilibrium_overlap, rel=5e-3)
    assert results["rolling_yield"].measured == pytest.approx(material.rolling_torque, rel=1e-2)
    assert results["twisting_yield"].measured == pytest.approx(material.twisting_torque, rel=1e-2)
    assert results["sliding_yield"].expected < material.sliding_force  # Eq. 9 at the sheared overlap
    assert results["sliding_yield"].measured == pytest.approx(results["sliding_yield"].expected, rel=1e-2)
    assert results["hertz_contact_time"].measured == pytest.approx(hertz_contact_time(material, 1.0), rel=2e-2)
    assert abs(results["elastic_restitution"].measured - 1) <= 1e-3
    # damped head-on impact at 5 v_stick: it bounces, and the engine's e is the solve_ivp one of Eq. 6
    e_ref, _ = damped_restitution_reference(material, DAMPED_SPEED_FACTOR * sticking_velocity(material))
    assert results["damped_restitution"].expected == pytest.approx(e_ref, rel=1e-12)
    assert 0 < results["damped_restitution"].measured < 1
    assert results["damped_restitution"].measured == pytest.approx(e_ref, rel=1e-2)
    # the perturbed dimer is damped: kinetic energy at the end of 1e5 steps, in E_break
    assert results["resting_dimer"].measured < 1e-6
    assert results["energy_closure"].measured <= 1e-3


@pytest.mark.engine
@needs_engine
def test_contact_check_cli_kinetic_json(tmp_path):
    out = CliRunner().invoke(main, ["contact-check", "--mode", "kinetic", "--material", str(SMALL), "--json",
                                    "--workdir", str(tmp_path)])
    rows = json.loads(out.output)
    assert [row["name"] for row in rows] == list(SCENES)
    for row in rows:
        assert set(row) >= {"name", "measured", "expected", "rel_error", "tolerance", "passed"}
    assert out.exit_code == (0 if all(row["passed"] for row in rows) else 1)
    yields = {row["name"]: row for row in rows}
    small = load_material(SMALL)
    assert yields["rolling_yield"]["measured"] == pytest.approx(small.rolling_torque, rel=1e-2)
    assert (yields["sliding_yield"]["unit"], yields["rolling_yield"]["unit"]) == ("N", "N m")
    # the slide's yield is Eq. 9 at its end's overlap; the note gives Eq. 9 at delta_0, as `materials` prints it
    assert f"it is {small.sliding_force * 1e6:.4g} uN" in yields["sliding_yield"]["note"]
    assert yields["twisting_yield"]["measured"] == pytest.approx(small.twisting_torque, rel=1e-2)
    e_ref, _ = damped_restitution_reference(small, DAMPED_SPEED_FACTOR * sticking_velocity(small))
    assert 0 < yields["damped_restitution"]["measured"] < 1
    assert yields["damped_restitution"]["measured"] == pytest.approx(e_ref, rel=1e-2)
    assert yields["damped_restitution"]["passed"] and yields["resting_dimer"]["passed"]
    assert 0 <= yields["resting_dimer"]["measured"] < 1e-6  # regularised kinetic friction does not chatter here


# ---------------------------------------------------------------------------
# engine: MPI gives the same answer on 1 and 2 ranks
# ---------------------------------------------------------------------------
def _random_cluster(n: int, radius: float, overlap: float, rng: np.random.Generator) -> np.ndarray:
    """Grains attached one by one to a random earlier grain at `overlap`, never closer to any other."""
    pos = [np.zeros(3)]
    while len(pos) < n:
        anchor = pos[rng.integers(len(pos))]
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        cand = anchor + (2 * radius - overlap) * u
        if all(np.linalg.norm(cand - p) >= 2 * radius - overlap * 1.0001 for p in pos):
            pos.append(cand)
    out = np.array(pos)
    return out - out.mean(axis=0)


def _final_positions(dump: Path) -> np.ndarray:
    lines = dump.read_text().splitlines()
    start = max(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    rows = np.array([[float(w) for w in line.split()] for line in lines[start:] if line.strip()])
    return rows[np.argsort(rows[:, 0]), 1:]


@pytest.mark.engine
@needs_engine
def test_mpi_one_and_two_ranks_agree(tmp_path):
    m = SILICA
    r = m.grain_radius
    rng = np.random.default_rng(7)
    a = _random_cluster(25, r, m.equilibrium_overlap, rng)
    b = _random_cluster(25, r, m.equilibrium_overlap, rng)
    gap = 0.1 * r
    a[:, 0] -= a[:, 0].max() + r + gap / 2
    b[:, 0] -= b[:, 0].min() - r - gap / 2
    pos = np.vstack([a, b])
    vel = np.zeros_like(pos)
    vel[:25, 0], vel[25:, 0] = 5.0, -5.0
    data = write_data_file(tmp_path / "cluster.data", pos, r, m.density, velocities=vel)
    finals = []
    for ranks in (1, 2):
        params = {"data_file": data, "skin": 0.3 * r, "dt": 50e-12, "steps": 1500, "thermo_every": 500,
                  "dump_file": tmp_path / f"final{ranks}.txt", "contact": contact_params(m), "builtin": None}
        run = engine.run_deck(render_deck("cluster_scene.j2", params), tmp_path / f"np{ranks}", ranks=ranks,
                              niceness=5)
        assert run.ok, engine.first_error(run.log_path) or run.returncode
        if ranks == 2:
            assert "2 by 1 by 1 MPI processor grid" in run.log_path.read_text()
        finals.append(_final_positions(tmp_path / f"final{ranks}.txt"))
    moved = np.abs(finals[0] - pos).max()
    assert moved > 0.05 * r  # the clusters did collide and deform
    rel = np.abs(finals[0] - finals[1]).max() / np.abs(finals[0]).max()
    assert rel <= 1e-8


# ---------------------------------------------------------------------------
# engine: bad input stops LIGGGHTS with an error naming the keyword
# ---------------------------------------------------------------------------
def _two_grain_deck(pair_line: str) -> str:
    r = SILICA.grain_radius
    grains = [{"pos": [0.0, 0.0, 0.0], "vel": [0.0] * 3, "omega": [0.0] * 3, "dynamic": True, "driven": False},
              {"pos": [2 * r, 0.0, 0.0], "vel": [0.0] * 3, "omega": [0.0] * 3, "dynamic": True, "driven": False}]
    deck = render_deck("grain_scene.j2", {"contact": contact_params(SILICA), "radius": r, "density": 2000.0,
                                          "box": [-10 * r, 10 * r] * 3, "skin": 0.3 * r, "grains": grains,
                                          "dt": 1e-11, "steps": 10, "thermo_every": 1})
    lines = deck.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("pair_style"))
    end = next(k for k in range(start, len(lines)) if not lines[k].rstrip().endswith("&"))
    return "\n".join(lines[:start] + [pair_line] + lines[end + 1:]) + "\n"


GOOD = ("pair_style gran model dust youngs_modulus 54e9 poisson_ratio 0.17 surface_energy 0.05 "
        "damping_a 5e-10 rolling_yield_length 3.2e-9")


@pytest.mark.engine
@needs_engine
@pytest.mark.parametrize(
    ("pair_line", "keyword"),
    [
        (GOOD.replace(" youngs_modulus 54e9", ""), "youngs_modulus"),
        (GOOD.replace("surface_energy 0.05", "surface_energy -0.05"), "surface_energy"),
        (GOOD.replace("poisson_ratio 0.17", "poisson_ratio 0.7"), "poisson_ratio"),
        (GOOD.replace("damping_a 5e-10", "damping_a -1e-9"), "damping_a"),
        (GOOD + " frobnicate 3", "frobnicate"),
        (GOOD + " friction sticky", "friction"),
        (GOOD + " sliding maybe", "sliding"),
        (GOOD.replace("3.2e-9", "abc"), "rolling_yield_length"),
        (GOOD + " rolling_twisting_friction sticky", "rolling_twisting_friction"),
        (GOOD + " friction cdt", "friction"),  # cdt is a law of the torques only
        (GOOD + " spring_reset none", "spring_reset"),
        (GOOD + " sliding_stiffness lubkin", "sliding_stiffness"),
        (GOOD + " twisting_stiffness mindlin", "twisting_stiffness"),
        (GOOD + " sliding_stiffness_factor 0", "sliding_stiffness_factor"),
        (GOOD + " twisting_stiffness_factor -2", "twisting_stiffness_factor"),
    ],
)
def test_bad_pair_style_names_keyword(pair_line, keyword, tmp_path):
    run = engine.run_deck(_two_grain_deck(pair_line), tmp_path)
    err = engine.first_error(run.log_path)
    assert run.returncode != 0 or err
    assert err is not None and f"'{keyword}'" in err, err


@pytest.mark.engine
@needs_engine
def test_good_pair_style_runs(tmp_path):
    run = engine.run_deck(_two_grain_deck(GOOD), tmp_path)
    assert run.ok, engine.first_error(run.log_path)
    assert math.isfinite(float(run.log_path.stat().st_size))


@pytest.mark.engine
@needs_engine
def test_engine_version_string():
    version = engine.engine_version()
    assert version.startswith("liggghts-dust-") and "+liggghts-" in version
