"""Benchmark: particle-steps per second of the dust contact model on one core, against LIGGGHTS.

A head-on collision of two N = 1250 aggregates (phi = 0.28, paper §2.3) at 20 m/s, dt = 50 ps,
run for `--steps` steps with (1) pair_style gran model dust (static friction, energy channels on),
(2) the same in kinetic mode, (3) the dust model with energy channels off, (a) LIGGGHTS's built-in
`gran model hertz tangential history cohesion sjkr rolling_friction cdt` with the stock `liggghts`
binary, and (b) the floor: the dust style with forces off (neighbour lists and integration only), also with
LIGGGHTS's nve/sphere in place of fix nve/sphere/dust (floor-nve/sphere: the floor as it was before that fix,
the one the dust / floor target of the engine's issue was set against).
Each variant runs `--repeat` times (default 5), interleaved, best time kept; prints M particle-steps/s and
the ratios of the best rates, and beside each the median and range of the same ratio taken round by round
(the runs of one round follow each other, so their ratio suffers less from the machine's changing load). On a shared virtual machine a single run's time varies by up to 1.5x, so compare the ratios
of one invocation, never absolute rates from different ones.
Each dust variant's pair style is also given in ns per contact per step (the pair section's share of
the loop time over the touching pairs at the end, which hardly change in this window).
`--compare ENGINE` also runs the three dust variants with another liggghts-dust binary (e.g. one built
from an earlier commit with `make -C native OUT=DIR`), interleaved with the rest, and prints this
engine's rate over that one's per variant: an engine change measured before and after in one invocation.
The dust decks integrate with fix nve/sphere/dust (LIGGGHTS's nve/sphere, bit for bit, vectorised); an
engine from before it runs them with nve/sphere, as does the built-in model's stock binary.
"""

from __future__ import annotations

import argparse
import math
import re
import statistics
import tempfile
from pathlib import Path

from dustcampaign.assembly.aggregate import build_aggregate
from dustcampaign.assembly.datafile import write_data_file
from dustcampaign.assembly.scene import collision_setup
from dustcampaign.engine.decks import render_deck
from dustcampaign.engine.launch import engine_path, run_deck, stock_engine_path
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import SILICA

BUILTIN = {
    "youngs_modulus": SILICA.youngs_modulus,
    "poisson_ratio": SILICA.poisson_ratio,
    "restitution": 0.5,
    "friction": 0.5,
    "rolling_friction": 0.1,
    # SJKR force = k * contact area; k chosen so that it balances Hertz at the dust model's delta_0
    # (k pi a^2 = 2 pi gamma r), so the built-in aggregates stay as connected as the dust ones
    "cohesion_energy_density": SILICA.adhesive_force / (math.pi * SILICA.contact_radius**2),
}
LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
PAIR = re.compile(r"Pair\s+time \(%\) = [0-9.eE+-]+ \(([0-9.eE+-]+)\)")


DUST_VARIANTS = ("dust", "dust-kinetic", "dust-noenergy")


def measure(workdir: Path, data: Path, variant: str, steps: int, skin: float,
            compare: Path | None = None) -> tuple[float, float, float, float]:
    """(particle-steps per second, percent of the loop in the pair style, contacts at the end, ns per
    contact-step in the pair style) of one run; variant "compared-X" is dust variant X run with the
    binary `compare`."""
    contact = None
    builtin = None
    binary = engine_path()
    if variant.startswith("compared-"):
        binary, variant = compare, variant.removeprefix("compared-")
    if variant == "builtin":
        builtin, binary = BUILTIN, stock_engine_path()
        contact = contact_params(SILICA)
    elif variant in ("floor", "floor-nve/sphere"):
        contact = dict(contact_params(SILICA), forces=False)
    elif variant == "dust-kinetic":
        contact = contact_params(SILICA, friction="kinetic")
    elif variant == "dust-noenergy":
        contact = contact_params(SILICA, energy=False)
    else:
        contact = contact_params(SILICA)
    params = {"data_file": data, "skin": skin, "dt": 50e-12, "steps": steps, "thermo_every": steps,
              "dump_file": None, "contact": contact, "builtin": builtin}
    deck = render_deck("cluster_scene.j2", params)
    if variant == "floor-nve/sphere":
        deck = with_nve_sphere(deck)
    run = run_deck(deck_for_engine(deck, binary), workdir / variant.replace("/", "-"), engine=binary)
    text = run.log_path.read_text()
    loops = LOOP.findall(text)
    if run.returncode != 0 or not loops:
        raise SystemExit(f"{variant}: engine failed, see {run.log_path}")
    seconds, _, nsteps, natoms = loops[-1]
    pair = PAIR.findall(text)
    pair_share = float(pair[-1]) if pair else float("nan")
    contacts = last_thermo_value(text)
    ns_per_contact = pair_share / 100 * float(seconds) / (contacts * int(nsteps)) * 1e9
    return int(nsteps) * int(natoms) / float(seconds), pair_share, contacts, ns_per_contact


