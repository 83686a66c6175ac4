"""Aggregates (issue 4): the paper's builder, the file and its cache, the collision set-up, data files."""

from __future__ import annotations

import json
import math
import time

import h5py
import numpy as np
import pytest
from click.testing import CliRunner
from scipy import stats

from dustcampaign.assembly import aggregate as agg_mod
from dustcampaign.assembly import cache
from dustcampaign.assembly.aggregate import (
    build_aggregate,
    build_positions,
    find_contacts,
    lens_volume,
    load_aggregate,
    radial_profile,
    save_aggregate,
)
from dustcampaign.assembly.cache import get_aggregate
from dustcampaign.assembly.datafile import read_data_file, write_data_file
from dustcampaign.assembly.scene import collision_setup, random_rotation
from dustcampaign.cli import main
from dustcampaign.errors import DustError
from dustcampaign.model.materials import SILICA

R_GRAIN = SILICA.grain_radius


@pytest.fixture(scope="module")
def small():
    return build_aggregate(300, 0.28, seed=7)


# ---------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------
def test_lens_volume_limits_and_monte_carlo():
    v = 4.0 / 3.0 * math.pi
    assert lens_volume(0.0, 1.0, 3.0) == pytest.approx(v)
    assert lens_volume(1.9, 1.0, 3.0) == pytest.approx(v)  # small sphere fully inside
    assert lens_volume(4.0, 1.0, 3.0) == 0.0
    assert lens_volume(1.0, 1.0, 1.0) == pytest.approx(5.0 * math.pi / 12.0)  # two unit spheres, d = 1
    rng = np.random.default_rng(0)
    p = rng.uniform(-1, 1, (400_000, 3))
    p = p[np.einsum("ij,ij->i", p, p) <= 1.0]
    d = 2.5
    frac = np.mean(np.linalg.norm(p - [d, 0, 0], axis=1) <= 3.0)
    assert lens_volume(d, 1.0, 3.0) / v == pytest.approx(frac, abs=0.005)


# ---------------------------------------------------------------------------
# the paper's three aggregates (Must show)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("n", [1250, 2500, 3750])
def test_paper_aggregates(n):
    a = build_aggregate(n, 0.28, seed=1)
    s = a.summary()
    assert s["n_grains"] == n and len(a.positions) == n
    assert s["radius_m"] == pytest.approx(SILICA.aggregate_radius(n, 0.28))
    # every grain centre inside the construction sphere
    assert np.linalg.norm(a.positions, axis=1).max() <= s["radius_m"] * (1 + 1e-12)
    assert s["n_components"] == 1
    assert 0.99 <= s["n_contacts"] / n <= 1.10
    assert abs(s["filling_factor"] - 0.28) <= 0.03
    shells = np.array(s["radial_shell_filling"])
    assert len(shells) == 6
    assert np.all(np.abs(shells / shells.mean() - 1.0) <= 0.25), shells
    # contacts sit at the equilibrium overlap, nobody overlaps more
    delta0 = SILICA.equilibrium_overlap
    _, overlaps = a.contacts()
    assert overlaps.max() == pytest.approx(delta0, rel=1e-6)
    assert overlaps.min() == pytest.approx(delta0, rel=1e-6)


def test_exactly_n_grains_for_tiny_aggregates():
    for n, phi in ((2, 0.1), (3, 0.28), (17, 0.28)):
        pos = build_positions(n, phi, seed=n)
        assert pos.shape == (n, 3)
        pairs, _ = find_contacts(pos, R_GRAIN)
        assert len(pairs) == n - 1


def test_radial_profile_of_uniform_points_is_flat():
    # a check of the measuring tool itself: a dense random fill gives a flat profile at phi
    rng = np.random.default_rng(3)
    n, big_r = 200_000, 1.0
    p = rng.uniform(-big_r, big_r, (int(n * 6 / math.pi) + 1000, 3))
    p = p[np.linalg.norm(p, axis=1) <= big_r][:n]
    r = 0.01
    phi = n * r**3 / big_r**3
    prof = radial_profile(p, r, np.linspace(0.2, 0.8, 7), center=np.zeros(3))
    assert np.allclose(prof, phi, rtol=0.05)


