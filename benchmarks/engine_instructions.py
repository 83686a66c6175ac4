"""Benchmark: how many instructions each part of a step executes, per contact-step, counted (not timed).

    python benchmarks/engine_instructions.py [--steps 400] [--compare OTHER/native] [--output benchmarks/results/engine_instructions.md]

Timings on a shared two-core machine scatter by 10-25 % from run to run, more than most single changes to the
contact loop move them. Instruction counts do not: valgrind's callgrind counts every instruction each function
executes, the same on every run. This builds the engine's sources (native/, and with --compare another
native/ directory, e.g. a git worktree of an older commit) into a temporary directory with `-march=x86-64-v3`
(valgrind 3.19 does not run AVX-512, which `-march=native` selects here). The walk, gather and scatter are
scalar code in either build, so their counts are those of the engine as built; of the kernel passes, GCC
vectorises only the geometry and the normal force for AVX2 (4 lanes) and every pass for AVX-512 (8 lanes), so
the sliding, rolling, twisting and energy passes execute several times fewer instructions in the engine as
built than counted here. The benchmark runs the scene of benchmarks/engine_throughput.py (two N = 1250
aggregates at 20 m/s, dt 50 ps) for --steps and for twice --steps, and takes the difference, so the set-up
(reading the data file, the first force evaluation, loading libraries) drops out. Each function is assigned to
a part of the step; instructions per contact-step are the difference over the extra steps times the mean
number of touching pairs. The instructions per nanosecond of the measured time per contact-step then say
whether the loop waits on memory (few) or is bound by the instructions it executes (many, 3-4 per cycle).
Writes a markdown table (--output) and the same numbers as JSON beside it. Needs valgrind (apt-get install
valgrind).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

from engine_throughput import deck_for_engine, last_thermo_value

from dustcampaign.assembly.aggregate import build_aggregate
from dustcampaign.assembly.datafile import write_data_file
from dustcampaign.assembly.scene import collision_setup
from dustcampaign.engine.decks import render_deck
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import SILICA
from dustcampaign.paths import NATIVE_SOURCE_DIR

RESULTS = Path(__file__).resolve().parent / "results"
BUILD_FLAGS = "-O3 -march=x86-64-v3 -fno-math-errno"
# the parts of a step, each named by the functions it runs (callgrind's demangled names); first match wins
PARTS = (
    ("neighbour walk", ("PairGranDust::walk",)),
    ("gather", ("PairGranDust::gather",)),
    ("geometry", ("geometry_pass",)),
    ("normal", ("normal_pass",)),
    ("sliding", ("dust::Sliding<",)),
    ("rolling", ("dust::Rolling<",)),
    ("twisting", ("dust::Twisting<",)),
    ("energy channels", ("work_pass",)),
    ("scatter", ("PairGranDust::scatter",)),
    ("contact bookkeeping", ("PairGranDust::",)),  # loading and storing the history at neighbour-list builds
    ("integration", ("FixNVESphere", "FixDustNVESphere")),
    ("neighbour lists and history", ("Neighbor::", "NeighList", "FixContactHistory", "PairGran::")),
    ("clearing forces", ("memset",)),
)
OTHER = "other (LIGGGHTS's step, libraries)"
ROW = re.compile(r"^\s*([0-9,]+)\s+\([ 0-9.]+%\)\s+(.*)$")


def build(native: Path, out: Path) -> Path:
    """The engine of the sources in `native`, built into `out` for valgrind; its executable."""
    proc = subprocess.run(["make", "-s", "-C", str(native), f"OUT={out}", f"CXXFLAGS={BUILD_FLAGS}"],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"building {native} failed:\n{proc.stderr[-2000:]}")
    return out / "liggghts-dust"


def scene_deck(data: Path, steps: int, engine: Path) -> str:
    params = {"data_file": data, "skin": 0.3 * SILICA.grain_radius, "dt": 50e-12, "steps": steps,
              "thermo_every": steps, "dump_file": None, "contact": contact_params(SILICA), "builtin": None}
    return deck_for_engine(render_deck("cluster_scene.j2", params), engine)


def count(engine: Path, deck: Path, workdir: Path) -> tuple[dict[str, int], float]:
    """Instructions per function of one run under callgrind, and the touching pairs at its end."""
    out = workdir / "callgrind.out"
    proc = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", str(engine), "-in",
                           str(deck), "-log", "none"], capture_output=True, text=True, cwd=workdir)
    if proc.returncode != 0:
        raise SystemExit(f"{engine} under valgrind failed:\n{proc.stderr[-2000:]}")
    annotated = subprocess.run(["callgrind_annotate", "--threshold=100", str(out)], capture_output=True, text=True)
    functions: dict[str, int] = {}
    for line in annotated.stdout.splitlines():
        match = ROW.match(line)
        if match and "PROGRAM TOTALS" not in match.group(2):
            functions[match.group(2)] = functions.get(match.group(2), 0) + int(match.group(1).replace(",", ""))
    return functions, last_thermo_value(proc.stdout)


def part_of(function: str) -> str:
    for part, names in PARTS:
        if any(name in function for name in names):
            return part
    return OTHER


def per_contact_step(short: tuple[dict, float], long: tuple[dict, float], extra_steps: int) -> dict[str, float]:
    """Each part's instructions over the extra steps of the longer run, per contact-step."""
    contacts = 0.5 * (short[1] + long[1])
    parts: dict[str, float] = {}
    for function in set(short[0]) | set(long[0]):
        extra = long[0].get(function, 0) - short[0].get(function, 0)
        parts[part_of(function)] = parts.get(part_of(function), 0.0) + extra
    return {part: parts.get(part, 0.0) / (extra_steps * contacts) for part, _ in PARTS + ((OTHER, ()),)}


