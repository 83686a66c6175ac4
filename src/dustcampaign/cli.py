"""The `campaign` command line: thin wrappers that parse flags and print results.

Each command delegates to one module; no physics or I/O logic lives here.
"""

from __future__ import annotations

import functools
import json
import os
import signal
import sys
import traceback
import warnings
from pathlib import Path

import click

from .channels import CHANNELS
from .errors import DustError, DustWarning
from .limits import MAX_GRAINS
from .model.contact_model import FRICTION_MODES
from .model.materials import derived_quantities, resolve_material


def user_errors(func):
    """Print any failure as one line on stderr and exit with code 2 (a DustError: its own code), no
    traceback; `campaign --debug COMMAND` prints the traceback as well."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except (click.ClickException, click.exceptions.Exit, click.exceptions.Abort):
            raise
        except DustError as exc:
            _fail(str(exc), exc.exit_code)
        except BrokenPipeError:  # `campaign table | head`: the reader is gone; stop quietly, as Unix tools do
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # the final flush goes nowhere
            sys.exit(128 + signal.SIGPIPE)
        except OSError as exc:  # a full disk, a read-only store, ...
            _fail(f"{exc.filename}: {exc.strerror}" if exc.filename and exc.strerror else f"{exc}", 2)
        except Exception as exc:
            _fail(f"unexpected {type(exc).__name__}: {exc} (`campaign --debug ...` shows where)", 2)

    return wrapper


def _fail(message: str, exit_code: int) -> None:
    ctx = click.get_current_context(silent=True)
    if ctx is not None and ctx.find_root().params.get("debug"):
        traceback.print_exc()
    click.echo(f"error: {'; '.join(line.strip() for line in message.splitlines() if line.strip())}", err=True)
    sys.exit(exit_code)


def warn(message: str) -> None:
    click.echo(f"warning: {message}", err=True)


_python_show_warning = warnings.showwarning


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """warnings.showwarning of the command line: a DustWarning as one `warning:` line, others as Python does."""
    if issubclass(category, DustWarning):
        warn(str(message))
    else:
        _python_show_warning(message, category, filename, lineno, file, line)


# ---------------------------------------------------------------------------
# options several commands take, declared once
# ---------------------------------------------------------------------------
def json_option(help: str = "print a JSON object in SI units"):
    return click.option("--json", "as_json", is_flag=True, help=help)


def store_option(default: str | None = "store", help: str = "store directory"):
    return click.option("--store", "store_dir", default=default, show_default=default is not None, help=help)


def records_option(help: str):
    return click.option("--records", "records_dir", type=click.Path(file_okay=False), default=None, help=help)


def campaign_option(help: str):
    return click.option("--campaign", "names", multiple=True, help=help)


material_option = click.option("--material", "material_path", default=None,
                               help="silica (default), ice, or a material YAML file")
youngs_factor_option = click.option(
    "--youngs-factor", type=click.FloatRange(min=0, min_open=True), default=1.0, show_default=True,
    help="a factor on the material's Young's modulus; runs use the sweep's numerics.youngs_modulus_factor "
         "(0.5 by default: the paper's implementation used half of Y)")


def material_with_factor(material_path: str | None, youngs_factor: float):
    """The material of --material with --youngs-factor on its Young's modulus, and the line that says which Y
    its values are computed with (both `materials` and `contact-check` print it)."""
    from .workflow.sweep import Numerics

    material = resolve_material(material_path)
    material = material.with_factor(material.youngs_modulus_factor * youngs_factor)
    runs = Numerics.model_fields["youngs_modulus_factor"].default
    which = ("the measured Y, as the paper quotes its values" if material.youngs_modulus_factor == 1
             else f"{material.youngs_modulus_factor:g} x the measured Y")
    line = (f"Young's modulus factor {material.youngs_modulus_factor:g} ({which}; runs use the sweep's "
            f"youngs_modulus_factor, {runs:g} unless set: --youngs-factor {runs:g} gives their values)")
    return material, line


def hours_text(hours: float, prefix: str = "") -> str:
    """A duration for people: `2.27 hours`, or in minutes below an hour (`11 minutes`, not `0.18 hours`);
    `prefix` "core-" for core-hours."""
    if hours >= 1:
        return f"{hours:.2f} {prefix}hours"
    return f"{hours * 60:.2g} {prefix}minutes"


def echo_json(data: object, indent: int | None = 2) -> None:
    click.echo(json.dumps(data, indent=indent))


def echo_rows(title: str, rows: list[tuple[str, ...]], justify: str = "lrl") -> None:
    """A title line, then the rows as a borderless table (rich), indented, one column a field;
    `justify`: l or r for each column (the last letter for the columns beyond)."""
    from rich.console import Console
    from rich.padding import Padding
    from rich.table import Table

    table = Table(show_header=False, box=None, pad_edge=False, padding=(0, 1))
    for k in range(max((len(row) for row in rows), default=0)):
        table.add_column(justify="right" if justify[min(k, len(justify) - 1)] == "r" else "left")
    for row in rows:
        table.add_row(*row)
    console = Console(highlight=False, width=1000)  # a pipe: no wrapping
    with console.capture() as captured:
        console.print(Padding(table, (0, 0, 0, 2), expand=False))
    click.echo(title)
    for line in captured.get().splitlines():  # rich pads every line to the widest: end each at its text
        click.echo(line.rstrip())


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="dustcampaign")
@click.option("--debug", is_flag=True, help="on an error, print its traceback too")
def main(debug: bool) -> None:
    """Simulation campaigns of colliding dust aggregates on LIGGGHTS."""
    warnings.showwarning = _show_warning


# ---------------------------------------------------------------------------
# campaign materials
# ---------------------------------------------------------------------------
_MATERIAL_ROWS = [
    # key, label, unit, scale for the table
    ("indentation_modulus_Pa", "indentation modulus M = Y/(1-nu^2)", "GPa", 1e-9),
    ("grain_mass_kg", "grain mass m", "kg", 1.0),
    ("e_break_J", "break-up energy E_break (Eq. 14)", "aJ", 1e18),
    ("equilibrium_overlap_m", "equilibrium overlap delta_0", "nm", 1e9),
    ("contact_radius_m", "contact radius a(delta_0) (Eq. 2)", "nm", 1e9),
    ("adhesive_force_N", "adhesive force 2 pi gamma r (Eq. 6)", "uN", 1e6),
    ("sliding_force_N", "sliding yield force (Eq. 9)", "uN", 1e6),
    ("rolling_torque_Nm", "rolling yield torque (Eq. 11)", "fN m", 1e15),
    ("twisting_torque_Nm", "twisting yield torque (Eq. 12)", "fN m", 1e15),
    ("rayleigh_time_s", "Rayleigh time T_R", "ns", 1e9),
]
_COLLISION_ROWS = [  # with --n (and --velocity)
    ("aggregate_radius_m", "aggregate radius R", "um", 1e6),
    ("collision_energy_J", "collision energy E (Eq. 13)", "pJ", 1e12),
    ("separation_energy_J", "separation energy E_sep, N_c = N (Eq. 15)", "fJ", 1e15),
    ("passage_time_s", "passage time t_pass = R/v (Eq. 19)", "us", 1e6),
]


@main.command("materials")
@material_option
@youngs_factor_option
@click.option("--n", "n_grains", type=click.IntRange(min=1), default=None, help="grains per aggregate")
@click.option("--velocity", type=click.FloatRange(min=0, min_open=True), default=None, help="relative velocity [m/s]")
@click.option("--phi", "filling_factor", type=click.FloatRange(0, 0.74, min_open=True), default=0.28,
              show_default=True, help="filling factor")
@json_option()
@user_errors
def materials_cmd(material_path, youngs_factor, n_grains, velocity, filling_factor, as_json):
    """Print a material's derived quantities (paper Eqs. 2, 6, 9-15, 19)."""
    material, factor_line = material_with_factor(material_path, youngs_factor)
    summary = derived_quantities(material, n_grains, velocity, filling_factor)
    if as_json:
        echo_json(summary | {"youngs_modulus_factor": material.youngs_modulus_factor})
        return
    echo_rows(f"material: {material.name}\n{factor_line}",
              [(label, f"{summary[key] * scale:.5g}", unit) for key, label, unit, scale in _MATERIAL_ROWS + _COLLISION_ROWS
               if key in summary])


