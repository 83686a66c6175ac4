"""Two- and three-grain validation scenes of the dust contact model, run through the real engine.

Each scene renders liggghts_templates/grain_scene.j2, runs it with engine.run_deck and compares one
measured number against materials.py or an independent Python reference; nothing here edits a deck by hand.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.special import beta

from ..channels import BY_KEY
from ..errors import DustError
from ..io.dumps import read_thermo
from ..model.contact_model import FRICTION_MODES, WORK_CHANNELS, contact_params
from ..model.materials import Material
from .decks import render_deck
from .launch import first_error, run_deck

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


# the unit of each scene's measured and expected value (SI; "" for a ratio)
SCENE_UNITS = {
    "pull_off_work": "J",
    "equilibrium_overlap": "m",
    "elastic_restitution": "",
    "hertz_contact_time": "s",
    "damped_restitution": "",
    "sliding_yield": "N",
    "rolling_yield": "N m",
    "twisting_yield": "N m",
    "resting_dimer": "E_break",
    "energy_closure": "of E_0",
}


@dataclass
class SceneResult:
    """One scene's measured value against its reference, both in `unit` (SCENE_UNITS); `rel_error` is
    relative, or absolute in `unit` where the reference is 0 or the scene says so."""

    name: str
    measured: float
    expected: float
    rel_error: float
    tolerance: float
    passed: bool
    note: str = ""

    @property
    def unit(self) -> str:
        return SCENE_UNITS[self.name]

    def to_dict(self) -> dict:
        out = asdict(self) | {"unit": self.unit}
        if not out["note"]:
            del out["note"]
        return out


# ---------------------------------------------------------------------------
# reading a LIGGGHTS log
# ---------------------------------------------------------------------------
def read_scene_thermo(log_path: Path) -> dict[str, np.ndarray]:
    """Columns of the last thermo section (the last `run`) of a scene's log (dumps.read_thermo), keyed
    by header word in lower case (e.g. 'e_kin', 'step')."""
    thermo = read_thermo(log_path, last_run=True)
    if not thermo or not len(next(iter(thermo.values()))):
        raise DustError(f"{log_path}: no thermo output found (did the engine run?)")
    return {name.lower(): values for name, values in thermo.items()}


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


# Impact speed of the damped head-on scene, in units of the sticking velocity v_stick (see below).
DAMPED_SPEED_FACTOR = 5.0


def sticking_velocity(material: Material) -> float:
    """v_stick = sqrt(2 E_break / mu), mu = m/2: the relative speed whose kinetic energy equals E_break,
    below which a bound, dissipation-free pair (at delta_0) cannot separate [m/s]."""
    return math.sqrt(2.0 * material.e_break / (material.grain_mass / 2.0))


def damped_restitution_reference(material: Material, velocity: float,
                                 damping_a: float | None = None) -> tuple[float, float]:
    """Restitution coefficient and contact duration of a head-on two-grain impact at relative speed v,
    from the 1-D two-body equation of Eq. 6 (adhesion + Hertz + damping) integrated by solve_ivp.

    With delta the overlap and F_n attractive positive, the reduced mass mu = m/2 obeys
        mu d2delta/dt2 = +F_n = 2 pi gamma r - (2/3) M sqrt(r delta / 2) (delta + A ddelta/dt),
    (an attractive force pulls the grains together and so increases the overlap), from delta = 0,
    ddelta/dt = v, until delta returns to 0 (event). e = -ddelta/dt(end) / v; (0, inf) if it never does.
    """
    m = material
    a_damp = m.damping_a_orig if damping_a is None else float(damping_a)
    mu = m.grain_mass / 2.0
    half_r = m.grain_radius / 2.0
    stiff = 2.0 / 3.0 * m.indentation_modulus
    f_adh = m.adhesive_force

    def rhs(_t: float, y: np.ndarray) -> list[float]:
        delta, rate = y
        a = math.sqrt(half_r * max(delta, 0.0))
        return [rate, (f_adh - stiff * a * (delta + a_damp * rate)) / mu]

    def leaves(_t: float, y: np.ndarray) -> float:
        return y[0]

    leaves.terminal = True  # type: ignore[attr-defined]
    leaves.direction = -1  # type: ignore[attr-defined]
    t_c = hertz_contact_time(m, velocity)
    delta_scale = velocity * t_c
    sol = solve_ivp(rhs, (0.0, 100.0 * t_c), [0.0, velocity], method="DOP853", rtol=1e-12,
                    atol=[1e-12 * delta_scale, 1e-12 * velocity], events=leaves)
    if sol.t_events[0].size == 0:
        return 0.0, math.inf
    return float(-sol.y_events[0][0][1] / velocity), float(sol.t_events[0][0])


def campaign_timestep(material: Material) -> float:
    """The paper's 50 ps for silica, scaled by the Rayleigh time for other materials."""
    from ..model.materials import SILICA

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
        return read_scene_thermo(run.log_path)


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