def measure(native: Path, data: Path, steps: int, workdir: Path) -> dict:
    engine = build(native, workdir / "engine")
    version = subprocess.run([str(engine), "--dust-version"], capture_output=True, text=True).stdout.split()
    runs = []
    for n in (steps, 2 * steps):
        deck = workdir / f"scene-{n}.in"
        deck.write_text(scene_deck(data, n, engine))
        runs.append(count(engine, deck, workdir))
    return {"engine": version[1] if len(version) > 1 else "?", "parts": per_contact_step(runs[0], runs[1], steps),
            "contacts": 0.5 * (runs[0][1] + runs[1][1])}


def markdown(results: dict[str, dict], steps: int) -> str:
    labels = list(results)
    lines = [f"# Instructions per contact-step (`python benchmarks/engine_instructions.py"
             f"{' --compare OTHER' if len(labels) > 1 else ''}`)", "",
             f"Two N = 1250 aggregates at 20 m/s, dt 50 ps: the instructions of steps {steps + 1}-{2 * steps} "
             f"(a run of {2 * steps} steps minus one of {steps}), per touching pair and step, counted by callgrind "
             f"on the engine built with `{BUILD_FLAGS}`: the walk, gather and scatter are scalar code as in the "
             "engine as built; the sliding, rolling, twisting and energy passes are scalar here and vectorised 8 "
             "lanes wide there (AVX-512), the geometry and normal passes 4 lanes here. Engines: "
             + ", ".join(f"{label} = {r['engine']} ({r['contacts']:.0f} touching pairs)" for label, r in results.items())
             + ".", "",
             "| part | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    names = [part for part, _ in PARTS] + [OTHER]
    for part in names:
        lines.append(f"| {part} | " + " | ".join(f"{results[label]['parts'][part]:.1f}" for label in labels) + " |")
    lines.append("| **the whole step** | " + " | ".join(f"**{sum(results[label]['parts'].values()):.1f}**"
                                                     for label in labels) + " |")
    pair = ("neighbour walk", "gather", "geometry", "normal", "sliding", "rolling", "twisting", "energy channels",
            "scatter", "contact bookkeeping")
    lines.append("| of it the pair style | " + " | ".join(
        f"{sum(results[label]['parts'][p] for p in pair):.1f}" for label in labels) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--compare", type=Path, metavar="NATIVE", help="another engine source directory")
    parser.add_argument("--output", type=Path, default=RESULTS / "engine_instructions.md")
    args = parser.parse_args()
    if not shutil.which("valgrind") or not shutil.which("callgrind_annotate"):
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    sources = {"this": Path(NATIVE_SOURCE_DIR)}
    if args.compare:
        sources["compared"] = args.compare.resolve()
    agg = build_aggregate(1250, 0.28, seed=1)
    scene = collision_setup(agg, 20.0, seed=2)
    results = {}
    with tempfile.TemporaryDirectory(prefix="engine-instructions-") as tmp:
        tmp = Path(tmp)
        data = write_data_file(tmp / "collision.data", scene.positions, SILICA.grain_radius, SILICA.density,
                               velocities=scene.velocities)
        for label, native in sources.items():
            workdir = tmp / label
            workdir.mkdir()
            results[label] = measure(native, data, args.steps, workdir)
    text = markdown(results, args.steps)
    print(text)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    args.output.with_suffix(".json").write_text(json.dumps({"steps": args.steps, "flags": BUILD_FLAGS,
                                                            "engines": results}, indent=1) + "\n")


if __name__ == "__main__":
    main()
