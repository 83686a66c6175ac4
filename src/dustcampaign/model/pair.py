"""The collision of two aggregates of unequal size, a target of N_t grains and a projectile of N_p, at
relative speed v: its energy in the centre-of-mass frame, the separation energy of the pair, the passage
time and the scaling variable. For N_t = N_p = N each reduces to the paper's equation (Eqs. 13, 15, 19,
and the variable of Figs. 7-8), exactly in floating point, so that equal sizes stay on the paper's axes.

Numbers only (SI units): no file, no engine. Every grain has the material's radius r and density rho,
so an aggregate's mass is N m_g, m_g = (4 pi / 3) r^3 rho, and its radius R = r (N / phi)^(1/3) (§2.3).
"""

from __future__ import annotations

from typing import Literal

from .materials import Material

# which N enters N^alpha (scaling_grains): the scene's grains, as the paper's 2N, or twice the smaller
# aggregate's (the collision zone's cross section; the alternative the collapse is compared with)
ScalingSize = Literal["total", "smaller"]
SCALING_SIZES: tuple[ScalingSize, ...] = ("total", "smaller")


def reduced_grains(n_target: int, n_projectile: int) -> float:
    """N_mu = 2 N_t N_p / (N_t + N_p): the N of two equal aggregates whose reduced mass is that of the pair,
    mu = m_g N_t N_p / (N_t + N_p) = m_g N_mu / 2. N_mu = N for N_t = N_p = N (exactly: 2N^2 / 2N), and
    tends to 2 N_p for a projectile much smaller than the target."""
    return 2.0 * n_target * n_projectile / (n_target + n_projectile)


def collision_energy(material: Material, n_target: int, n_projectile: int, velocity: float) -> float:
    """E = (1/2) mu v^2 [J], the kinetic energy in the centre-of-mass frame (the energy that can be
    dissipated or spent on breaking contacts; the motion of the centre of mass carries the rest).

    Derivation: two bodies of masses m_t, m_p at relative speed v have, in the frame where their total
    momentum vanishes, speeds v m_p / (m_t + m_p) and v m_t / (m_t + m_p) (the scene's, assembly.scene),
    so E = (1/2) m_t (v m_p / M)^2 + (1/2) m_p (v m_t / M)^2 = (1/2) m_t m_p / M v^2 = (1/2) mu v^2 with
    M = m_t + m_p and mu the reduced mass. With m = N m_g: E = (1/2) m_g N_mu / 2 v^2 = N_mu (pi / 3) r^3
    rho v^2, the paper's Eq. 13 with N replaced by N_mu (reduced_grains); for N_t = N_p = N it is Eq. 13,
    E = N (pi / 3) r^3 rho v^2."""
    return material.collision_energy(reduced_grains(n_target, n_projectile), velocity)


def pair_separation_energy(material: Material, n_target: int, n_projectile: int) -> float:
    """E_sep of the pair = (N_c,t + N_c,p) E_break [J]: the energy that breaks every contact of both
    aggregates (Eq. 15 summed over the two), with N_c = N for each (§2.3: 1251, 2506, 3754 contacts for
    1250, 2500, 3750 grains) and E_break as the paper quotes it (Material.separation_energy). For equal
    sizes it is 2 N E_break, twice the paper's E_sep, which is that of one aggregate."""
    return material.separation_energy(n_target + n_projectile)


def mean_separation_energy(material: Material, n_target: int, n_projectile: int) -> float:
    """E_sep in E/E_sep [J]: half the pair's (pair_separation_energy), the E_sep of an aggregate of the
    pair's mean size (N_t + N_p) / 2. For equal sizes this is the paper's E_sep = N E_break (Eq. 15; its
    E/E_sep sets the energy of both aggregates against the contacts of one), exactly: 2N E_break / 2.

    E/E_sep is then 2 Q_R m_g / E_break, with Q_R = (1/2) mu v^2 / (m_t + m_p) the reduced-mass specific
    impact energy of Leinhardt & Stewart (2012, ApJ 745, 79), the variable under which the
    catastrophic-disruption thresholds of bodies of any mass ratio fall together: the collision energy
    per grain of the pair set against the energy that holds one grain."""
    return 0.5 * pair_separation_energy(material, n_target, n_projectile)


def passage_time(material: Material, n_target: int, n_projectile: int, velocity: float,
                 filling_factor: float = 0.28) -> float:
    """t_pass = R_s / v [s], R_s the radius of the smaller aggregate. Eq. 19 (t_pass = R / v) for equal
    sizes. Why the smaller: an aggregate driven into a porous one of the same filling factor is stopped
    within a depth of the order of its own size (energy-proportional stopping, Poncelet's law, which the
    paper cites for its 2-3 t_pass, §3.4), so the collision is over on the small body's time R_s / v; a
    target larger than the projectile only ever meets the projectile's cross section."""
    return material.aggregate_radius(min(n_target, n_projectile), filling_factor) / velocity


def scaling_grains(n_target: int, n_projectile: int, size: ScalingSize = "total") -> int:
    """The N in N^alpha of the scaling variable (scaling_variable).

    "total" (the variable tested): N_t + N_p, the grains of the whole scene, which for equal sizes is the
    paper's 2N (Figs. 7-8: E / [E_sep (2N_c)^alpha]). The paper reads alpha = 2/3 as the impact energy
    being deposited in a collision zone of area ~ N^(2/3) and spreading from there into the merged
    cluster of volume ~ N, losing part of itself on the way (§3.2): the contacts the energy must reach
    and the distance it must travel to them are those of the merged body, N_t + N_p, whatever the share
    each aggregate brought. With E/E_sep ~ Q_R (mean_separation_energy), s = E / (E_sep (N_t + N_p)^alpha)
    is Q_R over a threshold growing as (N_t + N_p)^alpha, as the strength-regime Q*_RD of Leinhardt &
    Stewart grows with the total mass.

    "smaller": 2 min(N_t, N_p), also the paper's 2N for equal sizes: the collision zone's cross section
    (~ R_s^2, the smaller body's) and the passage time (passage_time) are the small aggregate's, so if
    alpha = 2/3 stands for t_pass^-2 (the paper's second reading, s ~ (v / R)^2), this is its N. The
    collapse fit (report.mass_ratio) compares the two on the same runs."""
    if size == "total":
        return n_target + n_projectile
    if size == "smaller":
        return 2 * min(n_target, n_projectile)
    raise ValueError(f"scaling size {size!r} is not one of {SCALING_SIZES}")


def scaling_variable(e_over_esep: float, n_scaling: float, alpha: float, damping_ratio: float = 1.0,
                     beta: float = 0.0) -> float:
    """s = (E / E_sep) / (N^alpha (A / A_orig)^beta), with E / E_sep from collision_energy and
    mean_separation_energy and N from scaling_grains: for equal sizes the paper's E / [E_sep (2N)^alpha
    (A/A_orig)^beta] (Figs. 7, 8; report.scaling.scaling_variable)."""
    return e_over_esep / n_scaling**alpha / damping_ratio**beta


def mass_ratio(n_target: int, n_projectile: int) -> float:
    """m_p / m_t = N_p / N_t (equal grains)."""
    return n_projectile / n_target
