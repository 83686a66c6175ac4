"""Two- and three-grain validation scenes of the dust contact model, run through the real engine.

Each scene renders liggghts_templates/grain_scene.j2, runs it with engine.run_deck and compares
one measured number against the analytic value from materials.py; nothing here edits a deck by hand.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.special import beta

from .contact_model import WORK_CHANNELS, contact_params
from .decks import render_deck
from .engine import first_error, run_deck
from .errors import DustError
from .materials import Material

SCENES = (
    "pull_off_work",
    "equilibrium_overlap",
    "elastic_restitution",
    "hertz_contact_time",
    "damped_restitution",
    "sliding_yield",
    "rolling_yield",
    "twisting_yield",
    "resting_dimer",
    "energy_closure",
)


@dataclass
class SceneResult:
    name: str
    measured: float
    expected: float
    rel_error: float
    tolerance: float
    passed: bool
    note: str = ""

    def to_dict(self) -> dict:
        out = asdict(self)
        if not out["note"]:
            del out["note"]
        return out


# ---------------------------------------------------------------------------
# reading a LIGGGHTS log
# ---------------------------------------------------------------------------
def read_thermo(log_path: Path) -> dict[str, np.ndarray]:
    """Columns of the last thermo block (the last `run`) in a log, keyed by header word (e.g. 'e_kin')."""
    blocks: list[tuple[list[str], list[list[float]]]] = []
    names: list[str] | None = None
    for line in Path(log_path).read_text(errors="replace").splitlines():
        words = line.split()
        if words and words[0] == "Step":
            names = words
            blocks.append((names, []))
        elif line.startswith("Loop time"):
            names = None
        elif names is not None and len(words) == len(names):
            try:
                blocks[-1][1].append([float(w) for w in words])
            except ValueError:
                continue
    if not blocks or not blocks[-1][1]:
        raise DustError(f"{log_path}: no thermo output found (did the engine run?)")
    header, rows = blocks[-1]
    data = np.array(rows)
    return {name.lower(): data[:, k] for k, name in enumerate(header)}


# ---------------------------------------------------------------------------
# analytic references that materials.py does not carry
# ---------------------------------------------------------------------------
def hertz_contact_time(material: Material, velocity: float) -> float:
    """Duration of an elastic (gamma = 0, A = 0) head-on Hertz impact of two grains at relative speed v.

    With F = (2/3) M sqrt(r/2) delta^(3/2) (Eq. 6 without adhesion and damping) and reduced mass m/2:
    delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), E* = M/2, R* = r/2, and
    t_c = 2 (delta_max / v) * int_0^1 dx / sqrt(1 - x^(5/2)) = 2 (delta_max / v) (2/5) B(2/5, 1/2).
    """
    m_red = material.grain_mass / 2.0
    e_star = material.indentation_modulus / 2.0
    r_star = material.grain_radius / 2.0
    delta_max = (15.0 * m_red * velocity**2 / (16.0 * e_star * math.sqrt(r_star))) ** 0.4
    return 2.0 * delta_max / velocity * 0.4 * beta(0.4, 0.5)


def campaign_timestep(material: Material) -> float:
    """The paper's 50 ps for silica, scaled by the Rayleigh time for other materials."""
    from .materials import SILICA

    return 50e-12 * material.rayleigh_time / SILICA.rayleigh_time


# ---------------------------------------------------------------------------
# running one scene
# ---------------------------------------------------------------------------
def _grain(pos, vel=(0.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0), motion: str = "dynamic") -> dict:
    return {
        "pos": [float(p) for p in pos],
        "vel": [float(v) for v in vel],
        "omega": [float(w) for w in omega],
        "dynamic": motion == "dynamic",
        "driven": motion == "driven",
    }


class _Runner:
    def __init__(self, material: Material, workdir: Path, niceness: int) -> None:
        self.material = material
        self.workdir = workdir
        self.niceness = niceness

    def run(self, name: str, contact: dict, grains: list[dict], dt: float, steps: int,
            thermo_every: int = 1) -> dict[str, np.ndarray]:
        r = self.material.grain_radius
        params = {
            "contact": contact,
            "radius": r,
            "density": self.material.density,
            "box": [-40 * r, 40 * r] * 3,
            "skin": 0.3 * r,
            "grains": grains,
            "dt": dt,
            "steps": int(steps),
            "thermo_every": int(thermo_every),
        }
        deck = render_deck("grain_scene.j2", params)
        run = run_deck(deck, self.workdir / name, deck_name="in.scene", niceness=self.niceness)
        err = first_error(run.log_path)
        if run.returncode != 0 or err:
            raise DustError(f"scene {name}: the engine failed ({err or 'exit code ' + str(run.returncode)}); "
                            f"see {run.log_path}")
        return read_thermo(run.log_path)


