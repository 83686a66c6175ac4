"""Pictures of one collision from its run.h5 alone (the paper's Fig. 2: the grains at 0, 2, 4, 10 and
50 us, coloured by their speed): one PNG panel per requested time, a row of all of them, and a movie.
It draws what run.h5 holds (and the fragment labels of fragments.py); it must not run the engine.

Frames are those run.h5 holds, one per dump interval: each requested time (seconds after the first
frame) gets the nearest frame, and the panel states that frame's own time.

Two renderers draw the same view, the collision axis x to the right and lengths in um. A head-on
collision is seen along +y (z up); an off-centre one along -z with y up, as the projectile is offset by
the impact parameter along +y (assembly.scene), so that the offset lies in the picture's plane and the
slab below passes through both aggregates' centres:

- ``ovito``: every grain as a shaded sphere, ray-traced headless by OVITO's Tachyon renderer (PyPI
  ``ovito``, the ``[snapshot]`` extra; on Debian it needs ``libvulkan1`` and ``mesa-vulkan-drivers``);
- ``matplotlib``: the grains of a slab of width w (default 6 r) through the collision axis, normal to
  the line of sight, as circles of their true radius, the farther ones drawn first.

Each panel says how many grains it does not show: those removed from the run as departed (absent from
the frame) and those outside the picture's window (see make_view).

``auto`` takes OVITO when it can be imported and the fallback otherwise (snapshot_render). The colours are
computed once, for both renderers alike (snapshot_scene): ``speed`` |v| [m/s] on one scale for every panel
(0 to the 99th percentile of the panels' speeds), ``home`` the aggregate a grain came from, ``fragment`` the
fragment it belongs to in that frame (0 = the largest; fragments.fragment_labels); the panel carries a colour
bar or a legend.
"""

from __future__ import annotations

import shutil
import subprocess
import time as _time
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.patches import Patch

from ..analysis.summary import grain_constants
from ..errors import DustError
from ..io.atomic import atomic_path
from ..io.runfile import RunFile
from .plots import new_figure, resolve_run_file, save_figure
from .snapshot_render import draw_shot, resolve_renderer
from .snapshot_scene import (
    COLOR_MODES,
    HEAD_ON,
    OFF_CENTRE,
    Key,
    Shot,
    View,
    hidden_grains,
    load_shot,
    make_key,
    make_view,
    select_frames,
    view_axis,
)

__all__ = ["MOVIE_FORMATS", "snapshot_run"]

MOVIE_FORMATS = (".gif", ".mp4")
_US = 1e6
_MAX_MOVIE_FRAMES = 200


def _legend(fig_or_ax, key: Key, **kw) -> None:
    if key.entries:
        fig_or_ax.legend(handles=[Patch(facecolor=c, edgecolor="0.15", label=label) for label, c in key.entries],
                         fontsize=8, frameon=False, **kw)


def _describe(rf: RunFile) -> str:
    """The run in words: material, N, v, A, the impact parameter and the orientation."""
    spec = rf.spec
    try:
        text = f"N = {spec['n_grains']}, v = {spec['velocity']:g} m/s, A = {spec['damping_ratio']:g} A_orig"
        seed = spec["orientation_seed"]
    except (KeyError, TypeError, ValueError):
        return rf.path.parent.name
    material = spec.get("material", {}).get("name") if isinstance(spec.get("material"), dict) else None
    b = spec.get("impact_parameter", 0.0)
    impact = (f"impact parameter b = {b:g} (R$_1$ + R$_2$), offset along +y" if isinstance(b, (int, float)) and b > 0
              else "head-on (b = 0)")
    return ", ".join(part for part in (material, text, impact, f"orientation {seed}") if part)


def _axis_labels(ax, view: View, hidden: str = "", vertical: bool = True) -> None:
    """x (and, if `vertical`, the vertical axis) named; below x, what the panel does not show."""
    ax.set_xlabel("x [µm] (collision axis)" + (f"\n{hidden}" if hidden else ""))
    if vertical:
        ax.set_ylabel("y [µm] (impact-parameter offset)" if view.vertical == OFF_CENTRE else "z [µm]")