# ---------------------------------------------------------------------------
# campaign aggregate build | inspect
# ---------------------------------------------------------------------------
@main.group("aggregate")
def aggregate_group() -> None:
    """Build and inspect dust aggregates (paper §2.3)."""


@aggregate_group.command("build")
@click.option("--n", "n_grains", type=click.IntRange(max=MAX_GRAINS), required=True,
              help="number of grains N (>= 2)")
@click.option("--phi", "filling_factor", type=float, default=0.28, show_default=True, help="filling factor")
@click.option("--seed", type=int, default=0, show_default=True, help="random seed of the construction")
@material_option
@click.option("--no-relax", is_flag=True, help="skip the relaxation in the engine")
@click.option("-o", "--output", type=click.Path(dir_okay=False), required=True, help="aggregate file (.h5)")
@user_errors
def aggregate_build_cmd(n_grains, filling_factor, seed, material_path, no_relax, output):
    """Build an aggregate of N grains and write it to an HDF5 file."""
    from .assembly.aggregate import build_aggregate, save_aggregate

    material = resolve_material(material_path)
    agg = build_aggregate(n_grains, filling_factor, seed, material)
    if not no_relax:
        from .assembly.relax import relax_aggregate

        agg = relax_aggregate(agg)
    save_aggregate(agg, output)
    s = agg.summary()
    click.echo(f"wrote {output}: {s['n_grains']} grains, {s['n_contacts']} contacts, "
               f"phi(0.8R) = {s['filling_factor']:.4f}, relaxed = {s['relaxed']}")


