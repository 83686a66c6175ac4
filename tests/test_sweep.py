"""Sweep files: schema errors with line numbers, expansion, zip groups, run ids, deck safety."""

import textwrap

import pytest

from dustcampaign.engine.decks import render_deck
from dustcampaign.errors import DustError
from dustcampaign.model.materials import SILICA
from dustcampaign.workflow.sweep import expand, load_sweep

BASE = """\
name: test
axes:
  n_grains: [20, 40]
  velocity: [10.0, 20.0, 30.0]
  damping_ratio: [0.5, 1.0]
  repeats: 2
numerics:
  timestep: 50e-12
  duration: 1.0e-6
"""


def write(tmp_path, text):
    p = tmp_path / "sweep.yaml"
    p.write_text(textwrap.dedent(text))
    return p


def test_cartesian_product(tmp_path):
    runs = expand(load_sweep(write(tmp_path, BASE)), SILICA)
    assert len(runs) == 2 * 3 * 2 * 2
    assert {r.orientation_seed for r in runs} == {0, 1}
    assert runs[0].numerics.timestep == pytest.approx(50e-12)
    assert runs[0].damping_a == pytest.approx(0.5 * 0.5e-9)


def test_zip_group(tmp_path):
    text = BASE.replace("  damping_ratio: [0.5, 1.0]\n", "  damping_ratio: [0.5, 0.75, 1.0]\n")
    text += "zip: [[velocity, damping_ratio]]\n"
    runs = expand(load_sweep(write(tmp_path, text)), SILICA)
    assert len(runs) == 2 * 3 * 2
    assert {(r.velocity, r.damping_ratio) for r in runs} == {(10.0, 0.5), (20.0, 0.75), (30.0, 1.0)}


def test_paper_campaign_has_450_runs(repo_root):
    runs = expand(load_sweep(repo_root / "campaigns" / "paper.yaml"), SILICA)
    assert len(runs) == 450
    assert {r.n_grains for r in runs} == {1250, 2500, 3750}
    assert sorted({r.velocity for r in runs}) == [10, 15, 20, 25, 30]
    assert sorted({r.damping_ratio for r in runs}) == [0.5, 0.75, 1.0]
    # the paper's 60 us, in 100 ps steps (benchmarks/results/timestep_convergence_100ps.md), departed fragments removed
    assert runs[0].numerics.duration == pytest.approx(60e-6) and runs[0].numerics.timestep == pytest.approx(100e-12)
    assert runs[0].numerics.duration / runs[0].numerics.timestep == pytest.approx(6e5)
    assert runs[0].numerics.remove_departed
    # the default protocol: at most the paper's 60 us, ended once the outcome has settled (benchmarks/paper_cost.py)
    assert runs[0].numerics.early_stop.enabled
    # orientation by orientation: the first 45 runs are the whole design at seed 0, a balanced part
    assert {r.orientation_seed for r in runs[:45]} == {0}
    assert len({(r.n_grains, r.velocity, r.damping_ratio) for r in runs[:45]}) == 45


@pytest.mark.parametrize(
    "old,new,key,line",
    [
        ("  velocity: [10.0, 20.0, 30.0]", "  velocity: [10.0, -20.0, 30.0]", "axes.velocity.1", 4),
        ("  repeats: 2", "  repeats: 2\n  colour: blue", "axes.colour", 7),
        ("  n_grains: [20, 40]", "  n_grains: []", "axes.n_grains", 3),
        ("  timestep: 50e-12", "  timestep: fast", "numerics.timestep", 8),
        ("  duration: 1.0e-6", "  duration: 1.0e-6\n  friction: sticky", "numerics.friction", 10),
        ("name: test", "name: 'x; shell rm -rf /'", "name", 1),
    ],
)
def test_schema_errors_name_key_and_line(tmp_path, old, new, key, line):
    assert old in BASE
    with pytest.raises(DustError) as info:
        load_sweep(write(tmp_path, BASE.replace(old, new)))
    message = str(info.value)
    assert f"key '{key}'" in message
    assert f"line {line}" in message
    assert "sweep.yaml" in message


def test_missing_axis(tmp_path):
    with pytest.raises(DustError, match="axes.velocity"):
        load_sweep(write(tmp_path, BASE.replace("  velocity: [10.0, 20.0, 30.0]\n", "")))