# ---------------------------------------------------------------------------
# determinism and the file
# ---------------------------------------------------------------------------
def test_same_seed_same_file_bytes_and_different_seed_differs(tmp_path):
    p1 = save_aggregate(build_aggregate(200, 0.28, seed=5), tmp_path / "a.h5")
    time.sleep(1.1)  # any timestamp in the file would now differ
    p2 = save_aggregate(build_aggregate(200, 0.28, seed=5), tmp_path / "b.h5")
    assert p1.read_bytes() == p2.read_bytes()
    p3 = save_aggregate(build_aggregate(200, 0.28, seed=6), tmp_path / "c.h5")
    a, c = load_aggregate(p1), load_aggregate(p3)
    assert a.positions.shape == c.positions.shape
    assert not np.allclose(a.positions, c.positions)


def test_file_layout_and_round_trip(tmp_path, small):
    path = save_aggregate(small, tmp_path / "agg.h5")
    with h5py.File(path, "r") as f:
        assert set(f) == {"positions", "contacts", "overlaps"}
        assert f["positions"].shape == (300, 3)
        assert f["contacts"].shape == (299, 2)
        attrs = dict(f.attrs)
        assert attrs["format"] == agg_mod.FORMAT
        assert attrs["n_grains"] == 300 and attrs["seed"] == 7
        assert not attrs["relaxed"]
        assert json.loads(attrs["material_json"]) == SILICA.to_dict()
        assert json.loads(attrs["builder_params_json"])["n_candidates"] == 9
        assert attrs["grain_radius_m"] == SILICA.grain_radius
    back = load_aggregate(path)
    assert np.array_equal(back.positions, small.positions)
    assert back.material == SILICA
    assert back.summary() == {**small.summary()}


def test_load_rejects_other_files(tmp_path):
    with pytest.raises(DustError, match="no such aggregate file"):
        load_aggregate(tmp_path / "missing.h5")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(DustError, match="not a dustcampaign aggregate"):
        load_aggregate(tmp_path / "other.h5")
    (tmp_path / "junk.h5").write_text("not hdf5")
    with pytest.raises(DustError, match="cannot read"):
        load_aggregate(tmp_path / "junk.h5")


def test_cache_builds_once(tmp_path, monkeypatch):
    a = get_aggregate(150, 0.28, seed=2, cache_dir=tmp_path, relax=False)
    assert a.path is not None and a.path.parent == tmp_path

    def boom(*args, **kwargs):
        raise AssertionError("built again")

    monkeypatch.setattr(cache, "build_aggregate", boom)
    b = get_aggregate(150, 0.28, seed=2, cache_dir=tmp_path, relax=False)
    assert b.path == a.path and np.array_equal(a.positions, b.positions)
    with pytest.raises(AssertionError, match="built again"):  # another seed is another key
        get_aggregate(150, 0.28, seed=3, cache_dir=tmp_path, relax=False)
    with pytest.raises(AssertionError, match="built again"):  # another material too
        get_aggregate(150, 0.28, seed=2, material=SILICA.with_factor(0.5), cache_dir=tmp_path, relax=False)


# ---------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "n, phi, match",
    [
        (1, 0.28, "at least 2"),
        (0, 0.28, "at least 2"),
        (2.5, 0.28, "integer"),
        (100, 0.0, r"\(0, 0.74\)"),
        (100, -0.1, r"\(0, 0.74\)"),
        (100, 0.74, r"\(0, 0.74\)"),
        (100, float("nan"), r"\(0, 0.74\)"),
        (2, 0.28, "construction radius"),  # R < 2r - delta_0
        (50, 0.7, "cannot be reached"),  # no free contact position left
        (600, 0.03, "cannot be reached uniformly"),  # chains cannot be that sparse at the 3r scale
    ],
)
def test_bad_input(n, phi, match):
    with pytest.raises(DustError, match=match):
        build_aggregate(n, phi)