_AGGREGATE_ROWS = [
    # key, label[, unit, scale]: without a unit, a count or a ratio
    ("n_grains", "grains N"),
    ("grain_radius_m", "grain radius r", "um", 1e6),
    ("radius_m", "construction radius R", "um", 1e6),
    ("target_filling_factor", "filling factor (target)"),
    ("filling_factor", "filling factor (measured in 0.8 R)"),
    ("n_contacts", "contacts"),
    ("contacts_per_grain", "contacts / N"),
    ("mean_coordination", "mean coordination"),
    ("n_components", "connected components"),
    ("max_overlap_m", "max overlap", "nm", 1e9),
    ("mean_overlap_m", "mean overlap", "nm", 1e9),
    ("equilibrium_overlap_m", "equilibrium overlap delta_0", "nm", 1e9),
]


@aggregate_group.command("inspect")
@click.argument("path", type=click.Path(dir_okay=False))
@json_option()
@user_errors
def aggregate_inspect_cmd(path, as_json):
    """Print an aggregate file's size, filling factor, contacts and connectivity."""
    from .assembly.aggregate import load_aggregate

    s = load_aggregate(path).summary()
    if as_json:
        echo_json(s)
        return
    rows = [(label, f"{s[key] * scale:.6g}", unit) for key, label, unit, scale in
            ((*row, "", 1) if len(row) == 2 else row for row in _AGGREGATE_ROWS)]
    rows.append(("filling in shells 0.2R..0.8R (0.1R)", ", ".join(f"{v:.3f}" for v in s["radial_shell_filling"]), ""))
    echo_rows(f"aggregate {path} ({s['builder']}, seed {s['seed']}, material {s['material']}, "
              f"relaxed: {'yes' if s['relaxed'] else 'no'})", rows)


# ---------------------------------------------------------------------------
# campaign analyze
# ---------------------------------------------------------------------------
@main.command("analyze")
@click.argument("run_dir", type=click.Path(exists=True))
@click.option("--time", "at_time", type=float, default=2e-6, show_default=True, help="Table 1 time [s]")
@click.option("--channel", "channels", multiple=True, metavar="CH=NAME",
              help=f"thermo column of a channel ({' '.join(CHANNELS)}), or E_pot=NAME; repeatable")
