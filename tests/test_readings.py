"""The readings of the tangential laws beside the paper's, each on one contact of the engine against
its rule evaluated here (native/README.md, "The contact law"):

- `rolling_twisting_friction cdt` (LIGGGHTS-PUBLIC 3.8 rolling_model_cdt.h with torsionTorque on):
  the rolling and twisting yield torques act along w_roll/|w| and w_twist/|w| of the whole relative
  angular velocity w = w_i - w_j, 0 at w = 0; paired with the static and the kinetic sliding law,
  which it leaves as they are.
- `spring_reset history` (tangential_model_history.h): the yield test on the elastic spring force
  alone, the dashpot only while sticking; the whole force history of a loading into slip against the
  step-by-step recursion of that rule (and apart from the elastic reset's).
- the static springs' stiffness: `sliding_stiffness`/`twisting_stiffness critical` (k = F_yield /
  xi_crit, xi_crit = (2 - nu) a / (16 pi) and 1/(16 pi) rad) and the stiffness factors, from the
  force of a sticking spring, k (n v dt + A v).

The two grains are held fixed (no integration) with prescribed velocities and spins, so the contact
sees the same motion every step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dustcampaign.engine.contact_check import _grain, _Runner
from dustcampaign.model.contact_model import contact_params
from dustcampaign.model.materials import SILICA

pytestmark = pytest.mark.engine

M = SILICA.with_factor(0.5)
R = M.grain_radius
DT = 50e-12


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    runner = _Runner(M, tmp_path_factory.mktemp("readings"), 19)
    count = iter(range(1000))

    def go(contact: dict, vel1=(0.0, 0.0, 0.0), omega1=(0.0, 0.0, 0.0), omega2=(0.0, 0.0, 0.0), steps: int = 10):
        grains = [_grain((0.0, 0.0, 0.0), vel1, omega1, motion="fixed"),
                  _grain((2 * R - M.equilibrium_overlap, 0.0, 0.0), (0.0, 0.0, 0.0), omega2, motion="fixed")]
        return runner.run(f"scene{next(count)}", contact, grains, DT, steps)

    return go


def contact_radius(th: dict) -> float:
    delta = 2 * R - (th["x2"][0] - th["x1"][0])
    return math.sqrt(delta * R / 2)


def vector(th: dict, prefix: str, k: int) -> np.ndarray:
    return np.stack([th[f"{prefix}{c}{k}"] for c in "xyz"], axis=1)


def sliding_yield(a: float) -> float:
    return M.effective_youngs_modulus / (4 * (1 + M.poisson_ratio)) * math.pi * a**2  # Eq. 9


def twisting_yield(a: float) -> float:
    return 2 / 3 * M.effective_youngs_modulus / (1 + M.poisson_ratio) * a**3 / math.pi  # Eq. 12


# ---------------------------------------------------------------------------------------------------
# rolling and twisting as one torque along w (cdt)
# ---------------------------------------------------------------------------------------------------
W1, W2 = (2.0e6, 3.0e6, 0.0), (0.5e6, 0.0, 1.0e6)  # w = w_1 - w_2 = (1.5, 3, -1) 1e6 rad/s, n along x


def cdt_torque(a: float) -> np.ndarray:
    """On grain 1: -tau_roll w_roll/|w| - tau_twist (w.n)/|w| n (the sign of n drops out)."""
    w = np.subtract(W1, W2)
    w_twist = np.array([w[0], 0.0, 0.0])
    return -(M.rolling_torque * (w - w_twist) + twisting_yield(a) * w_twist) / np.linalg.norm(w)


def test_cdt_torques_act_along_the_whole_relative_spin(run):
    th = run(contact_params(M, sliding=False, rolling_twisting_friction="cdt"), omega1=W1, omega2=W2)
    expected = cdt_torque(contact_radius(th))
    t1, t2 = vector(th, "t", 1), vector(th, "t", 2)
    assert np.abs(t1 - expected).max() <= 1e-9 * np.abs(expected).max()
    assert np.abs(t2 + expected).max() <= 1e-9 * np.abs(expected).max()
    # each below its yield value: the parts of w share one unit vector
    assert np.linalg.norm(expected[1:]) < 0.95 * M.rolling_torque
    # the kinetic law (here far above its regularisation) gives each part its own unit vector instead
    kinetic = run(contact_params(M, friction="kinetic", sliding=False), omega1=W1, omega2=W2)
    assert np.linalg.norm(vector(kinetic, "t", 1)[-1, 1:]) == pytest.approx(M.rolling_torque, rel=1e-9)


def test_cdt_torque_is_zero_without_relative_spin(run):
    th = run(contact_params(M, sliding=False, rolling_twisting_friction="cdt"), omega1=W1, omega2=W1)
    assert np.all(vector(th, "t", 1) == 0.0) and np.all(np.isfinite(vector(th, "t", 1)))


@pytest.mark.parametrize("friction", ["static", "kinetic"])
def test_cdt_torques_pair_with_either_sliding_law(run, friction):
    """The sliding force is that law's own; the torques are its sliding torque plus the cdt torques."""
    vel = (0.0, 0.3, 0.2)
    paired = run(contact_params(M, friction=friction, rolling_twisting_friction="cdt"), vel, W1, W2)
    alone = run(contact_params(M, friction=friction, rolling=False, twisting=False), vel, W1, W2)
    assert np.array_equal(vector(paired, "f", 1), vector(alone, "f", 1))
    assert np.abs(vector(alone, "f", 1)[-1, 1:]).max() > 0.1 * sliding_yield(contact_radius(alone))
    expected = cdt_torque(contact_radius(paired))
    extra = vector(paired, "t", 1) - vector(alone, "t", 1)
    assert np.abs(extra - expected).max() <= 1e-8 * np.abs(expected).max()


