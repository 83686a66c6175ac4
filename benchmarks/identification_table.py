"""The identification's outputs as text: the score table of benchmarks/results/model_identification.md (every
reading against every cell, the ranking rule above it) and the dry run's runs and core-hours."""

from __future__ import annotations

import math

from identification_score import ROLES


def _value(cell: dict) -> str:
    if cell["value"] is None or not math.isfinite(cell["value"]):
        return "not run"
    se = cell.get("se")
    text = f"{cell['value']:.3g}" + (f" ± {se:.2g}" if se is not None and math.isfinite(se) else "")
    if not cell["scored"]:
        return text
    return text + (" ✓" if cell["met"] else " ✗")


def _row(cells: list[str]) -> str:
    return "| " + " | ".join(cells) + " |"


def _torque_ratios(summary: dict, channel: str) -> str:
    """'0.96 / 0.88': a torque channel of Table 1, ours over the paper's, at A_orig and at 0.5 A_orig."""
    ratios = [value for name, value in summary.get("torques_over_paper", {}).items() if name.startswith(channel + ",")]
    if not summary["runs"] or any(r is None for r in ratios):
        return ""
    return " / ".join(f"{r:.2f}" for r in ratios)


def _stiffness_section(stage: dict) -> list[str]:
    lines = ["## Reading 4: the stiffness factors (identified on Table 1, Fig. 9 and Fig. 10)", "",
             "Points are sliding factor / twisting factor; each at its own timestep; identifying cells met and the rms "
             "of log(ours/paper) over them; Table 1's torque channels t_s and t_t as ours over the paper's, at A_orig "
             "/ 0.5 A_orig.", "",
             "| stage | point | dt [ps] | runs | identifying cells met | rms log | t_s / paper | t_t / paper |",
             "|---|---|---|---|---|---|---|---|"]
    for stage_name in ("coarse", "refined"):
        for point, summary in stage.get(stage_name, {}).items():
            dt = stage.get("timesteps", {}).get(point)
            rms = summary["identify_rms_log_ratio"]
            lines.append(_row([stage_name, point, f"{dt * 1e12:g}" if dt else "", str(summary["runs"]),
                               str(summary["identify_met"]) if summary["runs"] else "",
                               f"{rms:.3f}" if summary["runs"] and math.isfinite(rms) else "",
                               _torque_ratios(summary, "t_s"), _torque_ratios(summary, "t_t")]))
    identified = stage.get("identified")
    if identified:
        choices = ", ".join(f"{s:g}/{t:g}" for s, t in stage.get("jackknife_choices", []))
        lines += ["", f"Identified: sliding x {identified[0]:g}, twisting x {identified[1]:g}; with one orientation "
                      f"left out in turn: {choices} (the grid's step: x 1.5)."]
    else:
        lines += ["", "Not identified yet: the grid has not run to its end."]
    return lines + [""]