@json_option()
@user_errors
def analyze_cmd(run_dir, at_time, channels, as_json):
    """Fragments (X, N_s, N1, N2), energy channels and the Table 1 balance of one run."""
    from .analysis.summary import analyze_run, channel_names_from_options
    from .store.store import verify_run_dir

    path = Path(run_dir)
    verify_run_dir(path)
    result = analyze_run(path / "run.h5" if path.is_dir() else path, at_time,
                         names=channel_names_from_options(channels))
    if as_json:
        echo_json(result)
        return
    click.echo(f"{result['run']}: {result['n_frames']} frames, {result['n_atoms']} grains, "
               f"t_end = {result['final_time'] * 1e6:.4g} us, outcome {result['outcome']}")
    click.echo(f"  X = {result['final_X']:.4f}  N_s = {result['final_Ns']:.4f}  "
               f"N1 = {result['N1']}  N2 = {result['N2']}  fragments = {result['n_fragments']}")
    t1 = result["table1"]
    echo_rows(f"  Table 1 at {t1['time'] * 1e6:.4g} us (pJ):",
              [(f"  {key}", "n/a" if t1.get(key) is None else f"{t1[key] * 1e12:.5g}")
               for key in (*CHANNELS, "sum", "E", "E_kin", "E_rot", "E_pot", "E_diss", "E_fin")])
    ce = result["closure_error"]
    click.echo(f"  closure error {'n/a' if ce is None else f'{ce:.3e}'}")
    for note in result["notes"]:
        click.echo(f"  note: {note}")


# ---------------------------------------------------------------------------
# campaign plot
# ---------------------------------------------------------------------------
@main.command("plot")
@click.argument("run_dir", type=click.Path())
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False), default=None,
              help="directory for the PNGs (default: RUN_DIR/figures)")
@click.option("--times", default=None, metavar="T1,T2,...",
              help="density-map times after the first frame [s] (default: those of 0,1e-6,2e-6,3e-6 in the run)")
@user_errors
def plot_cmd(run_dir, out_dir, times):
    """Write fragments.png, energy.png and density.png of one run (paper Figs. 3-5, 9, 10)."""
    from .report.plots import parse_times, plot_run
    from .store.store import verify_run_dir

    verify_run_dir(Path(run_dir))
    result = plot_run(run_dir, out_dir, parse_times(times) if times is not None else None)
    for path in result["files"].values():
        click.echo(f"wrote {path}")


# ---------------------------------------------------------------------------
# campaign snapshot
# ---------------------------------------------------------------------------
@main.command("snapshot")
@click.argument("run_dir", type=click.Path())
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False), default=None,
              help="directory for the PNGs (default: RUN_DIR/snapshots)")
@click.option("--times", default=None, metavar="T1,T2,...", help="times after the first frame [s], each drawn "
              "from the nearest frame (default: those of Fig. 2's 0,2e-6,4e-6,1e-5,5e-5 in the run, and its end)")
@click.option("--color", type=click.Choice(["speed", "home", "fragment"]), default="speed", show_default=True,
              help="grain colour: speed |v|, home aggregate, or fragment in that frame")
@click.option("--movie", type=click.Path(dir_okay=False), default=None,
              help="also write every frame as a movie (.gif; .mp4 needs ffmpeg)")
@click.option("--renderer", type=click.Choice(["auto", "ovito", "matplotlib"]), default="auto", show_default=True,
              help="OVITO's spheres, or a matplotlib slab through the collision axis (auto: OVITO if installed)")
@user_errors
def snapshot_cmd(run_dir, out_dir, times, color, movie, renderer):
    """Pictures of one run's grains at given times (paper Fig. 2), from its run.h5."""
    from .report.plots import parse_times
    from .report.snapshot import snapshot_run
    from .store.store import verify_run_dir

    verify_run_dir(Path(run_dir))
    result = snapshot_run(run_dir, out_dir, parse_times(times) if times is not None else None, color=color,
                          renderer=renderer, movie=movie)
    if result["note"]:
        warn(result["note"])
    for p in result["panels"]:
        click.echo(f"t = {p['requested'] * 1e6:.4g} us: frame {p['index']} at {p['time'] * 1e6:.4g} us -> {p['path']}")
    for key in ("row", "movie"):
        if result[key] is not None:
            click.echo(f"wrote {result[key]}")
    click.echo(f"renderer {result['renderer']}, {result['seconds']:.1f} s")


# ---------------------------------------------------------------------------
# campaign run | status
# ---------------------------------------------------------------------------
@main.command("run")
@click.argument("sweep", type=click.Path(dir_okay=False))
@store_option(default=None, help="store directory (default: `store:` in the sweep, else store/ beside the sweep file)")
@click.option("--executor", type=click.Choice(["local", "dask", "slurm"]), default="local", show_default=True)
@click.option("--workers", type=click.IntRange(min=1), default=None, help="local processes (default: cores)")
@click.option("--scheduler", default=None, help="Dask scheduler address tcp://HOST:PORT (with --executor dask)")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Slurm jobs at most, one run at a time each (default: cluster.jobs in the sweep, else 4)")
@click.option("--partition", default=None, help="Slurm partition (default: cluster.partition, else Slurm's)")
@click.option("--walltime", default=None, metavar="HH:MM:SS",
              help="of each Slurm job (default: cluster.walltime, else 01:00:00)")
