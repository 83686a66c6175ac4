"""Benchmark: how a campaign scales with local workers, and what the orchestration costs per run.

Runs one 8-run campaign (two aggregates of N grains, 2 us, no early stop) into two fresh stores, once
with one worker and once with two, side by side in one process, and prints the wall-time ratio
(target of issue 5: >= 1.8 on 2 cores). From the per-run timing.json it prints the orchestration
overhead: the part of each run's wall time that is not the engine (scene, deck, parse into run.h5),
as a fraction of the run (target: < 5 %).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from rich.console import Console

from dustcampaign.assembly.cache import get_aggregate
from dustcampaign.model.materials import SILICA
from dustcampaign.workflow.campaign import Settings, run_campaign

SWEEP = """\
name: scaling
axes:
  n_grains: [{n}]
  velocity: [5.0, 10.0]
  damping_ratio: [0.5, 1.0]
  repeats: 2
numerics:
  timestep: 50.0e-12
  duration: {duration}
  thermo_interval: 10.0e-9
  dump_interval: 0.1e-6
"""


def timed_campaign(root: Path, workers: int, n: int, duration: float) -> tuple[float, list[dict]]:
    sweep = root / f"w{workers}.yaml"
    sweep.write_text(SWEEP.format(n=n, duration=duration))
    store = root / f"store{workers}"
    start = time.perf_counter()
    run_campaign(sweep, Settings(store=str(store), workers=workers), Console(quiet=True))
    wall = time.perf_counter() - start
    timings = [json.loads(p.read_text()) for p in sorted(store.glob("runs/*/timing.json"))]
    return wall, timings


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="grains per aggregate (the larger smoke size)")
    parser.add_argument("--duration", type=float, default=4e-6, help="simulated time per run [s] (the smoke duration)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        # build and relax the aggregate beforehand: that is the cache's work, not the executor's
        for workers in (1, 2):
            get_aggregate(args.n, 0.28, 0, SILICA, cache_dir=root / f"store{workers}" / "aggregates")
        wall1, t1 = timed_campaign(root, 1, args.n, args.duration)
        wall2, t2 = timed_campaign(root, 2, args.n, args.duration)
    overhead = [(t["wall_time"] - t["engine_time"]) / t["wall_time"] for t in t1]
    print(f"8 runs of 2 x {args.n} grains, {args.duration * 1e6:g} us each")
    print(f"  1 worker : {wall1:7.2f} s")
    print(f"  2 workers: {wall2:7.2f} s")
    print(f"  speed-up with 2 workers: {wall1 / wall2:.2f}x (target >= 1.8)")
    print(f"  orchestration overhead per run (1 worker): mean {100 * sum(overhead) / len(overhead):.1f} %, "
          f"max {100 * max(overhead):.1f} % of the run's wall time (target < 5 %)")
    engine_sum = sum(t["engine_time"] for t in t1)
    engine_sum2 = sum(t["engine_time"] for t in t2)
    print(f"  engine time summed over runs: {engine_sum:.2f} s with 1 worker, {engine_sum2:.2f} s with 2 "
          f"({engine_sum2 / engine_sum:.2f}x: what two engines side by side cost each other)")
    print(f"  ideal speed-up given that contention: {2 * engine_sum / engine_sum2:.2f}x")
    print(f"  campaign overhead (1 worker, everything outside the runs' engines): "
          f"{100 * (wall1 - engine_sum) / wall1:.1f} % of the campaign's wall time")


if __name__ == "__main__":
    main()
