"""results/REPORT.md from the run records alone: per campaign Figs. 6-11, Table 1, the alpha/beta fit with
bootstrap errors, X and N_s per set, passage times, each next to the paper's statement, and where we differ.

This module puts a campaign's section together from one unit per claim of the paper, each computing its numbers,
drawing its figure and writing its Markdown and verdict lines into the campaign's Section: design (the design
and model reading), exponents (alpha, beta), collapse (Figs. 6-8), fig9, fig10, table1, fig11, passage, figs2_5,
section31 and inputs; the paper's numbers are in paper_values. It reads run records (records.campaign_records)
and draws with figures/plots/scaling; it must not need a store or the engine, and it computes no physics of its
own beyond means, peaks and ratios of recorded series.
"""

from __future__ import annotations

import json
import math
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from ..errors import DustError
from ..io.atomic import write_text_atomic
from ..store.frames import campaign_excerpt
from ..store.records import Records, campaign_records
from ..store.settings import mixed_settings
from .collapse import add_figs6_8, add_sets_table, set_outcomes
from .design import add_design, add_reading, balanced_part
from .exponents import add_exponents_by_time, add_fit, add_x_and_size_fits
from .fig9 import add_fig9
from .fig10 import add_fig10
from .fig11 import add_fig11
from .figs2_5 import add_figs2_5
from .figures import campaign_figures
from .inputs import add_inputs
from .mass_ratio import has_two_sizes
from .mass_ratio_section import mass_ratio_section
from .paper_values import PAPER_ALPHA_RANGE, PAPER_BETA, PAPER_CAMPAIGN
from .passage import add_passage
from .results import records_series, records_table
from .section import STAND_IN_N, Section, equal_sizes
from .section31 import add_section31
from .statements import MATERIAL_FRACTION, RULE, SIGMAS
from .table1 import add_table1
from .text import plus_minus as _pm

__all__ = ["PAPER_CAMPAIGN", "build_report", "campaign_section", "set_outcomes", "write_report"]


def campaign_section(records_dir: Path, name: str, fig_root: Path, md_root: Path, samples: int = 200,
                     files: dict | None = None) -> dict:
    """One campaign's report section from its records: {"name", "markdown", "data", "differences",
    "figures"}, its PNGs (and the tables of figures.campaign_figures) in fig_root/<name>/. `files`: what
    figures.campaign_figures returned for these records, when it has been called already (else it is);
    "problems": one line for each part of it left out (a damaged frame excerpt; the whole campaign when
    its records are of more than one sweep)."""
    started = time.perf_counter()
    records, damaged = campaign_records(Path(records_dir), name)
    sec = Section(name, Path(fig_root) / name, Path(md_root))
    sec.add(f"## Campaign `{name}`", "")
    if not records:
        return _unreported(sec, "No readable run records.")
    mixed = mixed_settings([r["spec"] for r in records])
    if mixed:
        return _unreported(sec, f"Not reported: its run records are of more than one sweep ({mixed}), whose "
                                "runs do not average; export each sweep under a name of its own.",
                           f"campaign {name}: not reported, its run records are of more than one sweep ({mixed})")
    records, unmeasured = _with_outcome(records)
    records, held_back = balanced_part(records)
    table = records_table(records)
    by_id = {r["run_id"]: r for r in records}
    series = records_series(records)
    add_design(sec, table, damaged, held_back)
    add_reading(sec, records, table)
    damaged_excerpts: list[str] = []
    if files is None:
        excerpt, damaged_excerpts = campaign_excerpt(records_dir, name)
        files = campaign_figures(table, sec.fig_dir, name, samples=samples, series=series,
                                 run_dirs=dict([excerpt]) if excerpt else None)
    if has_two_sizes(table):
        mass_ratio_section(sec, table, [r["spec"] for r in records], files, Path(records_dir), samples, PAPER_CAMPAIGN)
    # the paper's statements are of equal sizes: a campaign of two sizes is judged on its equal-size runs
    equal = equal_sizes(table)
    add_fit(sec, table, files, samples)
    add_x_and_size_fits(sec, table, samples)
    add_exponents_by_time(sec, table, series)
    if equal.empty:
        sec.add("### Figs. 6-11, Table 1, Sect. 3.1", "", "Not compared: this campaign has no run of equal sizes, the "
                "paper's collisions.", "")
        sec.statements.not_compared("Figs. 6-11, Table 1, Sect. 3.1", "the statements about two equal aggregates", "",
                                    "no run of equal sizes in this campaign")
    else:
        add_figs6_8(sec, table, equal, series, files)
    add_sets_table(sec, table)
    if not equal.empty:
        add_fig9(sec, equal, series, files)
        add_fig10(sec, equal, by_id)
        add_table1(sec, equal)
        add_fig11(sec, equal, records)
    if "fig11" in files:
        sec.add(f"Every set: [{files['fig11'].name}]({os.path.relpath(files['fig11'], sec.md_root)}).", "")
        sec.figures.append(files["fig11"])
    add_passage(sec, table, by_id)
    add_figs2_5(sec, files, damaged_excerpts)
    if not equal.empty:
        add_section31(sec, equal, series)
    add_inputs(sec, table, by_id)
    _verdicts(sec)
    sec.data["seconds"] = time.perf_counter() - started
    return {"name": name, "markdown": "\n".join(sec.lines), "data": sec.data, "differences": sec.data["differences"],
            "detectable": sec.data["detectable"],
            "figures": [str(p) for p in sec.figures],
            "problems": [f"{problem}; Figs. 2-5 of campaign {name} left out" for problem in damaged_excerpts]
            + [f"campaign {name}: {problem}" for problem in unmeasured]}