# ---------------------------------------------------------------------------------------------------
# LIGGGHTS' tangential-history reset
# ---------------------------------------------------------------------------------------------------
def static_sliding(reset: str, a: float, speed: float, steps: int) -> np.ndarray:
    """|F| of a static sliding spring loaded at a constant `speed` [m/s], steps 0..steps (step 0:
    setup, no update), by the rule of each reset (native/dust_contact.h), one step at a time."""
    k = 8 * a * M.shear_modulus / (2 * (2 - M.poisson_ratio))  # Mindlin
    c = k * M.damping_a_orig
    yield_ = sliding_yield(a)
    s, out = 0.0, []
    for n in range(steps + 1):
        if n:
            s += speed * DT
        free = -k * s - c * speed
        tested = free if reset != "history" else -k * s
        if abs(tested) > yield_:
            force = math.copysign(yield_, tested)
            if n:
                s = -(force + c * speed) / k if reset == "elastic" else -force / k
        else:
            force = free
        out.append(abs(force))
    return np.array(out)


def test_history_reset_tests_the_elastic_force_and_drops_the_dashpot_while_slipping(run):
    speed, steps = 1.0, 300  # slips after about 190 steps (Mindlin's 9.7 nm / 0.05 nm per step)
    th = run(contact_params(M, rolling=False, twisting=False, spring_reset="history"), (0.0, speed, 0.0),
             steps=steps)
    a = contact_radius(th)
    force = np.abs(th["fy1"])
    expected = static_sliding("history", a, speed, steps)
    assert np.abs(force - expected).max() <= 1e-9 * expected.max()
    # the rule's marks: above the yield value while sticking (the dashpot on top of a spring just below
    # it), exactly at it while slipping; the elastic reset never exceeds it
    yield_ = sliding_yield(a)
    assert force.max() > yield_ + 0.5 * force[0]  # force[0]: the dashpot's c v alone (step 0: no spring yet)
    assert force[-50:] == pytest.approx(yield_, rel=1e-12)
    elastic = static_sliding("elastic", a, speed, steps)
    assert elastic.max() <= yield_ * (1 + 1e-12)
    assert np.abs(force - elastic).max() > 0.5 * force[0]


# ---------------------------------------------------------------------------------------------------
# the static springs' stiffness
# ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("kind", "factor"), [("mindlin", 1.0), ("mindlin", 5.0), ("critical", 1.0), ("critical", 0.5)])
def test_sliding_spring_stiffness(run, kind, factor):
    speed = 0.01
    th = run(contact_params(M, rolling=False, twisting=False, sliding_stiffness=kind,
                            sliding_stiffness_factor=factor), (0.0, speed, 0.0))
    a = contact_radius(th)
    k = (8 * a * M.shear_modulus / (2 * (2 - M.poisson_ratio)) if kind == "mindlin"
         else sliding_yield(a) / ((2 - M.poisson_ratio) * a / (16 * math.pi))) * factor
    n = th["step"]
    expected = k * speed * (n * DT + M.damping_a_orig)
    assert expected.max() < sliding_yield(a)  # sticking throughout
    assert np.abs(np.abs(th["fy1"]) - expected).max() <= 1e-9 * expected.max()
    if kind == "critical":  # 2 pi^2 Mindlin's
        assert k / factor == pytest.approx(2 * math.pi**2 * 8 * a * M.shear_modulus / (2 * (2 - M.poisson_ratio)))


@pytest.mark.parametrize(("kind", "factor"), [("lubkin", 1.0), ("lubkin", 3.0), ("critical", 1.0)])
def test_twisting_spring_stiffness(run, kind, factor):
    spin = 1e5
    th = run(contact_params(M, sliding=False, rolling=False, twisting_stiffness=kind,
                            twisting_stiffness_factor=factor), omega1=(spin, 0.0, 0.0))
    a = contact_radius(th)
    kappa = (8 / 3 * M.shear_modulus * a**3 if kind == "lubkin" else twisting_yield(a) * 16 * math.pi) * factor
    expected = kappa * spin * (th["step"] * DT + M.damping_a_orig)
    assert expected.max() < twisting_yield(a)
    assert np.abs(np.abs(th["tx1"]) - expected).max() <= 1e-9 * expected.max()
    if kind == "critical":  # 8 Lubkin's
        assert kappa == pytest.approx(8 * 8 / 3 * M.shear_modulus * a**3)
