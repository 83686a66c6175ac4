"""Analysis throughput for two 3750-grain aggregates: dump parsing (MB/s), fragments per frame against
freud, a 200 x 200 density map, and peak memory of parsing and analysing a many-frame run.

    nice python benchmarks/analysis_speed.py [--frames 1000] [--n 3750] [--workdir DIR]

Targets (issue 6): parsing >= 100 MB/s; fragments <= 20 ms/frame and not slower than freud;
density map <= 1 s; peak memory of a 1000-frame analysis < 1 GB. The fragment timing uses two of the
paper's aggregates (the builder, N = 3750, phi = 0.28) placed for a collision; for parsing and memory,
synthetic hit-and-stick clusters (dustcampaign.testing) stand in; dumps use the LIGGGHTS 3.8 binary layout.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from dustcampaign.analysis.density import contact_midpoints, density_map
from dustcampaign.analysis.fragments import contact_pairs, fragment_labels
from dustcampaign.assembly.aggregate import build_aggregate
from dustcampaign.assembly.scene import collision_setup
from dustcampaign.engine import contact_graph
from dustcampaign.io.dumps import read_binary_dump
from dustcampaign.testing import MASS, R, binary_frame, two_clusters, write_log

HERE = Path(__file__).resolve().parent
COLS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "radius", "mass",
        "f_dust_energy[1]", "f_dust_energy[2]", "f_dust_energy[3]", "f_dust_energy[4]", "f_dust_energy[5]",
        "f_dust_energy[6]"]
DT = 5e-11
EVERY = 400  # 20 ns between frames


def best_of(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def frame_data(x0: np.ndarray, home: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """Frame k of a synthetic collision: the aggregates approach, then their grains spread out."""
    n = len(x0)
    t = k * EVERY * DT
    sign = np.where(home == 0, 1.0, -1.0)
    v = np.zeros((n, 3))
    v[:, 0] = 5.0 * sign * np.exp(-t / 1e-6)
    x = x0 + 0.1 * R * rng.normal(size=(n, 3)) * min(k, 50) / 50
    data = np.column_stack([np.arange(1, n + 1), np.ones(n), x, v + 0.01 * rng.normal(size=(n, 3)),
                            1e5 * rng.normal(size=(n, 3)), np.full(n, R), np.full(n, MASS),
                            -1e-16 * k * rng.random((n, 5)), np.full(n, -1e-17)])
    return data[rng.permutation(n)]


def write_dump(path: Path, x0, home, frames: int, nchunks: int = 2) -> int:
    rng = np.random.default_rng(0)
    with open(path, "wb") as fh:
        for k in range(frames):
            fh.write(binary_frame(k * EVERY, frame_data(x0, home, k, rng), nchunks=nchunks))
    return path.stat().st_size


def peak_rss_mb() -> float:
    """Peak resident memory of this process (VmHWM; ru_maxrss would carry the parent's over exec)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def stage_write(args) -> None:
    """Subprocess: parse a dump into run.h5, print peak RSS."""
    from dustcampaign.io.runfile import write_run

    home = np.load(args.home)
    t0 = time.perf_counter()
    write_run(args.out, args.dump, args.log, {"benchmark": True}, {"dustcampaign": "bench"}, home)
    print(json.dumps({"seconds": time.perf_counter() - t0, "peak_rss_mb": peak_rss_mb()}))


def stage_analyze(args) -> None:
    """Subprocess: analyze_run on a run.h5, print peak RSS."""
    from dustcampaign.analysis.summary import analyze_run

    t0 = time.perf_counter()
    res = analyze_run(args.out)
    print(json.dumps({"seconds": time.perf_counter() - t0, "peak_rss_mb": peak_rss_mb(),
                      "n_frames": res["n_frames"], "final_Ns": res["final_Ns"]}))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=3750, help="grains per aggregate")
    ap.add_argument("--frames", type=int, default=1000, help="frames of the memory run")
    ap.add_argument("--workdir", default=None, help="scratch directory (default: a temporary one)")
    ap.add_argument("--stage", choices=["write", "analyze"], help=argparse.SUPPRESS)
    ap.add_argument("--dump", help=argparse.SUPPRESS)
    ap.add_argument("--log", help=argparse.SUPPRESS)
    ap.add_argument("--home", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.stage == "write":
        return stage_write(args)
    if args.stage == "analyze":
        return stage_analyze(args)

    tmp = tempfile.TemporaryDirectory(dir=args.workdir)
    work = Path(tmp.name)
    t0 = time.perf_counter()
    x0, home = two_clusters(args.n, seed=0)
    n = len(x0)
    print(f"two aggregates of {args.n} grains ({n} atoms), built in {time.perf_counter() - t0:.1f} s")
    results: dict[str, float] = {}

    # --- parsing ---------------------------------------------------------------------------------
    dump = work / "speed.bin"
    size = write_dump(dump, x0, home, 60)
    # the file is now in the page cache; parse it a few times and take the best
    parse = best_of(lambda: sum(f.natoms for f in read_binary_dump(dump, COLS)), repeat=3)
    results["parse_MB_per_s"] = size / 1e6 / parse
    print(f"parse: {size / 1e6:.1f} MB in {parse * 1e3:.0f} ms = {results['parse_MB_per_s']:.0f} MB/s "
          f"(target >= 100; ratio {results['parse_MB_per_s'] / 100:.2f})")

    # --- fragments vs freud ------------------------------------------------------------------------
    # the frame of the study: two of the paper's aggregates (N = 3750, phi = 0.28) set up to collide
    scene = collision_setup(build_aggregate(3750, 0.28, seed=0), velocity=20.0, seed=1)
    x = scene.positions + 0.05 * R * np.random.default_rng(1).normal(size=scene.positions.shape)
    # interleave ours and freud's runs (the machine is shared) and keep each one's best
    try:
        import freud
    except ImportError:
        freud = None
    best = {"ours": np.inf, "freud": np.inf, "freud_1": np.inf}
    if freud is not None:
        span = 2 * np.abs(x).max() + 10 * R
        box = freud.box.Box.cube(span)
        box.periodic = (False, False, False)
        cl = freud.cluster.Cluster()
    # blocks of 10 calls, not single calls: freud's TBB worker threads keep spinning for a while
    # after a call returns, and would take the cores from a two-thread call that follows at once
    for _ in range(4):
        best["ours"] = min(best["ours"], best_of(lambda: fragment_labels(x, R), repeat=10))
        if freud is not None:
            for key, threads in (("freud", 0), ("freud_1", 1)):
                freud.parallel.set_num_threads(threads)
                best[key] = min(best[key], best_of(
                    lambda: cl.compute((box, x), neighbors={"r_max": 2 * R * (1 + 5e-4)}), repeat=10))
    ours = best["ours"]
    results["fragments_ms"] = ours * 1e3
    if contact_graph.BACKEND == "native":  # the fallback a process uses when native/ is not built
        native, contact_graph._NATIVE = contact_graph._NATIVE, None
        results["fragments_kdtree_ms"] = best_of(lambda: fragment_labels(x, R), repeat=10) * 1e3
        contact_graph._NATIVE = native
        print(f"fragments (kdtree fallback): {results['fragments_kdtree_ms']:.2f} ms/frame, "
              f"{results['fragments_kdtree_ms'] / results['fragments_ms']:.2f}x the native time")
    line = f"fragments ({contact_graph.BACKEND}): {ours * 1e3:.2f} ms/frame (target <= 20)"
    if freud is not None:
        freud.parallel.set_num_threads(0)
        fr, fr1 = best["freud"], best["freud_1"]
        results["freud_ms"] = fr * 1e3
        results["freud_1thread_ms"] = fr1 * 1e3
        results["freud_over_ours"] = fr / ours
        results["freud_1thread_over_ours"] = fr1 / ours
        line += (f"; freud.cluster {fr * 1e3:.1f} ms (all cores), {fr1 * 1e3:.1f} ms (1 thread); "
                 f"freud/ours = {fr / ours:.2f}, {fr1 / ours:.2f} at 1 thread (target >= 1; ours on one thread)")
    else:
        line += "; freud not installed"
    print(line)

    # --- density map -------------------------------------------------------------------------------
    pairs = contact_pairs(x0, R)
    mid = contact_midpoints(x0, pairs)
    energy = np.random.default_rng(2).random(n) * 1e-15
    for name, pts, w in (("grains", x0, None), ("contacts", mid, None), ("kinetic energy", x0, energy)):
        t = best_of(lambda pts=pts, w=w: density_map(pts, R, weights=w, shape=(200, 200)), repeat=3)
        results[f"density_{name.replace(' ', '_')}_s"] = t
        print(f"density map 200x200 ({name}, {len(pts)} points): {t * 1e3:.0f} ms "
              f"(target <= 1000; ratio {1.0 / t:.1f}x under)")

    # --- peak memory of a many-frame run ------------------------------------------------------------
    big = work / "dump.bin"
    t = time.perf_counter()
    size = write_dump(big, x0, home, args.frames)
    print(f"memory run: wrote {args.frames} frames, {size / 1e6:.0f} MB of dump in {time.perf_counter() - t:.0f} s")
    steps = np.arange(args.frames) * EVERY
    thermo = {"Step": steps.astype(float), "KinEng": np.zeros(args.frames)}
    for c in ("w_fn", "w_fs", "w_tr", "w_ts", "w_tt", "e_pot"):
        thermo[c] = np.zeros(args.frames)
    log = write_log(work / "log.liggghts", "dump.bin", COLS, thermo, DT)
    np.save(work / "home.npy", home)
    out = work / "run" / "run.h5"
    common = ["--dump", str(big), "--log", str(log), "--home", str(work / "home.npy"), "--out", str(out)]
    for stage in ("write", "analyze"):
        proc = subprocess.run([sys.executable, __file__, "--stage", stage, *common], capture_output=True, text=True)
        if proc.returncode != 0:
            raise SystemExit(proc.stderr)
        r = json.loads(proc.stdout.strip().splitlines()[-1])
        results[f"{stage}_seconds"] = r["seconds"]
        results[f"{stage}_peak_rss_mb"] = r["peak_rss_mb"]
        extra = ""
        if stage == "write":
            rate = size / 1e6 / r["seconds"]
            results["write_run_MB_per_s"] = rate
            extra = f", {rate:.0f} MB/s of dump into run.h5 ({out.stat().st_size / 1e6:.0f} MB)"
        print(f"{stage} {args.frames} frames: {r['seconds']:.1f} s, peak RSS {r['peak_rss_mb']:.0f} MB "
              f"(target < 1024; ratio {1024 / r['peak_rss_mb']:.1f}x under){extra}")
    print(json.dumps(results, indent=2))
    tmp.cleanup()


if __name__ == "__main__":
    main()