def _verdicts(sec: Section) -> None:
    """The campaign's verdict lines, one per statement of the paper, and its differences from the paper in two
    lists: those that matter, and those only detectable; then what it could not compare."""
    st = sec.statements
    material = [st.line_of(s) for s in st.material()] + sec.differences
    detectable = [st.line_of(s) for s in st.detectable()]
    uncompared = st.uncompared()
    compared = len(st.lines) - len(uncompared)
    sec.add("### The paper's statements, one verdict line each", "", RULE, "", st.markdown())
    sec.add(f"### Where `{sec.name}` differs from the paper", "",
            f"{compared} of the paper's statements compared, {len(uncompared)} not.", "",
            "#### Material differences", "")
    sec.add(*(f"- {d}" for d in material) if material else (
        "- none among the statements compared" + (" (see below for those not compared)" if uncompared else ""),))
    sec.add("", f"#### Only detectable: beyond {SIGMAS:g} standard errors, but within "
            f"{100 * MATERIAL_FRACTION:.0f} % of the paper's value or within its stated accuracy", "")
    sec.add(*(f"- {d}" for d in detectable) if detectable else ("- none",))
    if uncompared:
        sec.add("", "#### Not compared", "",
                "Nothing is said here about these statements, for the reason given with each (a set the campaign "
                "lacks, with none near enough to stand in, or a number the run records do not hold):", "")
        sec.add(*(f"- {st.line_of(s)}" for s in uncompared))
    sec.add("")
    sec.data["statements"] = st.as_data()
    sec.data["differences"] = material
    sec.data["detectable"] = detectable
    sec.data["not_compared"] = [s.claim for s in uncompared]


def _with_outcome(records: list[dict]) -> tuple[list[dict], list[str]]:
    """The records whose final X and N_s are numbers, and a line for each other one, left out: a set's mean
    and its count of runs must be of the same runs."""
    kept, problems = [], []
    for record in records:
        missing = [key for key in ("final_X", "final_Ns") if not _finite(record["summary"].get(key))]
        if missing:
            problems.append(f"run {record['run_id']} left out: its {' and '.join(missing)} is not a number")
        else:
            kept.append(record)
    return kept, problems