def test_zip_unequal_lengths(tmp_path):
    with pytest.raises(DustError, match="equal lengths"):
        load_sweep(write(tmp_path, BASE + "zip: [[velocity, damping_ratio]]\n"))


def test_identical_specs_identical_ids(tmp_path):
    a = expand(load_sweep(write(tmp_path, BASE)), SILICA)
    b = expand(load_sweep(write(tmp_path, BASE.replace("name: test", "name: other"))), SILICA)
    versions = {"engine": "x", "dustcampaign": "y"}
    assert [r.run_id(versions) for r in a] == [r.run_id(versions) for r in b]
    assert len({r.run_id(versions) for r in a}) == len(a)
    assert a[0].run_id(versions) != a[0].run_id({"engine": "z", "dustcampaign": "y"})


def test_deck_rejects_injection(tmp_path):
    (tmp_path / "t.j2").write_text("pair_style gran {{ mode }}\n")
    assert render_deck("t.j2", {"mode": "static"}, tmp_path) == "pair_style gran static\n"
    for evil in ["static\nshell rm -rf /", "static & shell touch x", "${x}"]:
        with pytest.raises(DustError, match="mode"):
            render_deck("t.j2", {"mode": evil}, tmp_path)
    with pytest.raises(DustError, match="finite"):
        render_deck("t.j2", {"mode": float("nan")}, tmp_path)


def test_deck_undefined_is_an_error(tmp_path):
    (tmp_path / "t.j2").write_text("timestep {{ dt }}\n")
    with pytest.raises(DustError, match="dt"):
        render_deck("t.j2", {}, tmp_path)


def test_repeats_defaults_to_one_orientation(tmp_path):
    runs = expand(load_sweep(write(tmp_path, BASE.replace("  repeats: 2\n", ""))), SILICA)
    assert len(runs) == 2 * 3 * 2
    assert {r.orientation_seed for r in runs} == {0}


@pytest.mark.parametrize(
    "old,new,key",
    [
        ("  n_grains: [20, 40]", '  n_grains: ["20", 40]', "axes.n_grains.0"),
        ("  velocity: [10.0, 20.0, 30.0]", "  velocity: [true, 20.0, 30.0]", "axes.velocity.0"),
        ("  timestep: 50e-12", '  timestep: "50e-12"', "numerics.timestep"),
        ("  repeats: 2", '  repeats: "2"', "axes.repeats"),
        ("  repeats: 2", "  repeats: 2.0", "axes.repeats"),
        ("  duration: 1.0e-6", "  duration: 1.0e-6\n  channels: {sliding: 1}", "numerics.channels.sliding"),
    ],
)
def test_strings_and_booleans_are_not_numbers(tmp_path, old, new, key):
    with pytest.raises(DustError, match=f"key '{key}'"):
        load_sweep(write(tmp_path, BASE.replace(old, new)))


def test_integers_are_numbers_where_floats_are_wanted(tmp_path):
    sweep = load_sweep(write(tmp_path, BASE.replace("[10.0, 20.0, 30.0]", "[10, 20, 30]")))
    assert sweep.axes.velocity == [10.0, 20.0, 30.0]


@pytest.mark.parametrize("name", ["..", ".", "../elsewhere", "a/b", ".hidden", "'-rf'", "'" + "x" * 101 + "'"])
def test_path_like_names_are_refused(tmp_path, name):
    with pytest.raises(DustError, match="key 'name': .* is not a campaign name"):
        load_sweep(write(tmp_path, BASE.replace("name: test", f"name: {name}")))


@pytest.mark.parametrize(
    "old,new,key,limit",
    [
        ("  n_grains: [20, 40]", "  n_grains: [20, 1000000000]", "axes.n_grains.1", "500000"),
        ("  repeats: 2", "  repeats: 1000000000", "axes.repeats", "10000"),
        ("  repeats: 2", "  repeats: [" + ", ".join(map(str, range(10001))) + "]", "axes.repeats", "10000"),
        ("  repeats: 2", "  repeats: 10000", "axes", "120000 runs, more than 100000"),
    ],
    ids=["n_grains", "repeats", "seeds", "runs"],
)
def test_sizes_have_an_upper_bound(tmp_path, old, new, key, limit):
    with pytest.raises(DustError, match=f"key '{key}': .*{limit}"):
        load_sweep(write(tmp_path, BASE.replace(old, new)))