def markdown(document: dict) -> str:
    readings = document["readings"]
    order = document["ranking"]
    lines = ["# Which reading of the model is the paper's: every reading against every statement", ""]
    if document.get("scale") == "tiny":
        lines += ["**--tiny: every scene at N = 40 and a few us; a check of the scoring on real runs, not a result.**",
                  ""]
    not_run = sum(1 for r in readings.values() for c in r["cells"] if c.get("scored", True) and c["value"] is None)
    if not_run or document.get("not_identified_yet"):
        lines += [f"**Partial: {not_run} cells are not run yet"
                  + (f" and {len(document['not_identified_yet'])} readings wait for reading 4's grid"
                     if document.get("not_identified_yet") else "")
                  + ".** A statement is scored only once all its runs are done; until every reading has run, the "
                  "ranking below orders incomplete columns and says nothing about which reading is the paper's.", ""]
    lines += ["## Ranking rule (fixed before the runs)", "", document["rule"], "",
              "Roles: " + "; ".join(f"**{role}**: {text}" for role, text in ROLES.items()) + ". Table 1, Fig. 9 and "
              "Fig. 10 identify; §3.1, Fig. 6 and beta only validate; the timestep study is numerics. Fig. 6 is read "
              "on a reduced grid: N = 1250 alone (beta's runs, 4 orientations), every "
              "velocity and damping of campaigns/paper.yaml. ✓ / ✗: a scored cell met / not met; no mark: shown, "
              "not scored. Bounds: benchmarks/identification_statements.py.", "",
              "Every run has the protocol of campaigns/paper.yaml (its early stop, departed grains removed, at most "
              "60 us) at the reading's timestep: the largest of 50, 25, 12.5 ps ... at which its static springs pass "
              "the sweep's check without error or warning at A_orig (benchmarks/identification_plan.py). The timestep "
              "study: N = 300, 7 m/s, A_orig, 16 orientations, 10 us without early stop, at that dt and at dt/2.", "",
              *([f"The runs scored were made by the engine{'s' if len(document['engines']) > 1 else ''} "
                 + ", ".join(document["engines"]) + " (run records in benchmarks/results/identification_records/ "
                 "count for the spec they hold, whatever code made them).", ""] if document.get("engines") else []),
              "## The readings", "", "| reading | numerics keys | dt [ps] | note |", "|---|---|---|---|"]
    for name in order:
        r = readings[name]
        keys = ", ".join(f"{k}: {v}" for k, v in r["numerics"].items()) or "(the defaults)"
        lines.append(_row([name, keys, f"{r['timestep'] * 1e12:g}", r.get("note", "")]))
    if document.get("not_identified_yet"):
        lines.append(_row([", ".join(document["not_identified_yet"]), "reading 4's factors on top of the keys of "
                           "benchmarks/identification_plan.py", "", "not scored yet: the grid has not run to its end"]))
    lines += [""] + _stiffness_section(document.get("stiffness", {}))
    lines += ["## The score table", "", "Ours: mean ± standard error; columns in the order of the ranking.", "",
              _row(["statement", "cell", "role", "paper", "bound", *order]),
              "|" + "---|" * (5 + len(order))]
    if order:
        # a reading's cells by (statement, cell): a reading whose runs are missing may lack some of them
        by_key = {name: {(c["statement"], c["name"]): c for c in readings[name]["cells"]} for name in order}
        rows = {}  # every cell any reading has, in the order the readings give them
        for name in order:
            for c in readings[name]["cells"]:
                rows.setdefault((c["statement"], c["name"]), c)
        for key, cell in rows.items():
            paper = "" if cell["paper"] is None else f"{cell['paper']:.4g}"
            lines.append(_row([cell["statement"], cell["name"], cell["role"], paper, cell["bound_text"],
                               *(_value(by_key[name][key]) if key in by_key[name] else "not run" for name in order)]))
        scores = [readings[name]["score"] for name in order]
        lines += [_row(["**score**", "cells met / scored", "", "", "", *(f"**{s['met']} / {s['scored']}**" for s in scores)]),
                  _row(["", "identifying met", "identify", "", "", *(f"{s['met_identify']} / {s['scored_identify']}"
                                                                     for s in scores)]),
                  _row(["", "validating met", "validate", "", "", *(f"{s['met_validate']} / {s['scored_validate']}"
                                                                    for s in scores)]),
                  _row(["", "rms log(ours/paper)", "", "", "", *(f"{s['rms_log_ratio']:.3f}" if math.isfinite(s["rms_log_ratio"]) else ""
                                                                     for s in scores)]),
                  _row(["", "converged in dt", "numerics", "", "", *("yes" if s["converged_in_dt"] else "no"
                                                                     for s in scores)]),
                  _row(["", "cells not run", "", "", "", *(str(s["not_run"]) for s in scores)]),
                  _row(["", "rank", "", "", "", *(str(k + 1) for k in range(len(order)))])]
    return "\n".join(lines) + "\n"


def dry_run_text(report: dict) -> str:
    lines = [f"Learned from {report['learned_from']} finished runs (the store and the committed records); engine "
             f"{report['engine'] or 'not built (every run counts as to run)'}.", "",
             f"{'candidate':32s} {'statement':26s} {'dt [ps]':>8s} {'runs':>5s} {'stored':>6s} {'to run':>6s} "
             f"{'core-h':>7s}"]
    totals: dict[str, list] = {}
    for row in report["rows"]:
        lines.append(f"{row['candidate']:32s} {row['statement']:26s} {row['timestep_ps']:8.3g} {row['runs']:5d} "
                     f"{row['in_store']:6d} {row['to_run']:6d} {row['core_hours']:7.3g}")
        total = totals.setdefault(row["candidate"], [0, 0.0])
        total[0] += row["to_run"]
        total[1] += row["core_hours"]
    lines += ["", "Per candidate (runs to run that no row above counts; shared runs once):"]
    for name, (count, hours) in totals.items():
        note = report["candidates"].get(name, {}).get("note", "")
        lines.append(f"  {name:32s} {count:5d} runs {hours:8.2f} core-hours" + (f"  ({note})" if note else ""))
    count = sum(t[0] for t in totals.values())
    hours = sum(t[1] for t in totals.values())
    lines.append(f"  {'all':32s} {count:5d} runs {hours:8.2f} core-hours ({hours / 2:.1f} h on 2 cores)")
    lines += ["", "Throughputs assumed (workflow/cost.py; simulated times: the finished runs' of the same protocol):"]
    for size, found in report.get("throughputs", {}).items():
        lines += [f"  {size}: {text}" for text in found]
    return "\n".join(lines)