# ---------------------------------------------------------------------------
# panels, the row of panels, the movie
# ---------------------------------------------------------------------------
def _panel_figure(shot: Shot, key: Key, view: View, renderer: str, title: str, size_px: int = 800,
                  quality: bool = True):
    """One panel with its axes in um, the time, the colour bar (or legend) and the run in the title."""
    aspect = view.half_z / view.half_x
    fig = new_figure(min(max(3.6 / aspect + 1.8, 5.0), 8.5), 5.0 + 0.3 * bool(key.entries))
    ax = fig.subplots()
    draw_shot(ax, shot, key, view, renderer, size_px, quality)
    _axis_labels(ax, view, hidden_grains(shot, view))
    fig.suptitle(_wrapped(title, 70), fontsize=8)
    key.colorbar(fig, ax)
    _legend(fig, key, loc="outside lower center", ncol=min(len(key.entries), 3) or 1)
    return fig


def _wrapped(title: str, width: int) -> str:
    """The title broken after commas into lines of about `width` characters."""
    lines, line = [], ""
    for part in title.split(", "):
        if line and len(line) + len(part) + 2 > width:
            lines.append(line + ",")
            line = part
        else:
            line = f"{line}, {part}" if line else part
    return "\n".join([*lines, line])


def _row(shots: Sequence[Shot], key: Key, view: View, renderer: str, title: str, path: Path) -> Path:
    """All panels side by side, lettered (a), (b), ... with their times; one colour bar or legend."""
    n = len(shots)
    aspect = view.half_z / view.half_x
    width = min(3.2 * n + 1.2, 22.0)
    panel = (width - 1.9) / n - 0.1  # an axes' width: less the colour bar (or its room), the y label, the gaps
    hidden = [hidden_grains(shot, view, sep=",\n") for shot in shots]
    lines = max((h.count("\n") + 1 for h in hidden if h), default=0)
    fig = new_figure(width, panel * aspect + 1.5 + 0.3 * bool(key.entries) + 0.22 * lines)
    axes = np.atleast_1d(fig.subplots(1, n, sharey=True, squeeze=False)[0])
    for k, (ax, shot) in enumerate(zip(axes, shots, strict=True)):
        draw_shot(ax, shot, key, view, renderer, letter=f"({chr(ord('a') + k)})")
        _axis_labels(ax, view, hidden[k], vertical=k == 0)
    key.colorbar(fig, list(axes), pad=0.01)
    _legend(fig, key, loc="outside lower center", ncol=min(len(key.entries), 5) or 1)
    fig.suptitle(_wrapped(title, int(11 * width)), fontsize=10)
    return save_figure(fig, path)


def _check_movie(movie: Path | None) -> None:
    if movie is None:
        return
    if movie.suffix.lower() not in MOVIE_FORMATS:
        raise DustError(f"--movie {movie}: give a .gif (Pillow) or .mp4 (needs ffmpeg) file name")
    if movie.suffix.lower() == ".mp4" and shutil.which("ffmpeg") is None:
        raise DustError(f"--movie {movie}: an mp4 needs ffmpeg, which is not on PATH (Debian: apt-get install "
                        f"ffmpeg); --movie {movie.with_suffix('.gif')} needs only Pillow")


def _movie(rf: RunFile, radius, home, key_mode: str, view: View, renderer: str, title: str, path: Path,
           fps: float = 10.0) -> tuple[Path, int]:
    """Every frame of the run (at most _MAX_MOVIE_FRAMES, evenly strided) as a GIF or mp4, in the panels'
    view; the speed scale is that of the movie's frames."""
    from PIL import Image

    t0 = float(rf.times[0])
    indices = np.unique(np.linspace(0, rf.n_frames - 1, min(rf.n_frames, _MAX_MOVIE_FRAMES)).round().astype(int))
    shots = [load_shot(rf, int(i), float(rf.times[i]) - t0, radius, home, t0) for i in indices]
    key = make_key(shots, key_mode)
    images = []
    for shot in shots:  # no ambient occlusion: a frame renders several times faster
        fig = _panel_figure(shot, key, view, renderer, title, size_px=500, quality=False)
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()))
    with atomic_path(path) as tmp:  # a temporary name: the format is named, not taken from the suffix
        if path.suffix.lower() == ".gif":
            images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps),
                           loop=0)
        else:
            w, h = images[0].size
            cmd = ["ffmpeg", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}",
                   "-r", f"{fps:g}", "-i", "-", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p",
                   "-f", "mp4", str(tmp)]
            done = subprocess.run(cmd, input=b"".join(im.tobytes() for im in images), capture_output=True)
            if done.returncode != 0:
                raise DustError(f"ffmpeg failed writing {path}: {done.stderr.decode(errors='replace').strip()}")
    return path, len(images)