def test_every_problem_on_one_line(tmp_path):
    text = BASE.replace("[10.0, 20.0, 30.0]", "[-1.0, 20.0, 30.0]").replace("repeats: 2", "repeats: 0")
    with pytest.raises(DustError) as info:
        load_sweep(write(tmp_path, text))
    message = str(info.value)
    assert "\n" not in message
    assert "key 'axes.velocity.0'" in message and "key 'axes.repeats'" in message


def test_cluster_block_gives_defaults_that_options_override(tmp_path):
    from dustcampaign.workflow.sweep import cluster_options

    sweep = load_sweep(write(tmp_path, BASE + "cluster:\n  jobs: 8\n  walltime: 1-02:00:00\n  mpi_ranks: 2\n"))
    options = cluster_options(sweep, jobs=None, walltime="00:30:00", memory=None, partition="short", mpi_ranks=None)
    assert (options.jobs, options.walltime, options.memory, options.partition, options.mpi_ranks) == (
        8, "00:30:00", "2GB", "short", 2)
    assert options.walltime_seconds == 1800
    assert cluster_options(sweep).walltime_seconds == 26 * 3600
    assert cluster_options(load_sweep(write(tmp_path, BASE))).jobs == 4
    with pytest.raises(DustError, match=r"^--walltime: walltime '4h' is not HH:MM:SS"):
        cluster_options(sweep, walltime="4h")
    with pytest.raises(DustError, match=r"^--memory: memory 'lots' is not a size such as 2GB"):
        cluster_options(sweep, memory="lots")


@pytest.mark.parametrize(
    "block,key,line,detail",
    [
        ("cluster:\n  walltime: 4h\n", "cluster.walltime", 11, "walltime '4h' is not HH:MM:SS"),
        ("cluster:\n  walltime: 12:00:00\n", "cluster.walltime", 11,
         "walltime must be quoted, e.g. walltime: '12:00:00' (YAML read it as the number 43200)"),
        ("cluster:\n  walltime: '00:00:00'\n", "cluster.walltime", 11, "is not HH:MM:SS"),
        ("cluster:\n  jobs: 2\n  memory: 2 gigabytes\n", "cluster.memory", 12, "not a size such as 2GB"),
        ("cluster:\n  jobs: 0\n", "cluster.jobs", 11, "greater than or equal to 1"),
        ("cluster:\n  queue: short\n", "cluster.queue", 11, "unknown key"),
    ],
)
def test_cluster_block_errors_name_key_and_line(tmp_path, block, key, line, detail):
    with pytest.raises(DustError) as info:
        load_sweep(write(tmp_path, BASE + block))
    message = str(info.value)
    assert f"sweep.yaml:line {line}: key '{key}'" in message
    assert detail in message


def test_the_default_reading_halves_y_in_the_contact_law_but_quotes_e_sep_with_the_measured_y(tmp_path):
    """The paper's implementation used half of Y (§2.2): runs simulate Y/2 (aggregates included), while E_sep
    of the scaling variable is the paper's, 68.46 aJ per contact for silica."""
    from dustcampaign.model.materials import Material

    path = tmp_path / "s.yaml"
    path.write_text("name: s\naxes:\n  n_grains: [1250]\n  velocity: [20.0]\n")
    sweep = load_sweep(path)
    (spec,) = expand(sweep, SILICA)
    simulated = Material(**spec.material)
    assert simulated.effective_youngs_modulus == pytest.approx(27e9)
    assert simulated.separation_energy(1250) == pytest.approx(1250 * 68.46e-18, rel=1e-3)
    assert simulated.e_break == pytest.approx(68.46e-18 * 2 ** (2 / 3), rel=1e-3)
    path.write_text("name: s\naxes:\n  n_grains: [1250]\n  velocity: [20.0]\nnumerics:\n  youngs_modulus_factor: 1.0\n")
    (spec,) = expand(load_sweep(path), SILICA)
    assert Material(**spec.material).effective_youngs_modulus == pytest.approx(54e9)


