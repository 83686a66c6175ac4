"""Benchmark: time to build the paper's aggregates (N = 1250, 2500, 3750 at phi = 0.28) and its growth.

Prints the best-of-`--repeat` wall and CPU time per size and the exponent p of t ~ N^p (least
squares in log-log); the issue's budget is 10 s for N = 3750 on one core. Builds only, no I/O.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from dustcampaign.assembly.aggregate import build_aggregate

SIZES = (1250, 2500, 3750)
BUDGET_S = 10.0


def time_build(n: int, repeat: int, seed: int = 0) -> tuple[float, float]:
    """Best wall and CPU seconds of `repeat` builds of N grains at phi = 0.28."""
    walls, cpus = [], []
    for k in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        build_aggregate(n, 0.28, seed=seed + k)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus)


def main() -> None:
    """Run the benchmark and print one line per size plus the growth exponent."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="builds per size (best is kept)")
    args = parser.parse_args()
    walls = []
    print(f"{'N':>6s} {'wall [s]':>10s} {'cpu [s]':>10s}")
    for n in SIZES:
        wall, cpu = time_build(n, args.repeat)
        walls.append(wall)
        print(f"{n:6d} {wall:10.3f} {cpu:10.3f}")
    p = np.polyfit(np.log(SIZES), np.log(walls), 1)[0]
    print(f"growth exponent t ~ N^p: p = {p:.2f}")
    verdict = "within" if walls[-1] <= BUDGET_S else "OVER"
    print(f"N = {SIZES[-1]}: {walls[-1]:.2f} s, {verdict} the {BUDGET_S:.0f} s budget")


if __name__ == "__main__":
    main()