# ---------------------------------------------------------------------------
# the collision set-up
# ---------------------------------------------------------------------------
def test_random_rotation_is_uniform():
    """Over many seeds the rotated x axis covers the sphere uniformly (KS on cos theta and azimuth)."""
    seeds = range(3000)
    quats = np.array([random_rotation(s).as_quat() for s in seeds])
    from scipy.spatial.transform import Rotation

    rots = Rotation.from_quat(quats)
    for axis in np.eye(3):
        v = rots.apply(axis)
        assert stats.kstest(v[:, 2], stats.uniform(loc=-1, scale=2).cdf).pvalue > 1e-3
        azimuth = np.arctan2(v[:, 1], v[:, 0])
        assert stats.kstest(azimuth, stats.uniform(loc=-np.pi, scale=2 * np.pi).cdf).pvalue > 1e-3
    # the rotation angle of a Haar rotation has density (1 - cos w) / pi on [0, pi]
    w = rots.magnitude()
    cdf = lambda x: (x - np.sin(x)) / np.pi  # noqa: E731
    assert stats.kstest(w, cdf).pvalue > 1e-3
    # and different seeds give different rotations, the same seed the same
    assert len({tuple(np.round(q, 12)) for q in quats}) == len(quats)
    assert np.array_equal(random_rotation(11).as_quat(), random_rotation(11).as_quat())


def _min_gap(scene):
    from scipy.spatial import cKDTree

    a = scene.positions[scene.home == 0]
    b = scene.positions[scene.home == 1]
    d, _ = cKDTree(a).query(b)
    return d.min() - 2 * scene.grain_radius


def test_collision_setup_equal_aggregates(small):
    s = collision_setup(small, velocity=20.0, seed=4)
    n = small.n_grains
    assert s.positions.shape == (2 * n, 3) and s.n_grains == 2 * n
    assert np.array_equal(s.ids, np.arange(1, 2 * n + 1))
    assert np.array_equal(s.home, np.repeat([0, 1], n))
    assert np.allclose(s.positions.mean(axis=0), 0.0, atol=1e-18)
    assert np.allclose(s.velocities[s.home == 0], [10.0, 0, 0])
    assert np.allclose(s.velocities[s.home == 1], [-10.0, 0, 0])
    assert _min_gap(s) == pytest.approx(0.1 * R_GRAIN, rel=1e-6)
    # the projectile is a rigid rotated copy: same pair distances, same contacts
    a = s.positions[s.home == 0]
    b = s.positions[s.home == 1]
    assert np.allclose(np.linalg.norm(a - a.mean(0), axis=1), np.linalg.norm(b - b.mean(0), axis=1))
    assert np.array_equal(find_contacts(a, R_GRAIN)[0], find_contacts(b, R_GRAIN)[0])
    assert not np.allclose(a - a.mean(0), b - b.mean(0))
    # target separated along -x, projectile along +x
    assert a.mean(0)[0] < 0 < b.mean(0)[0]
    # seeded
    s2 = collision_setup(small, velocity=20.0, seed=4)
    assert np.array_equal(s.positions, s2.positions)
    assert not np.allclose(collision_setup(small, 20.0, seed=5).positions, s.positions)


def test_collision_setup_projectile_and_impact_parameter(small):
    proj = build_aggregate(100, 0.28, seed=1)
    b = 3e-6
    s = collision_setup(small, velocity=15.0, seed=9, projectile=proj, impact_parameter=b, gap=0.3 * R_GRAIN)
    n0, n1 = small.n_grains, proj.n_grains
    assert s.n_grains == n0 + n1
    assert np.allclose(s.velocities.sum(axis=0), 0.0, atol=1e-9)
    v0, v1 = s.velocities[0, 0], s.velocities[-1, 0]
    assert v0 - v1 == pytest.approx(15.0)
    assert v0 == pytest.approx(15.0 * n1 / (n0 + n1))
    com0 = s.positions[s.home == 0].mean(0)
    com1 = s.positions[s.home == 1].mean(0)
    assert com1[1] - com0[1] == pytest.approx(b)
    assert com1[2] - com0[2] == pytest.approx(0.0, abs=1e-15)
    assert _min_gap(s) == pytest.approx(0.3 * R_GRAIN, rel=1e-6)