def _result(name: str, measured: float, expected: float, tolerance: float, passed: bool | None = None,
            note: str = "", absolute: bool = False) -> SceneResult:
    if absolute or expected == 0:
        err = abs(measured - expected)
    else:
        err = abs(measured - expected) / abs(expected)
    ok = err <= tolerance if passed is None else passed
    return SceneResult(name, float(measured), float(expected), float(err), float(tolerance), bool(ok), note)


def _overlap(th: dict, a: int, b: int, r: float) -> np.ndarray:
    d = np.sqrt(sum((th[f"{c}{a}"] - th[f"{c}{b}"]) ** 2 for c in "xyz"))
    return 2 * r - d


# ---------------------------------------------------------------------------
# the scenes
# ---------------------------------------------------------------------------
def pull_off_work(run: _Runner, mode: str) -> SceneResult:
    """Grain 2 is driven away from a fixed grain 1 from delta_0 to past contact, no friction or damping;
    the work of the pulling agent, -int F_pair dx (trapezoid over every step), against E_break."""
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, damping_a=0.0, friction=mode, sliding=False, rolling=False, twisting=False)
    n_steps, dt = 4000, 1e-12
    speed = d0 / (n_steps * dt)
    grains = [_grain((0, 0, 0), motion="fixed"), _grain((2 * r - d0, 0, 0), (speed, 0, 0), motion="driven")]
    th = run.run("pull_off_work", c, grains, dt, int(n_steps * 1.05))
    delta = _overlap(th, 1, 2, r)
    inside = delta > 0
    x, f = th["x2"][inside], -th["fx2"][inside]  # the agent's force balances the pair force on grain 2
    work = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))
    work += f[-1] * delta[inside][-1]  # the last sliver to delta = 0 (force there is the adhesion)
    return _result("pull_off_work", work, m.e_break, 5e-3)


def _relax_steps(m: Material, dt: float, decay_times: float) -> int:
    """Steps for `decay_times` e-folds of the normal oscillation amplitude under damping A_orig."""
    a0 = m.contact_radius
    tau = 3.0 * (m.grain_mass / 2.0) / (m.indentation_modulus * a0 * m.damping_a_orig)
    return int(decay_times * tau / dt)


