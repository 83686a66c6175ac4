"""Timestep error of the sticking threshold of two grains: below which relative speed do they stick?

    nice python benchmarks/sticking_threshold.py [--dt 6.25e-12,12.5e-12,25e-12,50e-12,100e-12]
                                                 [--material silica]

Slow contacts that stick or bounce decide N_s late in a collision (re-assembly), so their timestep
error is what the speed_vs_error benchmark's N_s(dt) reflects. Two scenes, each bisected for the
largest relative speed at which the pair stays bound, at every timestep:

- head-on, normal force only (A = A_orig, no friction): the reference is Eq. 6 integrated by
  solve_ivp (contact_check.damped_restitution_reference); also the restitution at 1.5 x that
  threshold. The adhesive force switches on and off in one step at delta = 0, the error this measures.
- oblique (impact parameter b = 0.5 (r_1 + r_2)) with all friction channels in the static regime: no
  closed form, so the reference is the smallest timestep.
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

from dustcampaign.engine.contact_check import (
    _grain,
    _Runner,
    damped_restitution_reference,
    hertz_contact_time,
)
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import resolve_material


def engine_outcome(run: _Runner, contact: dict, speed: float, dt: float, tag: str,
                   offset: float = 0.0) -> tuple[bool, float]:
    """(stuck, restitution of the normal speed) of an engine collision at relative speed `speed`, the
    grains' centres `offset` x 2r apart across the direction of motion."""
    m = run.material
    r = m.grain_radius
    t_c = hertz_contact_time(m, speed)
    lateral = offset * 2 * r
    along = math.sqrt((2 * r) ** 2 - lateral**2)
    gap = 0.25 * speed * t_c
    steps = int((gap / speed + 30 * t_c) / dt)
    grains = [_grain((-(along + gap) / 2, -lateral / 2, 0), (speed / 2, 0, 0)),
              _grain(((along + gap) / 2, lateral / 2, 0), (-speed / 2, 0, 0))]
    th = run.run(tag, contact, grains, dt, steps, thermo_every=max(1, steps // 200))
    separation = math.dist((th["x1"][-1], th["y1"][-1], th["z1"][-1]), (th["x2"][-1], th["y2"][-1], th["z2"][-1]))
    stuck = bool(separation < 2 * r)
    v_rel = th["vx2"] - th["vx1"]
    return stuck, 0.0 if stuck else float(-v_rel[-1] / v_rel[0])


def bisect(sticks, lo: float, hi: float, rel: float = 1e-3) -> float:
    """Largest speed in [lo, hi] at which sticks(speed) is True (sticks(lo) True, sticks(hi) False)."""
    while hi - lo > rel * hi:
        mid = math.sqrt(lo * hi)
        if sticks(mid):
            lo = mid
        else:
            hi = mid
    return math.sqrt(lo * hi)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dt", default="6.25e-12,12.5e-12,25e-12,50e-12,100e-12", help="timesteps [s], comma-separated")
    ap.add_argument("--material", default=None, help="material YAML (default: silica)")
    args = ap.parse_args()
    m = resolve_material(args.material)
    steps = [float(x) for x in args.dt.split(",")]
    normal = contact_params(m, sliding=False, rolling=False, twisting=False)
    v_ref = bisect(lambda v: not math.isfinite(damped_restitution_reference(m, v)[1]), 1e-3, 10.0, rel=1e-5)
    v_test = 1.5 * v_ref
    e_ref = damped_restitution_reference(m, v_test)[0]
    print(f"{m.name}, head-on, normal force only: solve_ivp threshold {v_ref:.5g} m/s, restitution at "
          f"{v_test:.4g} m/s {e_ref:.5f}")
    print(f"{'dt [ps]':>8s} {'dt/T_R':>7s} {'v_stick [m/s]':>14s} {'rel. error':>10s} {'e(1.5 v_ref)':>13s} {'e error':>9s}")
    with tempfile.TemporaryDirectory() as tmp:
        run = _Runner(m, Path(tmp), niceness=0)
        count = iter(range(10**6))
        for dt in steps:
            v_eng = bisect(lambda v, dt=dt: engine_outcome(run, normal, v, dt, f"s{next(count)}")[0],
                           0.2 * v_ref, 5.0 * v_ref)
            _, e = engine_outcome(run, normal, v_test, dt, f"e{next(count)}")
            print(f"{dt * 1e12:8.2f} {dt / m.rayleigh_time:7.3f} {v_eng:14.5g} {v_eng / v_ref - 1:+10.2e} "
                  f"{e:13.5f} {e - e_ref:+9.1e}")

        friction = contact_params(m, friction="static")
        thresholds = [bisect(lambda v, dt=dt: engine_outcome(run, friction, v, dt, f"o{next(count)}", 0.5)[0],
                             0.1 * v_ref, 20.0 * v_ref) for dt in steps]
        print(f"\n{m.name}, oblique b = 0.5, static friction (sliding, rolling, twisting): reference dt "
              f"{steps[0] * 1e12:g} ps")
        print(f"{'dt [ps]':>8s} {'dt/T_R':>7s} {'v_stick [m/s]':>14s} {'rel. error':>10s}")
        for dt, v in zip(steps, thresholds, strict=True):
            print(f"{dt * 1e12:8.2f} {dt / m.rayleigh_time:7.3f} {v:14.5g} {v / thresholds[0] - 1:+10.2e}")


if __name__ == "__main__":
    main()