def _finite(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _unreported(sec: Section, text: str, problem: str | None = None) -> dict:
    """campaign_section's answer for a campaign it does not report: `text` in its place, `problem` to say so."""
    sec.add(text, "")
    return {"name": sec.name, "markdown": "\n".join(sec.lines), "data": sec.data, "differences": [], "detectable": [],
            "figures": [],
            "problems": [problem] if problem else []}


def _ordered(names: list[str]) -> list[str]:
    return sorted(names, key=lambda n: (n != PAPER_CAMPAIGN, n))


def build_report(records_dir: str | Path = "results", output: str | Path | None = None, samples: int = 200,
                 jobs: int | None = None) -> dict:
    """Write OUTPUT (default RECORDS/REPORT.md), its figures in OUTPUT's folder /report/<campaign>/ and
    report.json beside them; returns {"output", "json", "figures", "campaigns": [section data], "problems":
    one line for each part left out (campaign_section)}. The paper
    campaign first, then the others by name; campaigns run in parallel processes (`jobs`, default: one per
    campaign up to the CPU count)."""
    records_dir = Path(records_dir)
    output = Path(output) if output is not None else records_dir / "REPORT.md"
    names = _ordered(Records(records_dir).campaign_names())
    if not names:
        raise DustError(f"{records_dir}: no run records here (`campaign export STORE --to {records_dir}`)")
    md_root = output.parent
    fig_root = md_root / "report"
    started = time.perf_counter()
    jobs = max(1, min(len(names), jobs or os.cpu_count() or 1))
    args = [(records_dir, n, fig_root, md_root, samples) for n in names]
    if jobs == 1:
        sections = [campaign_section(*a) for a in args]
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            sections = list(pool.map(campaign_section, *zip(*args, strict=True)))
    return write_report(records_dir, output, samples, sections, names, started)


def _source_checkout() -> Path | None:
    """The project's source checkout this package runs from (its Makefile and tests beside src/), else None: an
    installed package has neither, and the report then names no make target or test."""
    root = Path(__file__).resolve().parents[3]
    return root if (root / "Makefile").is_file() and (root / "tests" / "test_paper_report.py").is_file() else None


def write_report(records_dir: Path, output: Path, samples: int, sections: list[dict], names: list[str],
                 started: float) -> dict:
    """REPORT.md and report/report.json from the campaigns' sections (campaign_section), in that order."""
    fig_root = output.parent / "report"
    checkout = _source_checkout()
    lines = ["# Umstätter & Urbassek (2021) reproduced: the report", "",
             f"Generated by `campaign report --records {records_dir}"
             + (f" --samples {samples}" if samples != 200 else "") + "`"
             + (" (`make report` runs it with 200 resamples)" if checkout else "") + " from the run records in "
             f"`{records_dir}/` alone, no store or engine; {samples} bootstrap resamples. Every number below is "
             "computed from those records; the paper's statements are quoted beside them, and each campaign ends "
             "with one verdict line per statement and its differences from the paper, those that matter apart from "
             "those only detectable."
             + (" In the source checkout, `tests/test_paper_report.py` recomputes alpha, beta, X and N_s per set by "
                "a second route." if checkout else ""), "",
             "| campaign | runs | orientations per set | N | alpha | beta | material differences | only detectable "
             "| statements not compared |", "|---|---|---|---|---|---|---|---|---|"]
    for s in sections:
        d = s["data"]
        if "design" not in d:
            continue
        fit = d.get("fit", {})
        lines.append(f"| [{s['name']}](#campaign-{s['name']}) | {d['design']['runs']} | "
                     f"{', '.join(str(x) for x in d['design']['orientations_per_set'])} | "
                     f"{', '.join(str(int(n)) for n in d['design']['n_grains'])} | "
                     f"{_pm(fit['alpha']['value'], fit['alpha']['stderr']) if 'alpha' in fit else 'n/a'} | "
                     f"{_pm(fit['beta']['value'], fit['beta']['stderr']) if 'beta' in fit else 'n/a'} | "
                     f"{len(s['differences'])} | {len(s['detectable'])} | {len(d.get('not_compared', []))} |")
    lines.append(f"\nThe paper: alpha in {PAPER_ALPHA_RANGE[0]}-{PAPER_ALPHA_RANGE[1]} (2/3 used), beta = {PAPER_BETA}.")
    if PAPER_CAMPAIGN not in names:
        lines.append(f"\nNo `{PAPER_CAMPAIGN}` campaign in `{records_dir}/` yet: the paper's own sizes (N = 1250, "
                     "2500, 3750) have not been run. A campaign below compares a statement of the paper only where "
                     f"it has the paper's set, or one of the same v and A with N within {100 * STAND_IN_N:.0f} %; each "
                     "says which it could not compare.")
    lines.append("")
    for s in sections:
        lines.append(s["markdown"])
    write_text_atomic(output, "\n".join(lines).rstrip() + "\n")
    data = {"records": str(records_dir), "samples": samples, "campaigns": [s["data"] for s in sections]}
    json_path = write_text_atomic(fig_root / "report.json", json.dumps(data, indent=1, default=float) + "\n")
    figures = [Path(f) for s in sections for f in s["figures"]]
    return {"output": output, "json": json_path, "figures": figures, "campaigns": data["campaigns"],
            "problems": [problem for s in sections for problem in s["problems"]], "seconds": time.perf_counter() - started}
