"""Where the built engine lives, and building it there (`campaign engine build`, `make native`).

The engine directory holds `liggghts-dust` and `libdustgraph.so`. It is the first of:

1. $DUSTCAMPAIGN_ENGINE, when set;
2. the checkout's native/, when dustcampaign runs from a source checkout (beside the sources, as
   `make -C native` has always built them);
3. the user cache, $XDG_CACHE_HOME/dustcampaign/engine-<digest of the sources> (XDG_CACHE_HOME
   defaults to ~/.cache), for an installed package: each set of sources gets its own directory, so
   an upgraded package never picks up an engine built from older sources.

The engine is looked for, and built, in that one directory only: an engine elsewhere is never used
without being asked for. Builds run the Makefile of the shipped sources (`make -C SOURCES OUT=DIR`).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from ..errors import DustError
from ..paths import IN_CHECKOUT, NATIVE_SOURCE_DIR
from .code_digest import engine_source_digest

ENGINE_ENV = "DUSTCAMPAIGN_ENGINE"
ENGINE_NAME = "liggghts-dust"
GRAPH_LIBRARY = "libdustgraph.so"


def user_cache_dir() -> Path:
    cache = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(cache) / "dustcampaign" / f"engine-{engine_source_digest()}"


def engine_dir() -> Path:
    """The directory the engine is looked for and built in (see the module's docstring)."""
    override = os.environ.get(ENGINE_ENV)
    if override:
        path = Path(override).expanduser()
        if path.is_file():
            raise DustError(f"{ENGINE_ENV}={override} is a file; it must name the directory that holds "
                            f"{ENGINE_NAME} (`campaign engine build` builds into it)")
        return path.absolute()
    return NATIVE_SOURCE_DIR if IN_CHECKOUT else user_cache_dir()


def build_engine() -> Path:
    """Compile liggghts-dust and libdustgraph.so into `engine_dir()`; return that directory.

    make's output goes to this process's stdout and stderr. DustError naming the fix when a tool or
    LIGGGHTS's headers are missing, or when the build fails."""
    target = engine_dir()
    if not (NATIVE_SOURCE_DIR / "Makefile").is_file():
        raise DustError(f"the engine's sources are not in {NATIVE_SOURCE_DIR}: reinstall dustcampaign")
    for tool, package in (("make", "make"), (os.environ.get("CXX") or "mpicxx", "libopenmpi-dev g++")):
        if not shutil.which(tool):
            raise DustError(f"{tool} is not on PATH: install it (Debian: apt-get install {package})")
    headers = Path(os.environ.get("LIGGGHTS_INC", "/usr/include/liggghts"))
    if not (headers / "pair_gran.h").is_file():
        raise DustError(f"LIGGGHTS's headers are not in {headers}: install them (Debian: apt-get install "
                        "liggghts libliggghts-dev), or set LIGGGHTS_INC to their directory")
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DustError(f"cannot create the engine directory {target} ({exc.strerror}); "
                        f"set {ENGINE_ENV} to a directory you can write") from None
    proc = subprocess.run(["make", "-C", str(NATIVE_SOURCE_DIR), f"OUT={target}"])
    if proc.returncode != 0:
        raise DustError(f"building the engine in {target} failed (make exited with code {proc.returncode}; "
                        "its output is above)")
    return target