def test_a_timestep_whose_step_counts_the_engine_cannot_hold_is_refused(tmp_path):
    from dustcampaign.errors import DustError
    from dustcampaign.workflow.sweep import load_sweep

    path = tmp_path / "tiny.yaml"
    path.write_text("name: tiny\naxes: {n_grains: [30], velocity: [10.0]}\n"
                    "numerics: {timestep: 1.0e-20, duration: 0.3e-6}\n")
    with pytest.raises(DustError, match=r"key 'numerics': timestep 1e-20 s makes duration \(3e-07 s\) 3e\+13 steps, "
                                         r"more than the engine can count \(2147483647\); use a timestep of at least "
                                         r"1.4e-16 s"):
        load_sweep(path)


# the pair_style block of BASE's second run and the run ids of its first two (fixed versions) as the
# code rendered them before the numerics rolling_twisting_friction, sliding_stiffness(_factor) and
# twisting_stiffness(_factor) existed: their defaults must leave both as they were
DEFAULT_PAIR_BLOCK = """\
pair_style      gran model dust &
                youngs_modulus 54000000000.0 youngs_modulus_factor 0.5 &
                poisson_ratio 0.17 surface_energy 0.05 &
                rolling_yield_length 3.2e-09 damping_a 5e-10 &
                friction static sliding on &
                rolling on twisting on &
                spring_damping 5e-10 &
                spring_reset elastic &
                tangential_youngs_factor 1.0 &
                kinetic_reg 2.0 energy on"""
DEFAULT_RUN_IDS = ["f5129110c40a65d0", "04d5d94f29f4a0dd"]
NEW_NUMERICS = {"rolling_twisting_friction": "cdt", "sliding_stiffness": "critical", "sliding_stiffness_factor": 5.0,
                "twisting_stiffness": "critical", "twisting_stiffness_factor": 3.0}


def pair_block(spec) -> str:
    from dustcampaign.workflow.runner import deck_parameters

    lines = render_deck("collision.lmp.j2", deck_parameters(spec, 40)).splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("pair_style"))
    end = next(k for k in range(start, len(lines)) if not lines[k].rstrip().endswith("&"))
    return "\n".join(lines[start:end + 1])


def test_default_readings_leave_decks_and_run_ids_as_they_were(tmp_path):
    runs = expand(load_sweep(write(tmp_path, BASE)), SILICA)
    versions = {"engine": "x", "dustcampaign": "y"}
    assert [r.run_id(versions) for r in runs[:2]] == DEFAULT_RUN_IDS
    assert pair_block(runs[1]) == DEFAULT_PAIR_BLOCK
    assert not set(NEW_NUMERICS) & set(runs[1].identity()["numerics"])


def test_new_readings_reach_the_deck_and_the_run_id(tmp_path):
    base = expand(load_sweep(write(tmp_path, BASE)), SILICA)[1]
    for key, value in NEW_NUMERICS.items():
        text = BASE + f"  {key}: {value}\n"
        spec = expand(load_sweep(write(tmp_path, text)), SILICA)[1]
        block = pair_block(spec)
        assert f" {key} {value} &" in block, key
        assert block.replace(f"                {key} {value} &\n", "") == pair_block(base)
        assert spec.identity()["numerics"][key] == value
        assert spec.run_id({}) != base.run_id({})
    spec = expand(load_sweep(write(tmp_path, BASE + "  spring_reset: history\n")), SILICA)[1]
    assert "spring_reset history &" in pair_block(spec)


@pytest.mark.parametrize(("key", "value"), [("rolling_twisting_friction", "sticky"), ("sliding_stiffness", "lubkin"),
                                            ("twisting_stiffness", "mindlin"), ("sliding_stiffness_factor", 0),
                                            ("twisting_stiffness_factor", -1.0), ("spring_reset", "none")])
def test_new_readings_are_checked(tmp_path, key, value):
    with pytest.raises(DustError, match=f"numerics.{key}"):
        load_sweep(write(tmp_path, BASE + f"  {key}: {value}\n"))