def _head_on(run: _Runner, name: str, contact: dict, speed: float = 1.0,
             duration: float | None = None) -> tuple[dict, float]:
    """Head-on pair at relative speed `speed`, dt = t_c/2000 (Hertz t_c), run 1.5 contact durations
    past touching (`duration`, default the Hertz time)."""
    m = run.material
    r = m.grain_radius
    t_c = hertz_contact_time(m, speed)
    dt = t_c / 2000
    gap = 0.25 * speed * t_c
    steps = int((gap / speed + 1.5 * max(t_c, duration or 0.0)) / dt)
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
    """A = A_orig, the material's gamma, friction on, head-on at DAMPED_SPEED_FACTOR x v_stick, fast
    enough that the pair bounces (at 1 m/s small_grain and ice stick). Measured: the engine's e;
    expected: the solve_ivp integration of Eq. 6 (damped_restitution_reference), within 1 %; also
    0 < e < 1 and the f_n channel (damping work) never gains energy."""
    m = run.material
    c = contact_params(m, friction=mode)
    speed = DAMPED_SPEED_FACTOR * sticking_velocity(m)
    e_ref, t_contact = damped_restitution_reference(m, speed)
    if not math.isfinite(t_contact):
        raise DustError(f"scene damped_restitution: the reference pair sticks at {speed:.3g} m/s")
    th, _ = _head_on(run, "damped_restitution", c, speed, duration=t_contact)
    v_rel = th["vx2"] - th["vx1"]
    e = -v_rel[-1] / v_rel[0]
    w_fn = th[BY_KEY["f_n"].engine]
    gain = float(np.max(np.diff(w_fn), initial=0.0))
    scale = max(abs(float(w_fn[-1])), 1e-300)
    monotone = gain <= 1e-9 * scale
    note = (f"v = {DAMPED_SPEED_FACTOR:g} v_stick = {speed:.4g} m/s; e engine {e:.6g}, solve_ivp {e_ref:.6g}; "
            f"f_n channel: total work {w_fn[-1]:.6g} J, largest single-sample gain {gain:.3g} J")
    ok = abs(e - e_ref) <= 1e-2 * e_ref and 0.0 < e < 1.0 and monotone and w_fn[-1] < 0
    return _result("damped_restitution", e, e_ref, 1e-2, passed=bool(ok), note=note)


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
    # the driven grain moves across the contact, not around it: the overlap has shrunk by the end
    note = (f"Eq. 9 at the overlap at the end of the slide, {delta * 1e9:.4g} nm; at delta_0 = {d0 * 1e9:.4g} nm "
            f"it is {m.sliding_force * 1e6:.4g} uN, the value `campaign materials` prints")
    return _result("sliding_yield", float(np.linalg.norm(ft[-1])), m.sliding_force_at(delta), 1e-2, note=note)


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


# Initial perturbation of the resting dimer: overlap factor, and the kinetic energy given to the
# sliding mode and to each of the rolling and twisting modes, in units of E_break.
DIMER_OVERLAP_FACTOR = 1.02
DIMER_SLIDING_ENERGY = 1e-4
DIMER_SPIN_ENERGY = 3e-7