def equilibrium_overlap(run: _Runner, mode: str) -> SceneResult:
    """A pair placed at delta_0 / 2 at rest relaxes under damping A_orig; its final overlap vs delta_0."""
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, friction=mode)
    dt = campaign_timestep(m) / 2
    steps = _relax_steps(m, dt, 25)
    grains = [_grain((-(2 * r - 0.5 * d0) / 2, 0, 0)), _grain(((2 * r - 0.5 * d0) / 2, 0, 0))]
    th = run.run("equilibrium_overlap", c, grains, dt, steps, thermo_every=max(1, steps // 100))
    return _result("equilibrium_overlap", _overlap(th, 1, 2, r)[-1], d0, 5e-3)


def _head_on(run: _Runner, name: str, contact: dict, speed: float = 1.0) -> tuple[dict, float]:
    m = run.material
    r = m.grain_radius
    t_c = hertz_contact_time(m, speed)
    dt = t_c / 2000
    gap = 0.25 * speed * t_c
    steps = int((gap / speed + 1.5 * t_c) / dt)
    grains = [_grain((-(2 * r + gap) / 2, 0, 0), (speed / 2, 0, 0)), _grain(((2 * r + gap) / 2, 0, 0), (-speed / 2, 0, 0))]
    return run.run(name, contact, grains, dt, steps), dt


def elastic_scenes(run: _Runner, mode: str) -> list[SceneResult]:
    """A = 0, gamma = 0, friction off, head-on at 1 m/s: restitution 1 and the Hertz contact time."""
    m = run.material
    r = m.grain_radius
    c = contact_params(m, damping_a=0.0, surface_energy=0.0, friction=mode, sliding=False, rolling=False,
                       twisting=False)
    th, dt = _head_on(run, "elastic", c)
    v_rel = th["vx2"] - th["vx1"]
    e = -v_rel[-1] / v_rel[0]
    delta = _overlap(th, 1, 2, r)
    t = th["step"] * dt
    inside = np.nonzero(delta > 0)[0]
    if inside.size == 0:
        raise DustError("scene elastic: the grains never touched")
    i0, i1 = inside[0], inside[-1]

    def crossing(k0: int, k1: int) -> float:  # linear interpolation of delta = 0 between samples
        return t[k0] + (t[k1] - t[k0]) * (0 - delta[k0]) / (delta[k1] - delta[k0])

    duration = crossing(i1, i1 + 1) - crossing(i0 - 1, i0)
    return [
        _result("elastic_restitution", e, 1.0, 1e-3, absolute=True),
        _result("hertz_contact_time", duration, hertz_contact_time(m, 1.0), 2e-2),
    ]


def damped_restitution(run: _Runner, mode: str) -> SceneResult:
    """A = A_orig, the material's gamma, friction on, head-on at 1 m/s: e < 1 and w_fn never grows."""
    m = run.material
    c = contact_params(m, friction=mode)
    th, _ = _head_on(run, "damped_restitution", c)
    v_rel = th["vx2"] - th["vx1"]
    e = max(0.0, -v_rel[-1] / v_rel[0])
    w_fn = th["w_fn"]
    gain = float(np.max(np.diff(w_fn), initial=0.0))
    scale = max(abs(float(w_fn[-1])), 1e-300)
    monotone = gain <= 1e-9 * scale
    note = f"f_n channel: total work {w_fn[-1]:.6g} J, largest single-sample gain {gain:.3g} J"
    return _result("damped_restitution", e, 1.0, 0.0, passed=bool(e < 1.0 and monotone and w_fn[-1] < 0),
                   note=note)


def _tangential(th: dict, k: int, other: int, prefix: str = "f") -> np.ndarray:
    n = np.stack([th[f"{c}{k}"] - th[f"{c}{other}"] for c in "xyz"], axis=1)
    n /= np.linalg.norm(n, axis=1)[:, None]
    vec = np.stack([th[f"{prefix}{c}{k}"] for c in "xyz"], axis=1)
    return vec - np.sum(vec * n, axis=1)[:, None] * n, n


def sliding_yield(run: _Runner, mode: str) -> SceneResult:
    """Grain 2 is driven tangentially at 1 m/s past a fixed grain 1 from delta_0, sliding only;
    the tangential force at the end against Eq. 9 at the overlap of that moment."""
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, damping_a=0.0, friction=mode, rolling=False, twisting=False)
    a0 = m.contact_radius
    slip = math.pi * a0 * (2 - m.poisson_ratio) / 8  # the static spring's yield displacement
    speed, dt = 1.0, 10e-12
    steps = int(1.5 * slip / (speed * dt))
    grains = [_grain((0, 0, 0), motion="fixed"), _grain((2 * r - d0, 0, 0), (0, speed, 0), motion="driven")]
    th = run.run("sliding_yield", c, grains, dt, steps)
    ft, _ = _tangential(th, 2, 1)
    delta = _overlap(th, 1, 2, r)[-1]
    return _result("sliding_yield", float(np.linalg.norm(ft[-1])), m.sliding_force_at(delta), 1e-2)


def rolling_yield(run: _Runner, mode: str) -> SceneResult:
    """Two fixed grains at delta_0 spin oppositely about an axis normal to the contact (pure rolling);
    the torque on grain 1 at the end against Eq. 11."""
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, friction=mode)
    theta_yield = m.rolling_yield_length / (r / 2)
    dt, steps = 10e-12, 600
    w = 3 * theta_yield / (2 * steps * dt)
    grains = [_grain((0, 0, 0), omega=(0, 0, w), motion="fixed"),
              _grain((2 * r - d0, 0, 0), omega=(0, 0, -w), motion="fixed")]
    th = run.run("rolling_yield", c, grains, dt, steps)
    tau = math.sqrt(th["tx1"][-1] ** 2 + th["ty1"][-1] ** 2 + th["tz1"][-1] ** 2)
    return _result("rolling_yield", tau, m.rolling_torque, 1e-2)


def twisting_yield(run: _Runner, mode: str) -> SceneResult:
    """Two fixed grains at delta_0 spin oppositely about the line of centres (pure twisting);
    the torque on grain 1 at the end against Eq. 12."""
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, friction=mode)
    dt, steps = 10e-12, 600
    w = 3 * (1 / (2 * math.pi)) / (2 * steps * dt)
    grains = [_grain((0, 0, 0), omega=(w, 0, 0), motion="fixed"),
              _grain((2 * r - d0, 0, 0), omega=(-w, 0, 0), motion="fixed")]
    th = run.run("twisting_yield", c, grains, dt, steps)
    tau = math.sqrt(th["tx1"][-1] ** 2 + th["ty1"][-1] ** 2 + th["tz1"][-1] ** 2)
    return _result("twisting_yield", tau, m.twisting_torque, 1e-2)