# Two sizes (issue 28). The digests below were taken with the code before the projectile_grains axis existed
# (fixed versions, so only the specs count): of the ids of every run of each committed sweep in order, and of
# their collision decks; and of the data file of smoke's first run on an unrelaxed aggregate of its 100 grains.
# Equal sizes must keep all of them: the same runs, as before.
BEFORE_TWO_SIZES = {
    "paper": {"ids": "da66f22b54b0b974", "first": ["875b100d6471edd3", "e6ae5e512aeac751"], "decks": "e8a896f7bdb6cf31"},
    "smoke": {"ids": "afca3a0a7a834522", "first": ["4cb5693c66bb1ab9", "4b81c2236568397b"], "decks": "b1cb2b1ed87e336d"},
    "scaling": {"ids": "fd7a0993999f70a1", "first": ["9b4a66cc8b660f80", "2e56221aff8f828b"],
                "decks": "67d131a43f20fd0e"},
    "table1": {"ids": "b2fbe6948879c554", "first": ["4d5dc13b9703a0e6", "1f25a75bfaa742cc"],
               "decks": "590c165e709b686d"},
}
SMOKE_FIRST_SCENE_DATA = "ae07c0cad3abd220"
FIXED_VERSIONS = {"code": "fixed-code", "engine": "fixed-engine"}


def _digest(parts) -> str:
    import hashlib

    return hashlib.sha256("".join(parts).encode()).hexdigest()[:16]


def _as_before_relayout(deck: str) -> str:
    """The deck with its one comment that names a module as it did before the modules moved (issue 26), and
    its integrator as it was before fix nve/sphere/dust (the same step, bit for bit: tests/test_integrator.py):
    the digests below are of the decks before, and every other byte must be as it was."""
    renamed = "# fragments: connected components of the grains closer than the cut-off (dustcampaign.analysis.fragments)"
    assert deck.count(renamed) == 1
    integrator = "fix             integrate all nve/sphere/dust\n"
    assert deck.count(integrator) == 1
    return deck.replace(renamed, renamed.replace("dustcampaign.analysis.fragments", "dustcampaign.fragments")).replace(
        integrator, "fix             integrate all nve/sphere\n")


def _campaign_specs(repo_root, name):
    from dustcampaign.workflow.sweep import sweep_material

    path = repo_root / "campaigns" / f"{name}.yaml"
    sweep = load_sweep(path)
    return expand(sweep, sweep_material(sweep, path))


@pytest.mark.parametrize("name", sorted(BEFORE_TWO_SIZES))
def test_equal_size_campaigns_keep_their_run_ids_and_decks(repo_root, name):
    from dustcampaign.workflow.runner import deck_parameters

    specs = _campaign_specs(repo_root, name)
    ids = [spec.run_id(FIXED_VERSIONS) for spec in specs]
    decks = [_digest([_as_before_relayout(render_deck("collision.lmp.j2", deck_parameters(spec, spec.total_grains)))])
             for spec in specs]
    assert {"ids": _digest(ids), "first": ids[:2], "decks": _digest(decks)} == BEFORE_TWO_SIZES[name]
    assert all(spec.projectile_grains is None and "projectile_grains" not in spec.model_dump() for spec in specs)


def test_equal_size_scene_data_is_as_before(repo_root, tmp_path):
    import hashlib

    from dustcampaign.assembly.aggregate import build_aggregate, save_aggregate
    from dustcampaign.workflow.runner import DATA_FILE, prepare_run

    spec = _campaign_specs(repo_root, "smoke")[0]
    built = build_aggregate(spec.n_grains, spec.filling_factor, spec.aggregate_seed, spec.material_obj())
    home = prepare_run(spec, save_aggregate(built, tmp_path / "agg.h5"), tmp_path)
    assert hashlib.sha256((tmp_path / DATA_FILE).read_bytes()).hexdigest()[:16] == SMOKE_FIRST_SCENE_DATA
    assert home.tolist() == [0] * 100 + [1] * 100


TWO_SIZES = BASE.replace("  n_grains: [20, 40]\n", "  n_grains: [40]\n  projectile_grains: [40, 20, 10]\n")


def test_a_projectile_of_the_targets_size_is_the_equal_size_run(tmp_path):
    two = expand(load_sweep(write(tmp_path, TWO_SIZES)), SILICA)
    equal = expand(load_sweep(write(tmp_path, BASE.replace("[20, 40]", "[40]"))), SILICA)
    assert len(two) == 3 * len(equal) == 3 * 3 * 2 * 2
    same = [spec for spec in two if spec.projectile_grains is None]
    assert [s.run_id(FIXED_VERSIONS) for s in same] == [s.run_id(FIXED_VERSIONS) for s in equal]
    others = [spec for spec in two if spec.projectile_grains is not None]
    assert sorted({(s.target_grains, s.projectile_n, s.total_grains) for s in others}) == [(40, 10, 50), (40, 20, 60)]
    assert len({s.run_id(FIXED_VERSIONS) for s in others}) == len(others) == 24
    assert others[0].identity()["projectile_grains"] in (10, 20)
    # orientation first, then the target, the largest projectile first
    assert [(s.orientation_seed, s.projectile_n) for s in two[:7]] == [(0, 40)] * 6 + [(0, 20)]
    assert "N=40+20" in next(s for s in two if s.projectile_n == 20).label()