@click.option("--memory", default=None, metavar="SIZE", help="of each Slurm job (default: cluster.memory, else 2GB)")
@click.option("--mpi-ranks", type=click.IntRange(min=1), default=None,
              help="MPI ranks per run, on Slurm the tasks of a job (default: cluster.mpi_ranks, else 1)")
@click.option("--retry-failed", is_flag=True, help="run the failed runs again")
@click.option("--dry-run", is_flag=True, help="print the runs to do and their cost, learned from the finished runs "
              "of the store and of run records (--records, results/) of the same protocol; a size none measured gets "
              "a short engine probe on its relaxed aggregate, kept in the user's cache; run nothing else")
@click.option("--probe/--no-probe", default=None, help="with --dry-run: probe the engine built here even where another "
              "engine's runs measured a size / never probe, assume a throughput where nothing measured one")
@json_option("with --dry-run: print a JSON object")
@click.option("-v", "--verbose", is_flag=True, help="print each run's simulated time")
@records_option("run records (RECORDS/<campaign>/runs/): a run with a valid record is not run, "
                "and every done run gets its record")
@user_errors
def run_cmd(sweep, store_dir, executor, workers, scheduler, jobs, partition, walltime, memory, mpi_ranks,
            retry_failed, dry_run, probe, as_json, verbose, records_dir):
    """Expand SWEEP (YAML) into runs and carry out those not yet in the store (or in --records)."""
    from rich.console import Console

    from .workflow.campaign import Settings, conclude, export_records, run_campaign

    if dry_run:
        _dry_run(sweep, store_dir, records_dir, retry_failed, probe, as_json, executor, workers)
        return
    settings = Settings(store_dir, records_dir, executor, workers, scheduler, retry_failed=retry_failed, verbose=verbose,
                        cluster={"mpi_ranks": mpi_ranks, "jobs": jobs, "partition": partition, "walltime": walltime,
                                 "memory": memory})
    console = Console(stderr=True)
    plan, results = run_campaign(sweep, settings, console)
    export_records(plan, console)  # with --records
    status = conclude(plan, results, console)
    problems = []
    if status["failed"]:
        problems.append(f"{status['failed']} of {status['total']} runs failed, the first: {status['first_failure']} "
                        "(rerun them with --retry-failed)")
    if status["not_done"]:
        run_id, reason = next(iter(status["not_done"].items()))
        problems.append(f"{len(status['not_done'])} of {status['total']} runs not done here, the first {run_id}: "
                        f"{reason}; run the sweep again later (`campaign status` counts what is running)")
    if problems:
        raise DustError("; ".join(problems), exit_code=1)


def _dry_run(sweep, store_dir, records_dir, retry_failed, probe, as_json, executor, workers) -> None:
    """`campaign run --dry-run`: the runs to do and what they cost (workflow/cost.py), each step said as it begins."""
    from .workflow.campaign import plan_campaign
    from .workflow.cost import done_where, dry_run

    def progress(text: str) -> None:
        if not as_json:
            click.echo(text, err=True)

    plan = plan_campaign(sweep, store_dir, need_engine=False)
    unique = len(set(plan.run_ids))
    progress(f"{Path(sweep).name}: {unique} runs" + ("" if plan.versions["engine"] else
             " (engine not built: a run's id needs its version, so none counts as done; `campaign engine build`)"))
    report = dry_run(plan, retry_failed, probe, records_dir=records_dir, progress=progress)
    if as_json:
        echo_json(report)
        return
    if report["engine_built"]:
        click.echo(f"{report['runs']} runs: {done_where(report, plan.store, records_dir)}, {report['to_run']} to run")
    else:
        click.echo(f"{report['runs']} runs, all to run (engine not built)")
    learned = "; ".join(f"{count} in {source}" for source, count in report["learned_from"].items())
    click.echo(f"finished runs to learn from: {learned or 'none'} (those of the same protocol are used, as said below)")
    for n, size in report["sizes"].items():
        click.echo(f"  N = {n}: {size['runs']} runs, {size['core_seconds_per_run'] / 60:.3g} core-minutes each")
        click.echo(f"    throughput {size['throughput_particle_steps_per_s']:.3g} particle-steps/s per core: "
                   f"{size['throughput_source']}")
        click.echo(f"    simulated time {size['simulated_time_s'] * 1e6:.3g} us per run (mean): "
                   f"{size['simulated_time_source']}")
    click.echo(f"total: {hours_text(report['total_core_hours'], 'core-')}")
    if executor == "local":
        processes = workers or os.cpu_count() or 1
        click.echo(f"  at least {hours_text(report['total_core_hours'] / processes)} of wall time with {processes} "
                   "local worker(s), one run per core, if nothing else uses the cores")


