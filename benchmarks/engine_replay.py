"""Check: does this engine reproduce a finished run of a store bit for bit?

    python benchmarks/engine_replay.py STORE/runs/RUN_ID [...] [--chunks 8] [--output benchmarks/results/engine_replay.md]

A store keeps each run's deck (collision.lmp) and scene (scene.data) beside its run.h5. This reruns the deck
with the engine as built (dustcampaign.engine.launch.engine_path) for the first --chunks chunks of the deck's
loop (0: the whole run) and compares every frame it writes with the run's run.h5: the positions, velocities,
spins and energy columns of every grain still in the scene (departed grains are deleted by both). A change
of the engine that only makes it faster (the order of every floating-point operation kept) gives
"bit-identical" on every frame; otherwise the largest difference relative to the largest value of its kind
is printed, and from then on single runs drift apart, as chaotic runs do (then benchmarks/engine_physics.py
is the check). The deck runs as today's templates write it: an integrator `nve/sphere` becomes
`nve/sphere/dust`, LIGGGHTS's step bit for bit (tests/test_integrator.py).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

from dustcampaign.channels import ENERGY_COLUMNS
from dustcampaign.engine.launch import engine_path, engine_version, run_deck
from dustcampaign.io.dumps import read_binary_dump

RESULTS = Path(__file__).resolve().parent / "results"
CHUNK_LOOP = re.compile(r"^(variable\s+chunk\s+loop\s+)(\d+)", re.MULTILINE)
KINDS = {"positions": ("x", "y", "z"), "velocities": ("vx", "vy", "vz"), "omegas": ("omegax", "omegay", "omegaz")}


def replay_deck(deck: str, chunks: int) -> str:
    """The stored deck as this engine runs it: today's integrator, and only its first `chunks` chunks."""
    deck = re.sub(r"(^fix\s+\S+\s+\S+\s+)nve/sphere\s*$", r"\1nve/sphere/dust", deck, flags=re.MULTILINE)
    if chunks > 0:
        if not CHUNK_LOOP.search(deck):
            raise SystemExit("the deck has no `variable chunk loop N`: run it whole (--chunks 0)")
        deck = CHUNK_LOOP.sub(lambda m: m.group(1) + str(min(chunks, int(m.group(2)))), deck)
    return deck


def frame_columns(deck: str) -> tuple[str, ...]:
    """The columns of the deck's `dump frames ... custom N frames.bin ...` command (continued with &)."""
    text = re.sub(r"&\s*\n\s*", " ", deck)
    match = re.search(r"^dump\s+frames\s+all\s+custom\s+\d+\s+frames\.bin\s+(.*)$", text, re.MULTILINE)
    if not match:
        raise SystemExit("the deck writes no frames.bin")
    return tuple(match.group(1).split())


def stored_column(stored: h5py.File, column: str) -> h5py.Dataset:
    """A dumped energy column in run.h5: under its engine name (w_fn, ..., e_pot), or in older files under the
    dump's own column name (f_dust_energy[k])."""
    extra = stored["frames/extra"]
    if column in extra:
        return extra[column]
    return extra[next(c.engine for c in ENERGY_COLUMNS if c.per_atom == column)]


def compare(run_dir: Path, chunks: int) -> dict:
    """Replay one stored run; per frame: its step, grains, and whether each kind matched bit for bit (else
    the largest relative difference)."""
    deck = replay_deck((run_dir / "collision.lmp").read_text(), chunks)
    columns = frame_columns(deck)
    energies = [c for c in columns if c.startswith("f_dust_energy[")]
    with tempfile.TemporaryDirectory(prefix="replay-") as tmp:
        work = Path(tmp)
        shutil.copy(run_dir / "scene.data", work / "scene.data")
        start = time.process_time()
        run = run_deck(deck, work)
        if not run.ok:
            raise SystemExit(f"{run_dir.name}: the engine failed, see {run.log_path}")
        frames = list(read_binary_dump(work / "frames.bin", columns))
    rows = []
    with h5py.File(run_dir / "run.h5", "r") as stored:
        steps = list(stored["frames/step"][:])
        for frame in frames:
            k = steps.index(frame.timestep)
            ids = frame.vector(("id",))[:, 0].astype(np.int64)
            order = np.argsort(ids)
            where = {int(i): n for n, i in enumerate(stored["frames/ids"][k])}
            rows_stored = np.array([where[int(i)] for i in ids[order]])
            kinds = {name: (frame.vector(cols)[order], stored[f"frames/{name}"][k][rows_stored])
                     for name, cols in KINDS.items()}
            kinds["energy columns"] = (np.stack([frame.vector((c,))[order, 0] for c in energies], axis=1),
                                       np.stack([stored_column(stored, c)[k][rows_stored] for c in energies], axis=1))
            result = {}
            for name, (ours, theirs) in kinds.items():
                if np.array_equal(ours, theirs):
                    result[name] = 0.0
                else:
                    scale = np.abs(theirs).max()
                    result[name] = float(np.abs(ours - theirs).max() / scale) if scale > 0 else float("inf")
            rows.append({"step": int(frame.timestep), "grains": len(ids), "difference": result})
    return {"run": run_dir.name, "frames": rows, "seconds": time.process_time() - start}


def markdown(results: list[dict], chunks: int) -> str:
    lines = [f"# This engine against stored runs (`python benchmarks/engine_replay.py RUN_DIR ... --chunks {chunks}`)",
             "", f"Engine: {engine_version()}. Each run's deck rerun for its first {chunks or 'all'} chunks and every "
             "frame compared with the run's run.h5 (positions, velocities, spins, energy columns).", "",
             "| run | engine of the run | frames | last step | grains at the end | every frame bit-identical | "
             "largest relative difference |", "|---|---|---|---|---|---|---|"]
    for r in results:
        worst = max(max(f["difference"].values()) for f in r["frames"])
        lines.append(f"| {r['run']} | {r['engine']} | {len(r['frames'])} | {r['frames'][-1]['step']} | "
                     f"{r['frames'][-1]['grains']} | {'yes' if worst == 0 else '**no**'} | {worst:.3g} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", type=Path, nargs="+", help="run directories of a store (STORE/runs/RUN_ID)")
    parser.add_argument("--chunks", type=int, default=8, help="chunks of the deck's loop to rerun (0: all)")
    parser.add_argument("--output", type=Path, default=None, help="markdown table (and .json beside it)")
    args = parser.parse_args()
    print(f"engine {engine_path()} ({engine_version()})")
    results = []
    for run_dir in args.runs:
        result = compare(run_dir, args.chunks)
        spec = json.loads((run_dir / "spec.json").read_text())
        result["engine"] = spec.get("versions", {}).get("engine", "?")
        for frame in result["frames"]:
            worst = max(frame["difference"].values())
            print(f"{result['run']} step {frame['step']:>8d} {frame['grains']:>5d} grains: "
                  + ("bit-identical" if worst == 0 else
                     ", ".join(f"{k} {v:.3g}" for k, v in frame["difference"].items() if v)))
        results.append(result)
    if args.output:
        args.output.write_text(markdown(results, args.chunks))
        args.output.with_suffix(".json").write_text(json.dumps(results, indent=1) + "\n")
        print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
