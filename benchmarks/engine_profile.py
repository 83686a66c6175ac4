"""Benchmark: where the contact loop's time goes, in ns per contact per step, for this engine (and another).

    python benchmarks/engine_profile.py [--steps 4000] [--repeat 3] [--compare OLD/liggghts-dust]
                                        [--output benchmarks/results/engine_profile.md]

The scene of benchmarks/engine_throughput.py (two N = 1250 aggregates at 20 m/s, dt 50 ps, one core). Three
views, each the best of --repeat runs, all runs interleaved:

1. LIGGGHTS's own timing breakdown (Pair, Neigh, Comm, Modify = the integration, Other) of the full model,
   per particle-step: what the pair style costs against neighbour lists and integration.
2. An ablation that works with any engine: the pair time of the full model minus that with one part
   switched off (sliding, rolling, twisting, the energy channels), and what is left with all of them off
   (neighbour walk, data movement, geometry and the normal force); ns per contact-step.
3. For this engine, its own timers (`profile on`, native/README.md): the neighbour walk, the gather, each
   kernel pass (geometry, normal, sliding, rolling, twisting, energy channels) and the scatter.

With --compare the ablation runs with the other engine too, interleaved, so the two columns are measured
side by side. Contact-steps are the touching pairs at the end times the steps (the count hardly moves in
this short window). Writes a markdown table (--output) and the same numbers as JSON beside it.
"""

from __future__ import annotations

import argparse
import json
import re
import tempfile
from pathlib import Path

from engine_throughput import LOOP, deck_for_engine, last_thermo_value

from dustcampaign.assembly.aggregate import build_aggregate
from dustcampaign.assembly.datafile import write_data_file
from dustcampaign.assembly.scene import collision_setup
from dustcampaign.engine.decks import render_deck
from dustcampaign.engine.launch import engine_path, engine_version, run_deck
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import SILICA

RESULTS = Path(__file__).resolve().parent / "results"
TIMER = re.compile(r"^(\w+)\s+time \(%\) = ([0-9.eE+-]+) \(", re.M)
PART = re.compile(r"^dust profile part: (.+?)\s+([0-9.]+) ns per contact-step\s+([0-9.]+) %", re.M)
# the ablation: each variant switches parts of the model off (contact_params keywords)
ABLATION = {
    "full": {},
    "no sliding": {"sliding": False},
    "no rolling": {"rolling": False},
    "no twisting": {"twisting": False},
    "no energy channels": {"energy": False},
    "normal force only": {"sliding": False, "rolling": False, "twisting": False, "energy": False},
}


def run_variant(workdir: Path, data: Path, engine: Path, keywords: dict, steps: int, profile: bool) -> dict:
    """One run: loop seconds, LIGGGHTS's timers [s], contacts at the end, and (profile) the engine's parts."""
    contact = contact_params(SILICA, **keywords)
    params = {"data_file": data, "skin": 0.3 * SILICA.grain_radius, "dt": 50e-12, "steps": steps,
              "thermo_every": steps, "dump_file": None, "contact": contact, "builtin": None}
    deck = deck_for_engine(render_deck("cluster_scene.j2", params), engine)
    if profile:
        deck = deck.replace("\npair_coeff", " profile on\npair_coeff", 1)
    run = run_deck(deck, workdir, engine=engine)
    text = run.log_path.read_text()
    loops = LOOP.findall(text)
    if run.returncode != 0 or not loops:
        raise SystemExit(f"{engine}: engine failed, see {run.log_path}")
    seconds, _, nsteps, natoms = loops[-1]
    parts = {name.strip(): float(ns) for name, ns, _ in PART.findall(run.log_path.parent.joinpath("screen.txt").read_text()
                                                                    if profile else "")}
    return {"loop_s": float(seconds), "steps": int(nsteps), "atoms": int(natoms),
            "timers": {name: float(s) for name, s in TIMER.findall(text)},
            "contacts": last_thermo_value(text), "parts": parts}


def per_contact_ns(seconds: float, run: dict) -> float:
    return seconds / (run["contacts"] * run["steps"]) * 1e9