@main.command("status")
@store_option()
@json_option("print a JSON object")
@records_option("run records: a run with a valid record counts as done; their campaigns are counted "
                "too, with or without a store")
@user_errors
def status_cmd(store_dir, as_json, records_dir):
    """Count the done, failed, pending and damaged runs of every campaign recorded in the store (and
    in --records), and those running now."""
    from .store.source import counting_source
    from .store.store import Store
    from .workflow.campaign import status_line

    source = counting_source(Store(store_dir), records_dir)
    status = source.status()
    for note in source.notes():
        warn(note)
    if as_json:
        echo_json(status, indent=None)
        return
    click.echo(f"{status_line(status)} runs in {' and '.join(source.places())}")
    for run_id, reason in source.damaged().items():
        click.echo(f"  damaged {run_id}: {reason}")


@main.command("table")
@store_option()
@click.option("-o", "--output", type=click.Path(dir_okay=False), default=None,
              help="CSV file (default: STORE/tables/campaign.csv)")
@campaign_option("campaign name (repeatable; default: every one); a run two campaigns share has a row in each")
@json_option("print the rows as JSON instead of a table")
@records_option("read run records (RECORDS/<campaign>/runs/) instead of a store; "
                "the CSV goes to RECORDS/tables/campaign.csv by default")
@user_errors
def table_cmd(store_dir, output, names, as_json, records_dir):
    """Analyse every finished run of each campaign in the store (or every record) into one table (one row
    per run and campaign)."""
    from pathlib import Path

    from .report.results import records_table, table_records, write_table
    from .store.source import campaigns_results, reading_source

    source = reading_source(store_dir, records_dir)
    for problem in source.warnings():
        warn(problem)
    source.check()
    known_names(names, source.campaign_names(), source.where)
    results, skipped, unreadable = campaigns_results(source, list(names) or source.campaign_names())
    for problem in unreadable.values():
        warn(f"{problem}; its runs are left out")
    warn_skipped(skipped)
    source.check_found(results, skipped)
    table = records_table(results)
    path = write_table(table, Path(output) if output else source.tables_dir / "campaign.csv")
    if as_json:
        echo_json(table_records(table), indent=1)
        return
    shown = {"campaign": "campaign", "material": "material", "n_grains": "N", "impact_parameter": "b",
             "velocity": "v", "damping_ratio": "A", "orientation_seed": "seed", "E_over_Esep": "E/E_sep",
             "final_X": "X", "final_Ns": "N_s", "n_fragments": "fragments", "outcome": "outcome",
             "closure_error": "closure"}
    click.echo(table[list(shown)].rename(columns=shown).to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    click.echo(f"{len(table)} runs; written to {path}  (b: impact parameter / sum of the aggregates' radii; v [m/s]; "
               "A: damping ratio)")


def known_names(names, known: list[str], where) -> None:
    """DustError naming the campaigns of `where` if one of `names` is not among them."""
    unknown = [name for name in names if name not in known]
    if unknown:
        raise DustError(f"{where}: no campaign {unknown[0]!r} here (there are: {', '.join(known) or 'none'})")


def warn_misnamed(records_dir: str) -> None:
    """A warning for each folder of a records directory that looks like a campaign's but cannot be named so."""
    from .store.records import Records

    for problem in Records(records_dir).warnings():
        warn(problem)


def warn_skipped(skipped: dict[str, str], campaign: str | None = None) -> None:
    """One warning naming every damaged run left out of a table, and what reruns them."""
    if skipped:
        where = f"campaign {campaign}: " if campaign else ""
        runs = "; ".join(f"{run_id} ({reason})" for run_id, reason in skipped.items())
        warn(f"{where}left out {len(skipped)} damaged run(s), which `campaign run SWEEP` runs again: {runs}")


@main.command("figures")
@store_option()
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False), default="figures", show_default=True,
              help="directory; each campaign gets OUT/<campaign>/")
