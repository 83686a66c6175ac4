"""A worker's deadline: the Unix time by which its task must stop, passed in $DUSTCAMPAIGN_DEADLINE.

Slurm jobs set it (slurm.py, their walltime less a margin); runs read what is left (`time_left`) and
executors stop handing out tasks past it. Only the environment variable; nothing here schedules.
"""

from __future__ import annotations

import os
import time

DEADLINE_ENV = "DUSTCAMPAIGN_DEADLINE"


def time_left() -> float | None:
    """Seconds until this worker's deadline ($DUSTCAMPAIGN_DEADLINE), None without one."""
    deadline = os.environ.get(DEADLINE_ENV)
    return float(deadline) - time.time() if deadline else None