def test_a_projectile_axis_zips_with_the_targets(tmp_path):
    text = BASE.replace("  n_grains: [20, 40]\n", "  n_grains: [30, 40]\n  projectile_grains: [10, 20]\n")
    runs = expand(load_sweep(write(tmp_path, text + "zip: [[n_grains, projectile_grains]]\n")), SILICA)
    assert sorted({(r.n_grains, r.projectile_n) for r in runs}) == [(30, 10), (40, 20)]
    with pytest.raises(DustError, match="projectile_grains, which axes does not give"):
        load_sweep(write(tmp_path, BASE + "zip: [[n_grains, projectile_grains]]\n"))


@pytest.mark.parametrize(("value", "detail"), [("[]", "at least one value"), ("[1]", "greater than or equal to 2"),
                                               ("[20, 20]", "twice"), ("300", "valid list")])
def test_projectile_axis_is_checked(tmp_path, value, detail):
    with pytest.raises(DustError, match=detail) as info:
        load_sweep(write(tmp_path, BASE.replace("  n_grains: [20, 40]\n", f"  n_grains: [40]\n  projectile_grains: "
                                                                           f"{value}\n")))
    assert "axes.projectile_grains" in str(info.value)


def test_mass_ratio_campaign(repo_root):
    specs = _campaign_specs(repo_root, "mass_ratio")
    assert len(specs) == 80
    assert sorted({(s.n_grains, s.projectile_n) for s in specs}) == [(2500, n) for n in (150, 300, 625, 1250, 2500)]
    assert sorted({s.velocity for s in specs}) == [5.0, 10.0, 20.0, 30.0]
    assert {s.damping_ratio for s in specs} == {1.0} and {s.orientation_seed for s in specs} == {0, 1, 2, 3}
    paper = {spec.run_id(FIXED_VERSIONS): spec for spec in _campaign_specs(repo_root, "paper")}
    # the equal-size runs at the paper's velocities are the paper's own runs, and its protocol is the paper's
    shared = [s for s in specs if s.run_id(FIXED_VERSIONS) in paper]
    assert len(shared) == 3 * 4 and {s.velocity for s in shared} == {10.0, 20.0, 30.0}
    assert all(s.numerics == next(iter(paper.values())).numerics for s in specs)


# The run ids of every committed campaign, at fixed versions, as the sweep defaults of the records' time give
# them: a change of a default (or of what enters a run's identity) moves these, and the committed campaigns
# would then no longer find their runs. (sha256 of the ids joined by spaces, first 16 hex digits; run count.)
PINNED_CAMPAIGN_IDS = {
    "identified": (180, "475d4f87a4908b00"),
    "mass_ratio": (80, "e95f416052438504"),
    "paper": (450, "09ede77c919d9897"),
    "reduced": (135, "9e456071fea18082"),
    "scaling": (160, "85dadeabdc028e55"),
    "smoke": (16, "9aad54e1b1f4452b"),
    "table1": (20, "c190a4989937cc6a"),
}


def test_committed_campaigns_keep_their_run_ids(repo_root):
    import hashlib

    from dustcampaign.workflow.sweep import sweep_material

    versions = {"code": "pinned", "engine": "pinned"}
    got = {}
    for path in sorted((repo_root / "campaigns").glob("*.yaml")):
        sweep = load_sweep(path)
        ids = [spec.run_id(versions) for spec in expand(sweep, sweep_material(sweep, path))]
        got[path.stem] = (len(ids), hashlib.sha256(" ".join(ids).encode()).hexdigest()[:16])
    assert got == PINNED_CAMPAIGN_IDS