@campaign_option("campaign name (repeatable; default: every one in the store)")
@click.option("--samples", type=click.IntRange(min=0), default=200, show_default=True,
              help="bootstrap resamples for the uncertainties of alpha and beta")
@records_option("read run records (RECORDS/<campaign>/runs/) instead of a store")
@user_errors
def figures_cmd(store_dir, out_dir, names, samples, records_dir):
    """Regenerate every figure and table of each campaign from the store (or from run records):
    Figs. 6-8, S(alpha), Table 1 and the scaling fit."""
    from pathlib import Path

    from .report.figures import campaign_figures
    from .report.results import records_series, records_table
    from .store.settings import mixed_settings
    from .store.source import reading_source

    source = reading_source(store_dir, records_dir)
    for problem in source.warnings():
        warn(problem)
    source.check(need_campaigns=not names)
    mixed = {}
    for name in list(names) or source.campaign_names():
        try:
            results, skipped = source.finished(name)
        except DustError as exc:
            warn(f"{exc}; campaign {name} skipped")
            continue
        warn_skipped(skipped, name)
        if not results:
            click.echo(f"{name}: no {source.held}; skipped")
            continue
        mixed[name] = mixed_settings([result["spec"] for result in results])
        if mixed[name]:
            warn(f"campaign {name}: left out, its run records are of more than one sweep ({mixed[name]})")
            continue
        table = records_table(results)
        run_dirs = {result["run_id"]: result["run_dir"] for result in results if result["run_dir"] is not None}
        files = campaign_figures(table, Path(out_dir) / name, name, samples=samples, series=records_series(results),
                                 run_dirs=run_dirs or None)
        _report_figures(name, table, files, Path(out_dir))
    if any(mixed.values()):
        raise DustError(f"{sum(map(bool, mixed.values()))} campaign(s) left out (above)", exit_code=1)


def _report_figures(name, table, files, out_dir) -> None:
    click.echo(f"{name}: {len(table)} runs -> {out_dir / name}/ ({len(files)} files)")
    fit_md = files.get("fit_md")
    if fit_md is not None:
        for line in fit_md.read_text().splitlines()[2:]:
            click.echo(f"  {line}")


@main.command("report")
@click.option("--records", "records_dir", type=click.Path(file_okay=False), default="results", show_default=True,
              help="run records (RECORDS/<campaign>/runs/); no store is read")
@click.option("-o", "--output", default=None, help="the report (default: RECORDS/REPORT.md; figures in its folder's report/)")
@click.option("--samples", type=click.IntRange(min=2), default=200, show_default=True,
              help="bootstrap resamples for the uncertainties of alpha and beta")
@user_errors
def report_cmd(records_dir, output, samples):
    """Write the paper report (REPORT.md: Figs. 6-11, Table 1, alpha and beta, against the paper) from run records."""
    from .report.paper_report import build_report

    warn_misnamed(records_dir)
    out = build_report(records_dir, output, samples=samples)
    click.echo(f"{out['output']}: {len(out['campaigns'])} campaign(s), {len(out['figures'])} figures in "
               f"{out['json'].parent}/ ({out['seconds']:.0f} s)")
    for problem in out["problems"]:
        warn(problem)
    if out["problems"]:
        raise DustError(f"{out['output']}: written without {len(out['problems'])} part(s) (above)", exit_code=1)


@main.command("export")
@click.argument("source", type=click.Path(exists=True))
@click.option("--to", "records_dir", type=click.Path(file_okay=False), required=True,
              help="records directory (each campaign gets TO/<campaign>/)")