def test_collision_setup_rejects_bad_input(small):
    with pytest.raises(DustError):
        collision_setup(small, velocity=-1.0, seed=0)
    with pytest.raises(DustError):
        collision_setup(small, velocity=1.0, seed=0, gap=-1e-9)


# ---------------------------------------------------------------------------
# LIGGGHTS data files
# ---------------------------------------------------------------------------
def test_data_file_round_trip(tmp_path, small):
    s = collision_setup(small, velocity=10.0, seed=1)
    rng = np.random.default_rng(0)
    omegas = rng.normal(size=s.positions.shape) * 1e3
    path = write_data_file(tmp_path / "scene.data", s.positions, R_GRAIN, SILICA.density,
                           velocities=s.velocities, omegas=omegas)
    text = path.read_text()
    assert f"{s.n_grains} atoms" in text and "1 atom types" in text
    assert "\nAtoms\n" in text and "\nVelocities\n" in text
    first = text.split("\nAtoms\n\n", 1)[1].splitlines()[0].split()
    assert first[:2] == ["1", "1"] and float(first[2]) == 2 * R_GRAIN and float(first[3]) == SILICA.density
    back = read_data_file(path)
    assert np.array_equal(back["ids"], s.ids)
    assert np.array_equal(back["positions"], s.positions)  # full precision: exact
    assert np.array_equal(back["velocities"], s.velocities)
    assert np.array_equal(back["omegas"], omegas)
    assert np.all(back["radius"] == R_GRAIN)
    assert np.all(back["box"][:, 0] < s.positions.min(0)) and np.all(back["box"][:, 1] > s.positions.max(0))


def test_data_file_without_velocities_and_explicit_box(tmp_path):
    pos = np.array([[0.0, 0.0, 0.0], [1.5e-6, 0.0, 0.0]])
    box = np.array([[-1e-5, 1e-5]] * 3)
    path = write_data_file(tmp_path / "two.data", pos, [R_GRAIN, R_GRAIN], 2000.0, box=box)
    assert "Velocities" not in path.read_text()
    back = read_data_file(path)
    assert back["velocities"] is None and np.array_equal(back["box"], box)
    with pytest.raises(ValueError, match="outside the box"):
        write_data_file(tmp_path / "bad.data", pos * 100, R_GRAIN, 2000.0, box=box)
    (tmp_path / "broken.data").write_text("x\n\n3 atoms\n\nAtoms\n\n1 1 1 1 0 0 0\n")
    with pytest.raises(DustError, match="Atoms section"):
        read_data_file(tmp_path / "broken.data")