def test_the_committed_paper_records_are_the_expansion_of_its_sweep(repo_root):
    """Each of the 450 records in results/paper is a run of campaigns/paper.yaml: its id is the sweep's
    spec hashed with the record's own versions (those of the code and engine that made it)."""
    import gzip
    import json

    from dustcampaign.workflow.sweep import sweep_material

    committed = json.loads((repo_root / "results" / "paper" / "campaign.json").read_text())["run_ids"]
    first = sorted((repo_root / "results" / "paper" / "runs").glob("*.json.gz"))[0]
    versions = json.loads(gzip.open(first).read())["record"]["versions"]
    path = repo_root / "campaigns" / "paper.yaml"
    sweep = load_sweep(path)
    assert sorted(spec.run_id(versions) for spec in expand(sweep, sweep_material(sweep, path))) == sorted(committed)
    assert len(set(committed)) == 450


# ---- renamed numerics keys: the old name is read as the new one, with a warning ----

RENAMED = [("friction_mode", "friction", "kinetic", "friction kinetic sliding on &"),
           ("spring_damping", "spring_damping_ratio", 0.5, "spring_damping 2.5e-10 &")]  # 0.5 x A = 0.5 x 5e-10 s


@pytest.mark.parametrize(("old", "new", "value", "deck_line"), RENAMED)
def test_an_old_numerics_name_gives_the_new_names_specs_and_decks(tmp_path, old, new, value, deck_line):
    import warnings

    from dustcampaign.errors import DustWarning

    with pytest.warns(DustWarning, match=rf"sweep.yaml:line 10: key 'numerics.{old}' is now called 'numerics.{new}'"):
        old_runs = expand(load_sweep(write(tmp_path, BASE + f"  {old}: {value}\n")), SILICA)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the new name: no warning
        new_runs = expand(load_sweep(write(tmp_path, BASE + f"  {new}: {value}\n")), SILICA)
    default = expand(load_sweep(write(tmp_path, BASE)), SILICA)
    assert [r.model_dump() for r in old_runs] == [r.model_dump() for r in new_runs] != [r.model_dump() for r in default]
    assert [r.run_id({}) for r in old_runs] == [r.run_id({}) for r in new_runs]
    assert pair_block(old_runs[1]) == pair_block(new_runs[1])
    assert f"                {deck_line}" in pair_block(new_runs[1]).splitlines()
    assert getattr(new_runs[1].numerics, new) == value


@pytest.mark.parametrize(("old", "new", "value", "deck_line"), RENAMED)
def test_a_sweep_setting_both_names_is_refused(tmp_path, old, new, value, deck_line):
    with pytest.raises(DustError, match=rf"key 'numerics.{old}' is the old name of 'numerics.{new}', which the file "
                                        rf"sets too; keep 'numerics.{new}' only"):
        load_sweep(write(tmp_path, BASE + f"  {old}: {value}\n  {new}: {value}\n"))


def test_a_stored_spec_keeps_the_records_names_and_reads_back():
    from dustcampaign.testing import run_spec
    from dustcampaign.workflow.sweep import RunSpec

    spec = run_spec()
    spec = spec.model_copy(update={"numerics": spec.numerics.model_copy(update={"friction": "kinetic",
                                                                                "spring_damping_ratio": 0.25})})
    stored = spec.model_dump(mode="json")["numerics"]
    assert (stored["friction_mode"], stored["spring_damping"]) == ("kinetic", 0.25)
    assert "friction" not in stored and "spring_damping_ratio" not in stored
    assert RunSpec.model_validate_json(spec.model_dump_json()) == spec


@pytest.mark.parametrize("campaign", ["paper", "mass_ratio"])
def test_committed_records_specs_give_their_run_ids(repo_root, campaign):
    """A committed record's spec, read as a RunSpec, hashes to the record's own run id with its versions:
    the committed records stay valid under the renamed numerics. (results/scaling/'s specs hold an early-stop
    key of an older schema, early_stop.kinetic_tolerance, and are read as records only.)"""
    import gzip
    import json

    from dustcampaign.workflow.sweep import RunSpec

    paths = sorted((repo_root / "results" / campaign / "runs").glob("*.json.gz"))[:3]
    assert len(paths) == 3
    for path in paths:
        record = json.loads(gzip.open(path).read())["record"]
        spec = RunSpec.model_validate({**record["spec"], "sweep": record["campaign"]})
        assert spec.run_id(record["versions"]) == record["run_id"] == path.name.split(".")[0]