def ablation_rows(best: dict[str, dict]) -> dict[str, float]:
    """ns per contact-step of each part, from the pair times of the ablation variants."""
    pair = {name: run["timers"].get("Pair", float("nan")) for name, run in best.items()}
    full = best["full"]
    rows = {f"{name[3:]}": per_contact_ns(pair["full"] - pair[name], full)
            for name in ABLATION if name.startswith("no ")}
    rows["walk, data movement, geometry, normal"] = per_contact_ns(pair["normal force only"], full)
    rows["pair style in all"] = per_contact_ns(pair["full"], full)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--compare", type=Path, metavar="ENGINE", help="another liggghts-dust: its ablation too")
    parser.add_argument("--output", type=Path, default=RESULTS / "engine_profile.md")
    args = parser.parse_args()

    engines = {"this": engine_path()}
    if args.compare:
        engines["compared"] = args.compare
    agg = build_aggregate(1250, 0.28, seed=1)
    scene = collision_setup(agg, 20.0, seed=2)
    best: dict[str, dict[str, dict]] = {label: {} for label in engines}
    best_profile: dict | None = None
    with tempfile.TemporaryDirectory(prefix="engine-profile-") as tmp:
        tmp = Path(tmp)
        data = write_data_file(tmp / "collision.data", scene.positions, SILICA.grain_radius, SILICA.density,
                               velocities=scene.velocities)
        for rep in range(args.repeat):
            for label, engine in engines.items():
                for name, keywords in ABLATION.items():
                    run = run_variant(tmp / f"{label}-{rep}-{len(best[label])}", data, engine, keywords,
                                      args.steps, profile=False)
                    if name not in best[label] or run["loop_s"] < best[label][name]["loop_s"]:
                        best[label][name] = run
            run = run_variant(tmp / f"profile-{rep}", data, engines["this"], {}, args.steps, profile=True)
            if best_profile is None or run["loop_s"] < best_profile["loop_s"]:
                best_profile = run

    versions = {label: engine_version(engine) for label, engine in engines.items()}
    result = {"steps": args.steps, "repeat": args.repeat, "engines": versions,
              "breakdown_ns_per_particle_step": {}, "ablation_ns_per_contact_step": {},
              "profile_ns_per_contact_step": best_profile["parts"] if best_profile else {}}
    for label in engines:
        full = best[label]["full"]
        per_particle = full["steps"] * full["atoms"]
        result["breakdown_ns_per_particle_step"][label] = {
            name: seconds / per_particle * 1e9 for name, seconds in full["timers"].items()}
        result["breakdown_ns_per_particle_step"][label]["loop"] = full["loop_s"] / per_particle * 1e9
        result["ablation_ns_per_contact_step"][label] = ablation_rows(best[label])

    lines = [f"# Where the contact loop's time goes (`python benchmarks/engine_profile.py"
             f"{' --compare ENGINE' if args.compare else ''}`)", "",
             f"Two N = 1250 aggregates at 20 m/s, dt 50 ps, {args.steps} steps, one core, best of {args.repeat}; "
             "engines: " + ", ".join(f"{label} = {v}" for label, v in versions.items()) + ".", "",
             "## LIGGGHTS's timers, ns per particle-step (full model)", "",
             "| timer | " + " | ".join(engines) + " |", "|---|" + "---|" * len(engines)]
    timer_names = sorted({n for b in result["breakdown_ns_per_particle_step"].values() for n in b},
                         key=lambda n: (n == "loop", n))
    for name in timer_names:
        lines.append(f"| {name} | " + " | ".join(
            f"{result['breakdown_ns_per_particle_step'][label].get(name, float('nan')):.2f}" for label in engines) + " |")
    lines += ["", "## Ablation: each part's cost, ns per contact-step (pair time with it on minus off)", "",
              "| part | " + " | ".join(engines) + " |", "|---|" + "---|" * len(engines)]
    for name in result["ablation_ns_per_contact_step"]["this"]:
        lines.append(f"| {name} | " + " | ".join(
            f"{result['ablation_ns_per_contact_step'][label][name]:.1f}" for label in engines) + " |")
    if best_profile:
        total = sum(best_profile["parts"].values())
        lines += ["", "## This engine's own timers (`profile on`), ns per contact-step", "",
                  "| part | ns | share |", "|---|---|---|"]
        for name, ns in best_profile["parts"].items():
            lines.append(f"| {name} | {ns:.1f} | {100 * ns / total:.0f} % |")
    text = "\n".join(lines) + "\n"
    print(text)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    args.output.with_suffix(".json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
