"""The material model against the paper's numbers (§2.2, §2.3, §3.4) and an independent integral."""

import json
import math

import pytest
from click.testing import CliRunner
from scipy.integrate import quad

from dustcampaign.cli import main
from dustcampaign.model.materials import E_BREAK_PREFACTOR, SILICA, Material, load_material


def test_prefactor_k():
    assert E_BREAK_PREFACTOR == pytest.approx(21.19, abs=0.005)


def test_silica_constants_from_paper():
    assert SILICA.indentation_modulus == pytest.approx(55.6e9, rel=1e-3)
    assert SILICA.grain_mass == pytest.approx(3.68e-15, rel=2e-3)
    assert SILICA.e_break == pytest.approx(68.46e-18, rel=1e-3)
    assert SILICA.equilibrium_overlap == pytest.approx(0.478e-9, rel=1e-3)
    # Eq. 9 at delta_0 is ~6.6 uN, ~27x the adhesive force (DESIGN.md)
    assert SILICA.sliding_force == pytest.approx(6.6e-6, rel=0.01)
    assert SILICA.sliding_force / SILICA.adhesive_force == pytest.approx(27.6, rel=0.01)
    assert SILICA.rayleigh_time == pytest.approx(0.78e-9, rel=0.01)


def test_collision_energy_eq13():
    # E = 92.0 N fJ at 10 m/s; 459.69 pJ for N = 1250 at 20 m/s (Table 1)
    assert SILICA.collision_energy(1, 10.0) == pytest.approx(92.0e-15, rel=1e-3)
    assert SILICA.collision_energy(1250, 20.0) == pytest.approx(459.69e-12, rel=1e-4)
    # independent route: two aggregates of mass N m, each at v/2
    n, v = 1250, 20.0
    assert SILICA.collision_energy(n, v) == pytest.approx(2 * 0.5 * n * SILICA.grain_mass * (v / 2) ** 2)


@pytest.mark.parametrize("n,radius_um", [(1250, 12.51), (2500, 15.77), (3750, 18.05)])
def test_aggregate_radius(n, radius_um):
    assert SILICA.aggregate_radius(n, 0.28) * 1e6 == pytest.approx(radius_um, abs=0.005)


def test_separation_energy_eq15():
    assert SILICA.separation_energy(1251) == pytest.approx(85.6e-15, rel=1e-3)
    assert SILICA.separation_energy(2506) == pytest.approx(171.6e-15, rel=1e-3)
    assert SILICA.separation_energy(3754) == pytest.approx(257.0e-15, rel=1e-3)


@pytest.mark.parametrize("n,t_us", [(1250, 0.63), (2500, 0.79), (3750, 0.90)])
def test_passage_time_eq19(n, t_us):
    assert SILICA.passage_time(n, 20.0) * 1e6 == pytest.approx(t_us, abs=0.006)


def test_equilibrium_overlap_is_force_zero():
    assert abs(SILICA.normal_force(SILICA.equilibrium_overlap)) < 1e-12 * SILICA.adhesive_force


@pytest.mark.parametrize("material", [SILICA, Material(grain_radius=1.2e-6, surface_energy=0.19, youngs_modulus=7e9)])
def test_e_break_is_work_of_normal_force(material):
    """Eq. 14 against a numerical integral of Eq. 6 (A = 0) from delta_0 to 0."""
    work, _ = quad(material.normal_force, 0.0, material.equilibrium_overlap, epsabs=0, epsrel=1e-12)
    assert work == pytest.approx(material.e_break, rel=1e-9)


def test_youngs_modulus_factor_halves_modulus():
    half = SILICA.with_factor(0.5)
    assert half.indentation_modulus == pytest.approx(SILICA.indentation_modulus / 2)
    # delta_0 ~ M^(-2/3), E_break ~ M^(-2/3)
    assert half.equilibrium_overlap == pytest.approx(SILICA.equilibrium_overlap * 2 ** (2 / 3))
    assert half.e_break == pytest.approx(SILICA.e_break * 2 ** (2 / 3))