def resting_dimer(run: _Runner, mode: str) -> SceneResult:
    """A pair on an oblique axis relaxes from 0.9 delta_0 (damping A_orig, every friction on), then is
    left alone for 1e5 steps of the campaign timestep. Measured: the largest kinetic energy of that
    window in units of E_break; it must stay below 1e-6 (static mode) and must not grow (second half
    of the window no higher than the first)."""
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, friction=mode)
    dt = campaign_timestep(m)
    relax = max(_relax_steps(m, dt, 40), 1000)
    window, every = 100_000, 500
    relax = (relax // every + 1) * every
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    half = (2 * r - 0.9 * d0) / 2
    grains = [_grain(-half * axis), _grain(half * axis)]
    th = run.run("resting_dimer", c, grains, dt, relax + window, thermo_every=every)
    ke = (th["e_kin"] + th["e_rot"])[th["step"] >= relax] / m.e_break
    first, second = ke[: ke.size // 2], ke[ke.size // 2:]
    never_grows = bool(second.max() <= max(first.max(), 1e-30))
    peak = float(ke.max())
    note = f"kinetic energy at the end of the window {ke[-1]:.3g} E_break; never grows: {never_grows}"
    passed = never_grows and (peak <= 1e-6 if mode == "static" else True)
    if mode != "static":
        note += " (the 1e-6 bound applies to static mode; reported only)"
    return _result("resting_dimer", peak, 0.0, 1e-6, passed=passed, note=note, absolute=True)


def _closure_run(run: _Runner, mode: str, dt: float, name: str) -> tuple[float, dict]:
    m = run.material
    r, d0 = m.grain_radius, m.equilibrium_overlap
    c = contact_params(m, friction=mode)
    speed = 5.0
    b_y, b_z = 1.0 * r, 0.5 * r
    x3 = (2 * r - d0) / 2 + math.sqrt(4 * r * r - b_y * b_y - b_z * b_z) + 0.02 * r
    grains = [_grain((-(2 * r - d0) / 2, 0, 0)), _grain(((2 * r - d0) / 2, 0, 0)),
              _grain((x3, b_y, b_z), (-speed, 0, 0), omega=(0.1 * speed / r, 0, 0))]  # spin: excites twisting
    steps = int(round(200e-9 / dt))
    th = run.run(name, c, grains, dt, steps, thermo_every=max(1, steps // 2000))
    e_total = th["e_total"]
    return float(np.max(np.abs(e_total - e_total[0])) / abs(e_total[0])), th


def energy_closure(run: _Runner, mode: str) -> SceneResult:
    """A dimer at rest at delta_0 is hit obliquely by a third, slightly spinning grain at 5 m/s, every
    channel on;
    max over time of |E_kin + E_rot + E_pot - sum(w) - E_0| / E_0, at a quarter of the campaign timestep.

    The closure error is dominated by the jump of the adhesive force at delta = 0 (Eq. 6): a contact
    that forms or breaks inside a step misses up to (1/2) 2 pi gamma r v dt of work, so the error is
    first order in dt; the note reports the value at the campaign timestep as well."""
    dt = campaign_timestep(run.material)
    err, th = _closure_run(run, mode, dt / 4, "energy_closure")
    err_campaign, _ = _closure_run(run, mode, dt, "energy_closure_campaign_dt")
    e0 = th["e_total"][0]
    dissipated = -sum(float(th[w][-1]) for w in WORK_CHANNELS)
    note = (f"dt {dt / 4:.3g} s (at the campaign dt {dt:.3g} s: {err_campaign:.3g}); channels "
            + ", ".join(f"{w} {th[w][-1]:.4g}" for w in WORK_CHANNELS)
            + f" J; dissipated {dissipated / e0:.3g} E_0")
    return _result("energy_closure", err, 0.0, 1e-3, note=note, absolute=True)


_SCENE_FUNCS: tuple[Callable[[_Runner, str], SceneResult | list[SceneResult]], ...] = (
    pull_off_work, equilibrium_overlap, elastic_scenes, damped_restitution, sliding_yield,
    rolling_yield, twisting_yield, resting_dimer, energy_closure,
)


def contact_check(material: Material, mode: str = "static", workdir: str | Path | None = None,
                  niceness: int = 0) -> list[SceneResult]:
    """Run every scene for `material` in friction `mode`; results in the order of SCENES."""
    if mode not in ("static", "kinetic"):
        raise DustError(f"--mode must be static or kinetic, got {mode!r}")
    with tempfile.TemporaryDirectory(prefix="contact-check-") as tmp:
        base = Path(workdir) if workdir is not None else Path(tmp)
        runner = _Runner(material, base, niceness)
        results: list[SceneResult] = []
        for func in _SCENE_FUNCS:
            out = func(runner, mode)
            results.extend(out if isinstance(out, list) else [out])
    order = {name: k for k, name in enumerate(SCENES)}
    return sorted(results, key=lambda res: order[res.name])
