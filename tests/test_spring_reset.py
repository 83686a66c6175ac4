"""What a slipping static spring keeps decides whether the friction force has a timestep limit.

native/probes/slip_direction.cpp steps one contact in steady slip (dust::vector_resistance, the code the
pair style runs) whose contact velocity turns at a constant rate Omega, and prints how far the friction
force lags behind -v_t. The continuous spring-dashpot with a Coulomb cap (F = -k s - c v, |F| <= F_y)
has a steady lag phi with

    Omega F_y = k v sin(phi) + c Omega v cos(phi),

independent of dt. `spring_reset elastic` keeps only the elastic part of the capped force in the spring
and reproduces it at every dt. `spring_reset total` keeps the damping part too, so each step re-adds the
damping displacement A v (not A v dt) and re-normalises: the force turns towards -v at a rate
(1 + A/dt) v / s_y, and the lag sin(phi) = Omega s_y dt / ((dt + A) v) vanishes as dt -> 0 -- the reason
N_s moved with the timestep in collisions (benchmarks/timestep_convergence.py).
"""

import math
import shutil
import subprocess
from pathlib import Path

import pytest
from scipy.optimize import brentq

PROBE = Path(__file__).resolve().parents[1] / "native" / "probes" / "slip_direction.cpp"
# silica at the equilibrium overlap (native/README.md): k_s, F_y of Eq. 9, A_orig
STIFFNESS, YIELD, SPRING_A = 680.0, 6.6e-6, 0.5e-9
SPEED = 1.0  # [m/s]
S_YIELD = YIELD / STIFFNESS
OMEGA = 0.3 * SPEED / S_YIELD  # the continuous lag is then ~0.29 rad
TIME = 300e-9  # 30 relaxation times s_y / v


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    compiler = shutil.which("g++") or shutil.which("c++")
    assert compiler, "a C++ compiler is needed (make setup installs g++)"
    exe = tmp_path_factory.mktemp("probe") / "slip_direction"
    subprocess.run([compiler, "-O2", "-std=c++11", "-o", str(exe), str(PROBE)], check=True)
    return exe


def lag(probe, reset: str, dt: float) -> tuple[float, float]:
    args = [reset, dt, TIME, SPEED, OMEGA, STIFFNESS, YIELD, SPRING_A]
    out = subprocess.run([str(probe), *map(str, args)], check=True, capture_output=True, text=True).stdout.split()
    return float(out[0]), float(out[1])


def continuous_lag() -> float:
    damping = STIFFNESS * SPRING_A
    return brentq(lambda phi: STIFFNESS * SPEED * math.sin(phi) + damping * OMEGA * SPEED * math.cos(phi)
                  - OMEGA * YIELD, 0.0, math.pi / 2)


@pytest.mark.parametrize("dt", [50e-12, 25e-12, 12.5e-12])
def test_elastic_reset_gives_the_continuous_lag_at_every_timestep(probe, dt):
    phi, capped = lag(probe, "elastic", dt)
    assert capped > 0.9  # the contact slips throughout
    assert phi == pytest.approx(continuous_lag(), rel=1e-3)


@pytest.mark.parametrize("dt", [50e-12, 25e-12, 12.5e-12])
def test_total_reset_lag_vanishes_with_the_timestep(probe, dt):
    phi, capped = lag(probe, "total", dt)
    assert capped > 0.9
    expected = math.asin(OMEGA * S_YIELD * dt / ((dt + SPRING_A) * SPEED))
    assert phi == pytest.approx(expected, rel=0.02)
    assert phi < 0.1 * continuous_lag()  # far from the continuous law at the paper's 50 ps already