def test_yield_values_match_equations():
    a = SILICA.contact_radius
    assert a == pytest.approx(math.sqrt(SILICA.equilibrium_overlap * 0.76e-6 / 2))
    assert SILICA.rolling_torque == pytest.approx(4 * math.pi * 0.05 * 0.76e-6 * 3.2e-9)
    assert SILICA.twisting_torque == pytest.approx(2 / 3 * 54e9 / 1.17 * a**3 / math.pi)


def test_cli_json_keys_and_values():
    result = CliRunner().invoke(main, ["materials", "--n", "1250", "--velocity", "20", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["e_break_J"] == pytest.approx(68.46e-18, rel=1e-3)
    assert data["collision_energy_J"] == pytest.approx(459.69e-12, rel=1e-4)
    assert data["aggregate_radius_m"] == pytest.approx(12.51e-6, rel=5e-4)
    assert data["passage_time_s"] == pytest.approx(0.63e-6, rel=0.01)
    assert data["separation_energy_J"] == pytest.approx(1250 * 68.46e-18, rel=1e-3)
    for key in ("indentation_modulus_Pa", "grain_mass_kg", "equilibrium_overlap_m", "contact_radius_m",
                "sliding_force_N", "rolling_torque_Nm", "twisting_torque_Nm"):
        assert key in data


def test_cli_table_has_units():
    result = CliRunner().invoke(main, ["materials"])
    assert result.exit_code == 0
    assert "aJ" in result.output and "68.46" in result.output


def test_material_file_round_trip(tmp_path, repo_root):
    material = load_material(repo_root / "materials" / "silica.yaml")
    assert material == SILICA


GOOD = {
    "grain_radius": 0.76e-6, "density": 2000.0, "youngs_modulus": 54e9, "poisson_ratio": 0.17,
    "surface_energy": 0.05, "damping_a_orig": 0.5e-9, "rolling_yield_length": 3.2e-9,
}


@pytest.mark.parametrize(
    "change,key",
    [
        ({"youngs_modulus": None}, "youngs_modulus"),  # missing
        ({"colour": "red"}, "colour"),  # unknown
        ({"youngs_modulus": -1.0}, "youngs_modulus"),
        ({"youngs_modulus": 0.0}, "youngs_modulus"),
        ({"poisson_ratio": 0.5}, "poisson_ratio"),
        ({"poisson_ratio": -1.0}, "poisson_ratio"),
        ({"density": "heavy"}, "density"),
    ],
)
def test_bad_material_file(tmp_path, change, key):
    import yaml

    data = dict(GOOD)
    for k, v in change.items():
        if v is None:
            data.pop(k)
        else:
            data[k] = v
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    result = CliRunner().invoke(main, ["materials", "--material", str(path), "--json"])
    assert result.exit_code == 2
    assert str(path) in result.output and key in result.output
    assert "Traceback" not in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


@pytest.mark.parametrize("key, value, message", [
    ("youngs_modulus", 1e300, "1e+300 Pa is stiffer than any solid (diamond: 1.1e12 Pa); at most 1e+13 Pa"),
    ("surface_energy", 1e12, "1e+12 J/m^2 gives two grains an equilibrium overlap delta_0 = "),
    ("youngs_modulus", "54e9", "must be a number, got '54e9' (quoted: remove the quotes)"),
    ("density", "2000", "must be a number, got '2000' (quoted: remove the quotes)"),
])
def test_a_material_value_out_of_any_range_is_named_with_its_cause(tmp_path, key, value, message):
    """One line naming the file, the line, the key and the cause (a quoted number is text, not a number)."""
    import yaml

    path = tmp_path / "odd.yaml"
    path.write_text(yaml.safe_dump({k: v for k, v in GOOD.items() if k != key}) + f"{key}: {json.dumps(value)}\n")
    result = CliRunner().invoke(main, ["materials", "--material", str(path)])
    assert result.exit_code == 2
    assert result.output == f"error: {path}:line 7: key '{key}': {message}\n" or message.endswith("= ")
    assert f"key '{key}': {message}" in result.output and result.output.count("key '") == 1
    assert "filling factor" not in result.output and "unexpected" not in result.output


def test_the_surface_energy_bound_is_where_delta0_is_a_tenth_of_the_radius():
    from dustcampaign.model.materials import MaterialFile

    with pytest.raises(ValueError, match=r"at most 0.1 r, a surface energy <= (\S+) J/m\^2") as caught:
        MaterialFile(**{**GOOD, "surface_energy": 1e3})
    most = float(caught.value.errors()[0]["ctx"]["error"].args[0].rsplit("<= ", 1)[1].split()[0])
    assert Material(**{**GOOD, "surface_energy": most * 0.999}).equilibrium_overlap < 0.1 * GOOD["grain_radius"]
    with pytest.raises(Exception, match="sink into one another"):
        Material(**{**GOOD, "surface_energy": most * 1.01})


def test_materials_says_which_youngs_modulus_and_follows_the_factor():
    """The title names the factor; at Y/2 (the runs' default) Eq. 9's F_s = Y pi a^2 / (4 (1 + nu)) with
    a^3 proportional to 1/Y (Eq. 2 at delta_0, delta_0 proportional to Y^(-2/3)) scales as Y^(1/3)."""
    full = CliRunner().invoke(main, ["materials", "--json"])
    half = CliRunner().invoke(main, ["materials", "--json", "--youngs-factor", "0.5"])
    f_full, f_half = json.loads(full.output), json.loads(half.output)
    assert (f_full["youngs_modulus_factor"], f_half["youngs_modulus_factor"]) == (1.0, 0.5)
    assert f_half["sliding_force_N"] / f_full["sliding_force_N"] == pytest.approx(0.5 ** (1 / 3), rel=1e-12)
    assert f_full["sliding_force_N"] == pytest.approx(6.5832e-6, rel=1e-4)
    text = CliRunner().invoke(main, ["materials"]).output
    assert "Young's modulus factor 1 (the measured Y" in text and "youngs_modulus_factor, 0.5" in text
    assert all(line == line.rstrip() for line in text.splitlines())  # no line padded to the widest


def test_every_contact_check_scene_has_a_unit():
    from dustcampaign.engine.contact_check import SCENE_UNITS, SCENES, SceneResult

    assert set(SCENE_UNITS) == set(SCENES)
    res = SceneResult("sliding_yield", 5.6e-6, 5.6e-6, 0.0, 1e-2, True)
    assert res.to_dict()["unit"] == "N" and "note" not in res.to_dict()


def test_a_material_files_youngs_modulus_factor_warns_and_still_multiplies(tmp_path):
    """The one factor on Y is the sweep's numerics.youngs_modulus_factor; a material file that still sets one
    is read as before (the two multiply) with a warning naming the sweep's key."""
    import warnings

    import yaml

    from dustcampaign.errors import DustWarning
    from dustcampaign.workflow.sweep import expand, load_sweep, sweep_material

    (tmp_path / "plain.yaml").write_text(yaml.safe_dump(GOOD))
    (tmp_path / "factor.yaml").write_text(yaml.safe_dump({**GOOD, "youngs_modulus_factor": 0.8}))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_material(tmp_path / "plain.yaml").youngs_modulus_factor == 1.0
    with pytest.warns(DustWarning, match=r"factor.yaml:line \d+: key 'youngs_modulus_factor' of a material file is set "
                                         r"in the sweep now, as numerics.youngs_modulus_factor"):
        assert load_material(tmp_path / "factor.yaml").youngs_modulus_factor == 0.8
    sweep_path = tmp_path / "s.yaml"
    sweep_path.write_text("name: s\nmaterial: factor.yaml\naxes: {n_grains: [100], velocity: [10.0]}\n")
    sweep = load_sweep(sweep_path)
    with pytest.warns(DustWarning):
        (spec,) = expand(sweep, sweep_material(sweep, sweep_path))
    assert Material(**spec.material).effective_youngs_modulus == pytest.approx(54e9 * 0.8 * 0.5)
