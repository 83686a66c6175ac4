"""What a collision did to the target: the mass of its remnant, the projectile mass transferred to it, the
target mass it lost, and the outcome class of Güttler et al. (2010, A&A 513, A56), the classes dust growth
models use (sticking, bouncing, mass transfer, erosion, fragmentation). Arrays in, numbers out, from one
frame's fragment labels and each grain's home aggregate (0: the target, 1: the projectile; run.h5's
atoms/home); it must not read files or loop over frames.

The class rule, in one place (`outcome_class`), on masses only. With M_t, M_p the target's and the
projectile's masses, L the largest fragment holding target grains (the target's remnant: mass M_L, of which
M_L,t target and M_L,p projectile mass), the target's net gain G = M_L - M_t, and P the largest fragment
other than L (the projectile's piece, if it leaves):

1. fragmentation  M_L < FRAGMENTED_SHARE M_t: the target is broken; its largest remnant keeps less than
                  half of it (Güttler's F1, both aggregates destroyed; "catastrophic disruption").
2. sticking       M_L,p >= (1 - TOLERANCE) M_p and M_t - M_L,t <= TOLERANCE M_p: the projectile is on the
                  target whole and the target lost (almost) nothing (S1-S4: hit-and-stick, surface
                  effects, penetration).
3. bouncing       P holds at least INTACT_SHARE M_p of projectile mass and |G| <= TOLERANCE M_p: the
                  projectile leaves in one piece and the target neither gains nor loses (B1; with a little
                  mass transfer, B2).
4. mass transfer  otherwise, G > 0: the target gains, the rest of the projectile leaves as fragments
                  (F2, fragmentation with mass transfer).
5. erosion        otherwise (G <= 0): the target loses more than it gains (F3, cratering).

TOLERANCE, in units of the projectile's mass, takes a few grains exchanged or chipped off as noise (for a
projectile of 20 grains, 2 grains). For equal sizes it says what the paper's words say: fusion is sticking,
two aggregates that both survive are bouncing, and a collision that leaves the target's largest remnant
with less than half of it is fragmentation.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["CLASSES", "TargetFate", "target_fate", "outcome_class"]

CLASSES = ("sticking", "bouncing", "mass transfer", "erosion", "fragmentation")
FRAGMENTED_SHARE = 0.5  # of the target's mass: a remnant below it means the target is broken
TOLERANCE = 0.1  # of the projectile's mass: what counts as nothing exchanged or lost
INTACT_SHARE = 0.5  # of the projectile's mass: the piece that leaves holds at least this for a bounce
TARGET, PROJECTILE = 0, 1  # home aggregates (assembly.scene: the target is aggregate 0)


@dataclass(frozen=True)
class TargetFate:
    """The masses [kg, or grains with unit weights] of one frame that the class rule reads."""

    target_mass: float  # M_t, every grain of home 0
    projectile_mass: float  # M_p, every grain of home 1
    remnant_mass: float  # M_L, the largest fragment that holds target grains
    remnant_target_mass: float  # M_L,t, its target grains
    transferred_mass: float  # M_L,p, its projectile grains: the projectile mass transferred to the target
    projectile_piece_mass: float  # projectile mass of P, the largest fragment other than L (0 if none)

    @property
    def target_mass_lost(self) -> float:
        """M_t - M_L,t: the target's grains that are not in its remnant."""
        return self.target_mass - self.remnant_target_mass

    @property
    def target_mass_change(self) -> float:
        """G = M_L - M_t: the remnant's mass gain (negative: a loss)."""
        return self.remnant_mass - self.target_mass

    def as_dict(self) -> dict:
        return {**asdict(self), "target_mass_lost": self.target_mass_lost,
                "target_mass_change": self.target_mass_change}


def target_fate(labels: ArrayLike, home: ArrayLike, masses: ArrayLike | None = None) -> TargetFate:
    """The target's fate from fragment labels (analysis.fragments.fragment_labels), each grain's home
    aggregate (0 target, 1 projectile) and its mass (default 1: grain counts), all in the same order.
    Of fragments of equal mass the one of the smallest label is L (labels are largest first)."""
    lab = np.asarray(labels, dtype=np.int64)
    own = np.asarray(home)
    m = np.ones(len(lab)) if masses is None else np.asarray(masses, dtype=np.float64)
    if not (len(lab) == len(own) == len(m)):
        raise ValueError(f"labels, home and masses differ in length ({len(lab)}, {len(own)}, {len(m)})")
    if not np.isin(own, (TARGET, PROJECTILE)).all():
        raise ValueError("home must be 0 (target) or 1 (projectile) for every grain")
    n_labels = int(lab.max(initial=-1)) + 1
    target_part = np.bincount(lab, weights=m * (own == TARGET), minlength=n_labels)
    projectile_part = np.bincount(lab, weights=m * (own == PROJECTILE), minlength=n_labels)
    total = target_part + projectile_part
    holds_target = np.flatnonzero(target_part > 0)
    if len(holds_target) == 0:
        raise ValueError("no grain of the target (home 0)")
    remnant = int(holds_target[np.argmax(total[holds_target])])
    others = np.delete(np.arange(n_labels), remnant)
    piece = int(others[np.argmax(total[others])]) if len(others) else None
    return TargetFate(target_mass=float(target_part.sum()), projectile_mass=float(projectile_part.sum()),
                      remnant_mass=float(total[remnant]), remnant_target_mass=float(target_part[remnant]),
                      transferred_mass=float(projectile_part[remnant]),
                      projectile_piece_mass=0.0 if piece is None else float(projectile_part[piece]))


def outcome_class(fate: TargetFate) -> str:
    """The outcome class of the module docstring's rule: one of CLASSES."""
    m_t, m_p = fate.target_mass, fate.projectile_mass
    if fate.remnant_mass < FRAGMENTED_SHARE * m_t:
        return "fragmentation"
    if fate.transferred_mass >= (1.0 - TOLERANCE) * m_p and fate.target_mass_lost <= TOLERANCE * m_p:
        return "sticking"
    if fate.projectile_piece_mass >= INTACT_SHARE * m_p and abs(fate.target_mass_change) <= TOLERANCE * m_p:
        return "bouncing"
    if fate.target_mass_change > 0.0:
        return "mass transfer"
    return "erosion"