# ---------------------------------------------------------------------------
# CLI
# ---------------------------------------------------------------------------
def test_cli_build_and_inspect(tmp_path):
    runner = CliRunner()
    out = tmp_path / "a.h5"
    res = runner.invoke(main, ["aggregate", "build", "--n", "120", "--seed", "3", "--no-relax", "-o", str(out)])
    assert res.exit_code == 0, res.output
    res = runner.invoke(main, ["aggregate", "inspect", str(out), "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.output)
    for key in ("n_grains", "radius_m", "filling_factor", "n_contacts", "mean_coordination",
                "n_components", "max_overlap_m", "relaxed"):
        assert key in s
    assert s["n_grains"] == 120 and s["n_contacts"] == 119 and s["n_components"] == 1
    assert s["relaxed"] is False
    assert s["mean_coordination"] == pytest.approx(2 * 119 / 120)
    res = runner.invoke(main, ["aggregate", "inspect", str(out)])
    assert res.exit_code == 0 and "connected components" in res.output


def test_cli_errors_are_one_line(tmp_path):
    runner = CliRunner()
    res = runner.invoke(main, ["aggregate", "build", "--n", "1", "--no-relax", "-o", str(tmp_path / "x.h5")])
    assert res.exit_code == 2 and "error: aggregate: N must be at least 2" in res.output
    assert "Traceback" not in res.output
    res = runner.invoke(main, ["aggregate", "build", "--n", "10", "--phi", "0.9", "--no-relax",
                               "-o", str(tmp_path / "x.h5")])
    assert res.exit_code == 2 and "(0, 0.74)" in res.output
    res = runner.invoke(main, ["aggregate", "inspect", str(tmp_path / "nope.h5")])
    assert res.exit_code == 2 and "no such aggregate file" in res.output


# ---------------------------------------------------------------------------
# relaxation in the engine
# ---------------------------------------------------------------------------
def _engine_missing() -> bool:
    from dustcampaign.engine.launch import engine_path

    try:
        engine_path()
    except DustError:
        return True
    return False


needs_engine = pytest.mark.skipif(_engine_missing(), reason="liggghts-dust not built: make native")


@pytest.mark.engine
@needs_engine
def test_relax_keeps_a_built_aggregate_at_equilibrium(tmp_path):
    from dustcampaign.assembly.relax import relax_aggregate

    a = build_aggregate(150, 0.28, seed=4)
    b = relax_aggregate(a, workdir=tmp_path / "relax")
    assert b.relaxed and not a.relaxed
    info = b.relax_info
    assert info["final_kinetic_energy_J"] < info["kinetic_energy_tolerance_J"]
    assert info["max_displacement_m"] < 1e-3 * SILICA.equilibrium_overlap  # the builder's contacts are at rest
    assert np.array_equal(find_contacts(b.positions, R_GRAIN)[0], find_contacts(a.positions, R_GRAIN)[0])
    path = save_aggregate(b, tmp_path / "relaxed.h5")
    back = load_aggregate(path)
    assert back.relaxed and back.relax_info["engine"] == info["engine"]
    assert (tmp_path / "relax" / "relax.lmp").is_file()


@pytest.mark.engine
@needs_engine
def test_relax_damps_a_perturbed_aggregate_to_delta0(tmp_path):
    import dataclasses

    from dustcampaign.assembly.relax import relax_aggregate

    a = build_aggregate(150, 0.28, seed=4)
    rng = np.random.default_rng(0)
    delta0 = SILICA.equilibrium_overlap
    p = dataclasses.replace(a, positions=a.positions + rng.normal(size=a.positions.shape) * 0.1 * delta0)
    _, ov = p.contacts()
    assert np.abs(ov - delta0).max() > 0.2 * delta0
    b = relax_aggregate(p, workdir=tmp_path)
    _, ov = b.contacts()
    assert np.abs(ov - delta0).max() < 1e-3 * delta0
    assert b.relax_info["final_kinetic_energy_J"] < b.relax_info["kinetic_energy_tolerance_J"]


@pytest.mark.engine
@needs_engine
def test_get_aggregate_relaxed_is_cached(tmp_path, monkeypatch):
    a = get_aggregate(100, 0.28, seed=1, cache_dir=tmp_path, relax=True)
    assert a.relaxed and a.path.name.endswith("-relaxed.h5")
    assert len(list(tmp_path.glob("*.h5"))) == 2  # the built one and the relaxed one

    def boom(*args, **kwargs):
        raise AssertionError("relaxed again")

    monkeypatch.setattr(cache, "relax_aggregate", boom)
    b = get_aggregate(100, 0.28, seed=1, cache_dir=tmp_path, relax=True)
    assert b.path == a.path and np.array_equal(a.positions, b.positions)


@pytest.mark.engine
@needs_engine
def test_cli_build_relaxes_by_default(tmp_path):
    runner = CliRunner()
    out = tmp_path / "r.h5"
    res = runner.invoke(main, ["aggregate", "build", "--n", "60", "-o", str(out)])
    assert res.exit_code == 0, res.output
    res = runner.invoke(main, ["aggregate", "inspect", str(out), "--json"])
    assert json.loads(res.output)["relaxed"] is True
