"""benchmarks/reassembly.py: the re-assembly of a run, its pairing with the default run, and the study's sweeps."""

import math
import sys

import pytest

from dustcampaign.workflow.sweep import expand, load_sweep, sweep_material


@pytest.fixture
def study(repo_root):
    sys.path.insert(0, str(repo_root / "benchmarks"))
    import reassembly

    return reassembly


def values(x_read, x_end, ns_read, ns_end):
    return {"X_read": x_read, "X_end": x_end, "Ns_read": ns_read, "Ns_end": ns_end, "fragments_read": 100.0,
            "fragments_end": 50.0, "end_time": 1e-5, "Ekin_read": 0.2}


def test_reassembly_is_growth_of_the_largest_fragment_and_loss_of_small_ones(study):
    assert study.reassembly(values(0.1, 0.6, 0.9, 0.3)) == pytest.approx((0.5, 0.6))
    assert study.reassembly(values(0.4, 0.3, 0.5, 0.6)) == pytest.approx((-0.1, -0.1))  # fell further apart


def test_the_paired_difference_and_its_error_are_those_of_the_pairs(study):
    # two sets, two orientations; the variant re-assembles 0.1, 0.3, 0.2, 0.2 less than the default's runs
    default = {(10.0, 0.5, 0): values(0.0, 0.5, 0.9, 0.4), (10.0, 0.5, 1): values(0.1, 0.7, 0.9, 0.3),
               (15.0, 0.5, 0): values(0.0, 0.4, 1.0, 0.6), (15.0, 0.5, 1): values(0.0, 0.3, 1.0, 0.7)}
    variant = {(10.0, 0.5, 0): values(0.0, 0.4, 0.9, 0.5), (10.0, 0.5, 1): values(0.1, 0.4, 0.9, 0.6),
               (15.0, 0.5, 0): values(0.0, 0.2, 1.0, 0.8), (15.0, 0.5, 1): values(0.0, 0.1, 1.0, 0.9),
               (20.0, 0.5, 0): values(0.0, 0.0, 1.0, 1.0)}  # no default run of this one: not paired
    summary = study.summarise({"default": default, "no_rolling": variant})
    paired = summary["no_rolling"]["paired"]["dX"]
    diffs = [-0.1, -0.3, -0.2, -0.2]
    mean = sum(diffs) / 4
    stderr = math.sqrt(sum((d - mean) ** 2 for d in diffs) / 3) / 2
    assert paired["mean"] == pytest.approx(mean) and paired["stderr"] == pytest.approx(stderr)
    assert summary["no_rolling"]["pairs"] == 4 and summary["no_rolling"]["runs"] == 5
    # per set, the mean of its orientations: 10 m/s re-assembles (0.4 + 0.3) / 2
    assert summary["no_rolling"]["sets"]["10 m/s, 0.5 A_orig"]["dX"] == pytest.approx(0.35)
    assert summary["default"]["paired"]["dX"]["mean"] == 0.0


def test_one_pair_has_no_standard_error_and_the_json_says_none(study):
    mean, error = study.mean_and_error([0.2])
    assert mean == 0.2 and math.isnan(error)
    assert study.finite_or_none({"a": [math.nan, 1.0], "b": {"c": math.nan}}) == {"a": [None, 1.0], "b": {"c": None}}


def test_the_study_sweeps_differ_from_the_default_in_one_part_only(repo_root, study):
    folder = repo_root / "campaigns" / "reassembly"
    default = expand(load_sweep(folder / "default.yaml"), sweep_material(load_sweep(folder / "default.yaml"),
                                                                         folder / "default.yaml"))
    assert len(default) == 8
    for variant in study.VARIANTS:
        path = folder / f"{variant}.yaml"
        sweep = load_sweep(path)
        specs = expand(sweep, sweep_material(sweep, path))
        assert [(s.velocity, s.damping_ratio, s.orientation_seed) for s in specs] == [
            (s.velocity, s.damping_ratio, s.orientation_seed) for s in default]
        numerics, default_numerics = specs[0].numerics.model_dump(), default[0].numerics.model_dump()
        changed = {key for key in numerics if numerics[key] != default_numerics[key]}
        material_changed = {key for key in specs[0].material if specs[0].material[key] != default[0].material[key]}
        expected = {"default": (set(), set()), "no_rolling": ({"channels"}, set()), "no_twisting": ({"channels"}, set()),
                    "no_sliding": ({"channels"}, set()), "kinetic": ({"friction"}, set()),
                    "kinetic_torques": ({"rolling_twisting_friction"}, set()),
                    "cdt_torques": ({"rolling_twisting_friction"}, set()),
                    "half_adhesion": (set(), {"name", "surface_energy"})}[variant]
        assert (changed, material_changed) == expected, variant
    half = load_sweep(folder / "half_adhesion.yaml")
    assert sweep_material(half, folder / "half_adhesion.yaml").surface_energy == pytest.approx(0.025)
