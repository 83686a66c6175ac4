"""Typed parameters for the dust contact model, as liggghts_templates/contact_model.j2 expects them.

Turns a Material plus the run's contact choices into a dict of numbers, booleans and enum
words, named as the engine's keywords; it renders no deck and runs no engine.
"""

from __future__ import annotations

from .. import channels
from .materials import Material

FRICTION_MODES = ("static", "kinetic")
# the law of the rolling and twisting torques: as_sliding (that of `friction`), or one of its own; cdt is
# LIGGGHTS' rolling_model_cdt with torsionTorque on (native/README.md)
TORQUE_FRICTION_MODES = ("as_sliding", "static", "kinetic", "cdt")
# what a slipping static spring keeps (native/README.md); history: LIGGGHTS' tangential_model_history
SPRING_RESETS = ("total", "elastic", "history")
SLIDING_STIFFNESSES = ("mindlin", "critical")  # the static sliding spring: Mindlin's, or Wada et al.'s xi_crit
TWISTING_STIFFNESSES = ("lubkin", "critical")  # the static twisting spring: Lubkin's, or 1/(16 pi) rad
# the allowed words of each choice keyword, in the engine's order (tests/test_submodels.py)
KEYWORD_CHOICES = {"friction": FRICTION_MODES, "rolling_twisting_friction": TORQUE_FRICTION_MODES,
                   "spring_reset": SPRING_RESETS, "sliding_stiffness": SLIDING_STIFFNESSES,
                   "twisting_stiffness": TWISTING_STIFFNESSES}
# the keywords cm.pair() writes only when they differ from these (the engine's defaults), so that the
# decks of runs that leave them alone stay as they were before the keywords existed
OPTIONAL_DEFAULTS = {"rolling_twisting_friction": "as_sliding", "sliding_stiffness": "mindlin",
                     "sliding_stiffness_factor": 1.0, "twisting_stiffness": "lubkin", "twisting_stiffness_factor": 1.0}
# The engine's names (channels.py) of the work channels (paper Eqs. 20-21, Table 1 order; negative = dissipated).
WORK_CHANNELS = tuple(c.engine for c in channels.WORK_CHANNELS)
# Thermo variables cm.energy_thermo() prints, in order (engine/decks.py hands them to the templates).
THERMO_VARIABLES = ("e_kin", "e_rot", channels.POTENTIAL.engine, *WORK_CHANNELS, channels.SPRING.engine, "e_total")


def contact_params(
    material: Material,
    damping_a: float | None = None,
    friction: str = "static",
    *,
    sliding: bool = True,
    rolling: bool = True,
    twisting: bool = True,
    surface_energy: float | None = None,
    spring_damping: float | None = None,
    kinetic_reg: float = 2.0,
    spring_reset: str = "elastic",
    tangential_youngs_factor: float = 1.0,
    rolling_twisting_friction: str = "as_sliding",
    sliding_stiffness: str = "mindlin",
    sliding_stiffness_factor: float = 1.0,
    twisting_stiffness: str = "lubkin",
    twisting_stiffness_factor: float = 1.0,
    energy: bool = True,
) -> dict:
    """The `contact` mapping for cm.pair(), one entry per keyword of the engine's table (`liggghts-dust
    --dust-keywords`, tests/test_submodels.py); damping_a defaults to the material's A_orig.

    `surface_energy` overrides the material's gamma (the elastic validation scenes use 0). The values are
    not checked here: a sweep's are checked by its schema (workflow/sweep.py) against the engine's ranges
    (tests/test_submodels.py), and the engine checks every deck it reads.
    """
    damping = material.damping_a_orig if damping_a is None else float(damping_a)
    gamma = material.surface_energy if surface_energy is None else float(surface_energy)
    return {
        "youngs_modulus": float(material.youngs_modulus),
        "youngs_modulus_factor": float(material.youngs_modulus_factor),
        "poisson_ratio": float(material.poisson_ratio),
        "surface_energy": gamma,
        "rolling_yield_length": float(material.rolling_yield_length),
        "damping_a": damping,
        "friction": friction,
        "sliding": bool(sliding),
        "rolling": bool(rolling),
        "twisting": bool(twisting),
        "spring_damping": None if spring_damping is None else float(spring_damping),
        "kinetic_reg": float(kinetic_reg),
        "spring_reset": spring_reset,
        "tangential_youngs_factor": float(tangential_youngs_factor),
        "rolling_twisting_friction": rolling_twisting_friction,
        "sliding_stiffness": sliding_stiffness,
        "sliding_stiffness_factor": float(sliding_stiffness_factor),
        "twisting_stiffness": twisting_stiffness,
        "twisting_stiffness_factor": float(twisting_stiffness_factor),
        "energy": bool(energy),
    }