def _perturbed_dimer(m: Material) -> list[dict]:
    """Two grains on the oblique axis a = (1, 2, 3)/sqrt(14) at 1.02 delta_0 and zero total momentum:
    * sliding: relative velocity u t1 (t1 normal to a) and the common spin w_s = -(m r u / 2I) (a x t1),
      so that v_t != 0 loads the sliding spring;
    * rolling: opposite spins +-w_r t2 (t2 = a x t1), omega_rel normal to a, no sliding;
    * twisting: opposite spins +-w_t a.
    u, w_r, w_t give the sliding mode DIMER_SLIDING_ENERGY and each spin mode DIMER_SPIN_ENERGY E_break.

    The common spin is what makes the state carry nothing of the motions no contact force resists
    (v_c = 0, omega_rel = 0: the pair orbiting with spin Omega (r - delta/2)/r, or spinning about a):
    with the lever arm r of Eq. 10 their momenta, e.g. m r u/2 + 2 I w_s, are exactly conserved, so
    the choice w_s = -m h u/(2I), zero angular momentum, would leave ~(delta/2r)^2 of the sliding
    energy orbiting forever. Here the undamped remainder is zero."""
    r, d0 = m.grain_radius, m.equilibrium_overlap
    mass = m.grain_mass
    inertia = 0.4 * mass * r * r
    axis = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    t1 = np.cross(axis, [0.0, 0.0, 1.0])
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(axis, t1)
    h = (2 * r - DIMER_OVERLAP_FACTOR * d0) / 2
    e_b = m.e_break
    # KE of the sliding state: 2 (1/2) m (u/2)^2 + 2 (1/2) I w_s^2 = (m u^2 / 4) (1 + m r^2 / I)
    u = math.sqrt(4 * DIMER_SLIDING_ENERGY * e_b / (mass * (1 + mass * r * r / inertia)))
    w_s = -mass * r * u / (2 * inertia)
    w_r = math.sqrt(DIMER_SPIN_ENERGY * e_b / inertia)  # KE 2 (1/2) I w_r^2
    w_t = math.sqrt(DIMER_SPIN_ENERGY * e_b / inertia)
    spin_common = w_s * t2
    spin_diff = w_r * t2 + w_t * axis
    return [_grain(-h * axis, -0.5 * u * t1, spin_common + spin_diff),
            _grain(h * axis, 0.5 * u * t1, spin_common - spin_diff)]


def resting_dimer(run: _Runner, mode: str) -> SceneResult:
    """A bound pair starts perturbed (_perturbed_dimer: 1.02 delta_0, sliding, rolling and twisting
    springs loaded; damping A_orig, every friction on) and is left alone for 1e5 steps of the campaign
    timestep. Measured: the kinetic energy (translation + rotation) at the end, in units of E_break.

    After the first 10 % of the window the pair's mechanical energy E_kin + E_rot + e_pot + e_spring
    must never grow by more than roundoff (1e-13 E_break, some 500 ulp of |e_pot| ~ E_break), in both
    modes: every force but the conservative part of Eq. 6 and the springs only dissipates. Static mode
    must also end below 1e-6 E_break; in kinetic mode the final value is reported only. The kinetic
    energy alone is not monotone in static mode: the rolling and twisting springs ring (silica: periods
    0.30 and 0.33 us, Q ~ 100 with spring_damping = A, so they keep 34 % and 41 % of their energy over
    the 5 us window, which is why their initial energy is only DIMER_SPIN_ENERGY) and trade kinetic for
    spring energy twice a period."""
    m = run.material
    c = contact_params(m, friction=mode)
    dt = campaign_timestep(m)
    window, every = 100_000, 250
    th = run.run("resting_dimer", c, _perturbed_dimer(m), dt, window, thermo_every=every)
    e_b = m.e_break
    ke = (th["e_kin"] + th["e_rot"]) / e_b
    e_mech = (th["e_kin"] + th["e_rot"] + th["e_pot"] + th["e_spring"]) / e_b
    late = th["step"] >= th["step"][0] + window // 10
    growth = float(np.max(np.diff(e_mech[late]), initial=0.0))
    ke_growth = float(np.max(np.diff(ke[late]), initial=0.0))
    never_grows = growth <= 1e-13
    final = float(ke[-1])
    note = (f"kinetic energy at the start {ke[0]:.3g}, at the end {final:.3g} E_break; after the first 10 %: "
            f"largest rise of E_kin+E_rot+e_pot+e_spring {growth:.3g} E_break (roundoff bound 1e-13), "
            f"of E_kin+E_rot alone {ke_growth:.3g} E_break")
    if mode == "static":
        passed = never_grows and final <= 1e-6
    else:
        passed = never_grows
        note += " (friction kinetic: the 1e-6 bound applies to static mode; final value reported only)"
    return _result("resting_dimer", final, 0.0, 1e-6, passed=passed, note=note, absolute=True)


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
    if mode not in FRICTION_MODES:
        raise DustError(f"--mode must be one of {list(FRICTION_MODES)}, got {mode!r}")
    with tempfile.TemporaryDirectory(prefix="contact-check-") as tmp:
        base = Path(workdir) if workdir is not None else Path(tmp)
        runner = _Runner(material, base, niceness)
        results: list[SceneResult] = []
        for func in _SCENE_FUNCS:
            out = func(runner, mode)
            results.extend(out if isinstance(out, list) else [out])
    order = {name: k for k, name in enumerate(SCENES)}
    return sorted(results, key=lambda res: order[res.name])