def snapshot_run(run_dir: str | Path, out_dir: str | Path | None = None, times: Sequence[float] | None = None,
                 color: str = "speed", renderer: str = "auto", movie: str | Path | None = None,
                 slab: float | None = None, row: bool = True, panels: bool = True, heading: str = "") -> dict:
    """Panels of one run (see the module's docstring) into out_dir (default RUN_DIR/snapshots/):
    snapshot_<k>_<t>us.png per time (unless not `panels`), snapshots.png (all in a row, unless not `row`)
    and the movie if asked for; `heading` begins the figures' title.
    Returns {"renderer", "note", "panels": [{"requested", "index", "time", "path"}], "row", "movie",
    "seconds"} (times in s after the first frame; seconds: wall time of the rendering)."""
    started = _time.perf_counter()
    path = resolve_run_file(run_dir)
    out = Path(out_dir) if out_dir is not None else path.parent / "snapshots"
    movie_path = Path(movie) if movie is not None else None
    _check_movie(movie_path)
    if color not in COLOR_MODES:
        raise DustError(f"--color {color!r}: choose one of {', '.join(COLOR_MODES)}")
    used, note = resolve_renderer(renderer)
    try:
        result = _snapshot(path, out, times, color, used, movie_path, slab, row, panels, heading)
    except DustError:
        raise
    except Exception as exc:  # OVITO imported but could not render (a missing library, no memory, ...)
        if renderer != "auto" or used != "ovito":
            raise
        used, note = "matplotlib", f"OVITO failed to render ({type(exc).__name__}: {exc}): drew with matplotlib"
        result = _snapshot(path, out, times, color, used, movie_path, slab, row, panels, heading)
    return {"run": str(path), "renderer": used, "note": note, **result, "seconds": _time.perf_counter() - started}


def _snapshot(path: Path, out: Path, times, color: str, used: str, movie_path: Path | None, slab, row: bool,
              panels: bool, heading: str) -> dict:
    with RunFile(path) as rf:
        radius, _ = grain_constants(rf, None, None)
        home = rf.atoms("home")
        frame_times = rf.times
        t0 = float(frame_times[0])
        chosen = select_frames(frame_times, times)
        shots = [load_shot(rf, i, w, radius, home, t0) for w, i in chosen]
        first = shots[0] if shots[0].index == 0 else load_shot(rf, 0, 0.0, radius, home, t0)
        key = make_key(shots, color)
        view = make_view(shots, first, slab, view_axis(rf.spec))
        seen = "seen along +y" if view.vertical == HEAD_ON else "seen along -z"
        title = (f"{heading}{_describe(rf)}, {seen} ({'OVITO' if used == 'ovito' else 'matplotlib slab'}, "
                 f"colour: {color})")
        drawn = []
        if panels:  # the panels of an earlier call (other times) would pass for this one's
            for stale in out.glob("snapshot_[0-9][0-9]_*us.png"):
                stale.unlink()
        for k, shot in enumerate(shots):
            target = out / f"snapshot_{k:02d}_{shot.time * _US:.3f}us.png"
            drawn.append({"requested": shot.requested, "index": shot.index, "time": shot.time,
                          "path": save_figure(_panel_figure(shot, key, view, used, title), target) if panels else None})
        row_path = None
        if row and (len(shots) > 1 or not panels):
            row_path = _row(shots, key, view, used, title, out / "snapshots.png")
        movie_out = None
        if movie_path is not None:
            movie_out, _ = _movie(rf, radius, home, color, view, used, title, movie_path)
    return {"panels": drawn, "row": row_path, "movie": movie_out}