def round_ratios(rounds: list[dict[str, float]], variant: str, reference: str) -> str:
    """The median and range of one ratio of rates taken within each round (its runs follow each other, so
    they share the machine's state of the moment): 'median 2.41, 2.10-2.63'."""
    ratios = sorted(r[variant] / r[reference] for r in rounds)
    return f"median {statistics.median(ratios):.2f}, {ratios[0]:.2f}-{ratios[-1]:.2f}"


def with_nve_sphere(deck: str) -> str:
    """The deck integrating with LIGGGHTS's nve/sphere instead of fix nve/sphere/dust (the same step, bit for bit)."""
    return deck.replace("nve/sphere/dust", "nve/sphere")


def deck_for_engine(deck: str, binary: Path) -> str:
    """The deck as `binary` can run it: an engine from before fix nve/sphere/dust (its style name is not in
    the binary) integrates with nve/sphere."""
    return deck if b"nve/sphere/dust" in Path(binary).read_bytes() else with_nve_sphere(deck)


def last_thermo_value(text: str) -> float:
    """The last thermo line's last column (c_dust_ncontact): 2 x touching pairs at the end."""
    rows = [line.split() for line in text.splitlines()]
    rows = [w for w in rows if len(w) == 4 and w[0].isdigit()]
    return float(rows[-1][3]) / 2 if rows else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skin", type=float, default=0.3, help="neighbour skin in grain radii")
    parser.add_argument("--velocity", type=float, default=20.0)
    parser.add_argument("--compare", type=Path, metavar="ENGINE",
                        help="another liggghts-dust binary: its dust variant is timed too, interleaved")
    args = parser.parse_args()

    agg = build_aggregate(1250, 0.28, seed=1)
    scene = collision_setup(agg, args.velocity, seed=2)
    variants = DUST_VARIANTS + ("builtin", "floor", "floor-nve/sphere")
    if args.compare:
        variants += tuple(f"compared-{v}" for v in DUST_VARIANTS)
    best: dict[str, tuple[float, float, float, float]] = {}
    rounds: list[dict[str, float]] = []  # each round's rates, variant by variant
    with tempfile.TemporaryDirectory(prefix="engine-bench-") as tmp:
        tmp = Path(tmp)
        data = write_data_file(tmp / "collision.data", scene.positions, SILICA.grain_radius, SILICA.density,
                               velocities=scene.velocities)
        for _ in range(args.repeat):
            rounds.append({})
            for variant in variants:
                result = measure(tmp, data, variant, args.steps, args.skin * SILICA.grain_radius, args.compare)
                rounds[-1][variant] = result[0]
                if variant not in best or result[0] > best[variant][0]:
                    best[variant] = result
    print(f"two N=1250 aggregates at {args.velocity:g} m/s, dt 50 ps, {args.steps} steps, "
          f"skin {args.skin:g} r, one core, best of {args.repeat}")
    for variant in variants:
        rate, pair, contacts, ns = best[variant]
        per_contact = f", {ns:.1f} ns per contact-step" if not variant.startswith("floor") else ""
        print(f"  {variant:<24s} {rate / 1e6:8.3f} M particle-steps/s   (pair {pair:.3g}% of the loop{per_contact}, "
              f"{contacts:.0f} contacts at the end)")
    ref, floor = best["builtin"][0], best["floor"][0]
    for variant in DUST_VARIANTS:
        print(f"ratio {variant + ' / built-in':<26s} {best[variant][0] / ref:6.2f}   "
              f"{variant} / floor {best[variant][0] / floor:5.2f}   "
              f"(rounds: {round_ratios(rounds, variant, 'builtin')}; {round_ratios(rounds, variant, 'floor')})")
    print(f"ratio {'floor / built-in':<26s} {floor / ref:6.2f}")
    old_floor = best["floor-nve/sphere"][0]
    for variant in DUST_VARIANTS:
        print(f"ratio {variant + ' / floor-nve/sphere':<26s} {best[variant][0] / old_floor:6.2f}   (against the floor that "
              f"integrates with nve/sphere; rounds: {round_ratios(rounds, variant, 'floor-nve/sphere')})")
    if args.compare:
        print(f"compared: {args.compare}")
        for variant in DUST_VARIANTS:
            other = best[f"compared-{variant}"][0]
            print(f"ratio {variant + ' / compared':<26s} {best[variant][0] / other:6.2f}   (this engine over that one; "
                  f"that one: {other / ref:.2f} x built-in, {other / floor:.2f} x floor; "
                  f"rounds: {round_ratios(rounds, variant, f'compared-{variant}')})")


if __name__ == "__main__":
    main()
