"""Relax a built aggregate in the liggghts-dust engine (damped, to the equilibrium overlap).

It renders liggghts_templates/relax.lmp.j2 and runs the engine through `engine.py`; it must not
change which grains touch which (a relaxation that breaks or adds contacts is an error).
"""

from __future__ import annotations

from .errors import DustError


def relax_spec(**options) -> dict:
    """The relaxation protocol that determines a relaxed aggregate (hashed for the cache)."""
    return {"protocol": "todo", **options}


def relax_aggregate(agg, **options):
    """Relax `agg` in the engine. Not available yet: the contact model (engine.py) is not in the tree."""
    raise DustError(
        "aggregate relaxation needs the liggghts-dust engine (src/dustcampaign/engine.py, "
        "native/liggghts-dust), which is not built yet; pass --no-relax (or relax=False)"
    )