@campaign_option("campaign name (repeatable; default: the sweep's, or every one in the store)")
@user_errors
def export_cmd(source, records_dir, names):
    """Write the run record of every done run of a campaign (SOURCE: a sweep file, or a store) to
    TO/<campaign>/runs/<run-id>.json.gz; a run that already has a valid record keeps it. The frames of one
    run, the one the paper's Figs. 2-5 show, go to TO/<campaign>/frames/<run-id>.h5."""
    from pathlib import Path

    from .store.records import export_campaign
    from .store.store import Store

    if Path(source).is_file():
        from .workflow.campaign import plan_campaign

        plan = plan_campaign(source)
        store, names = plan.store, list(names) or [plan.name]
    else:
        store = Store(source)
        names = list(names) or store.campaign_names()
    if not names:
        raise DustError(f"{source}: no campaign recorded in this store (run `campaign run SWEEP` first)")
    left_out = 0
    for name in names:
        out = export_campaign(store, name, Path(records_dir))
        click.echo(f"{name}: {len(out['written'])} records written, {len(out['kept'])} kept -> "
                   f"{Path(records_dir) / name}/runs/")
        if out["frames"] is not None:
            click.echo(f"{name}: frames of the figure run (Figs. 2-5) -> {out['frames']}")
        for run_id, reason in out["skipped"]:
            warn(f"campaign {name}: no record of {run_id}: {reason}")
        left_out += len(out["skipped"])
    if left_out:
        raise DustError(f"{left_out} run(s) left out of {records_dir} (above)", exit_code=1)


# ---------------------------------------------------------------------------
# campaign contact-check
# ---------------------------------------------------------------------------
@main.command("contact-check")
@material_option
@youngs_factor_option
@click.option("--mode", type=click.Choice(FRICTION_MODES), default="static", show_default=True,
              help="the friction law of the contact model (a sweep's numerics.friction)")
@click.option("--workdir", type=click.Path(file_okay=False), default=None,
              help="keep the scenes' decks and logs here (default: a temporary directory)")
@json_option("print the JSON list of scene results")
@user_errors
def contact_check_cmd(material_path, youngs_factor, mode, workdir, as_json):
    """Run the two-grain validation scenes through the engine; exit 0 only if all pass."""
    from .engine.contact_check import contact_check

    material, factor_line = material_with_factor(material_path, youngs_factor)
    results = contact_check(material, mode, workdir=workdir)
    if as_json:
        echo_json([res.to_dict() for res in results])
    else:
        echo_rows(f"contact check ({mode} friction, material {material.name}): {sum(res.passed for res in results)} "
                  f"of {len(results)} passed\n{factor_line}\nvalues in SI units; error: relative, or absolute "
                  "where the expected value is 0 or 1",
                  [("ok" if res.passed else "FAIL", res.name, f"measured {res.measured:.6g} {res.unit}".rstrip(),
                    f"expected {res.expected:.6g} {res.unit}".rstrip(), f"error {res.rel_error:.3g}",
                    f"(tolerance {res.tolerance:g})", res.note) for res in results], justify="llrrrll")
    if not all(res.passed for res in results):
        sys.exit(1)


# ---------------------------------------------------------------------------
# campaign engine
# ---------------------------------------------------------------------------
@main.group("engine")
def engine_group() -> None:
    """The dust engine, liggghts-dust, and libdustgraph.so: where they are, building them."""


@engine_group.command("build")
@user_errors
def engine_build_cmd():
    """Compile liggghts-dust and libdustgraph.so into the engine directory: $DUSTCAMPAIGN_ENGINE, else
    native/ of a source checkout, else the user cache (see `campaign engine info`)."""
    from .engine.launch import engine_version
    from .engine.native import ENGINE_NAME, build_engine

    target = build_engine()
    click.echo(f"built {target / ENGINE_NAME} ({engine_version(target / ENGINE_NAME)})")


@engine_group.command("info")
@user_errors
def engine_info_cmd():
    """Print where the engine is looked for, its sources, and its version once built; exit 1 when there is
    no usable engine (so that a script can test for one)."""
    from .engine.launch import engine_path, engine_version
    from .engine.native import engine_dir
    from .paths import NATIVE_SOURCE_DIR

    click.echo(f"engine directory: {engine_dir()}")
    click.echo(f"sources: {NATIVE_SOURCE_DIR}")
    try:
        click.echo(f"engine: {engine_version(engine_path())}")
    except DustError as exc:
        click.echo(f"engine: not usable ({exc})")
        raise SystemExit(1) from None


if __name__ == "__main__":
    main()
