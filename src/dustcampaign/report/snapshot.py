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

``auto`` takes OVITO when it can be imported and the fallback otherwise. The colours are computed here,
for both renderers alike: ``speed`` |v| [m/s] on one scale for every panel (0 to the 99th percentile
of the panels' speeds), ``home`` the aggregate a grain came from, ``fragment`` the fragment it belongs
to in that frame (0 = the largest; fragments.fragment_labels); the panel carries a colour bar or a legend.
"""

from __future__ import annotations

import importlib
import os
import shutil
import subprocess
import tempfile
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.collections import EllipseCollection
from matplotlib.colors import Normalize, to_rgba
from matplotlib.patches import Patch

from ..analysis.fragments import fragment_labels
from ..analysis.summary import _grain_constants
from ..errors import DustError
from ..io.atomic import atomic_path
from ..io.runfile import RunFile
from ..store.frames import figure_run
from .plots import _frame_indices, new_figure, resolve_run_file, save_figure

__all__ = ["PAPER_TIMES", "COLOR_MODES", "RENDERERS", "HEAD_ON", "OFF_CENTRE", "Shot", "View", "select_frames",
           "default_times", "grain_colors", "hidden_grains", "make_view", "view_axis", "ovito_available", "snapshot_run",
           "figure_run_of", "figure2"]

PAPER_TIMES = (0.0, 2e-6, 4e-6, 10e-6, 50e-6)  # Fig. 2 a-e [s]
COLOR_MODES = ("speed", "home", "fragment")
RENDERERS = ("auto", "ovito", "matplotlib")
MOVIE_FORMATS = (".gif", ".mp4")
SPEED_CMAP = "viridis"
_PALETTE = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive")
_OTHER = "#b4b4b4"  # fragments beyond the palette
_UM, _US = 1e6, 1e6
_SLAB_RADII = 6.0  # fallback slab width in grain radii
_MAX_MOVIE_FRAMES = 200


@dataclass
class Shot:
    """One frame as drawn: the present grains only (absent atoms, NaN in run.h5, left out)."""

    index: int            # frame index in run.h5
    requested: float      # requested time after the first frame [s]
    time: float           # the frame's own time after the first frame [s]
    positions: np.ndarray  # (n, 3) [m]
    radius: np.ndarray    # (n,) [m]
    speed: np.ndarray     # (n,) |v| [m/s] (NaN when the run has no velocities)
    home: np.ndarray | None
    removed: int = 0      # grains absent from the frame (removed from the run as departed)
    labels: np.ndarray | None = None  # fragment labels (color="fragment")
    image: np.ndarray | None = None   # the OVITO rendering, once made (the panel's and the row's)


@dataclass
class Key:
    """How the colours read: a colour bar (norm and colour map) or a legend (label, colour)."""

    mode: str
    norm: Normalize | None = None
    cmap: str = SPEED_CMAP
    entries: list[tuple[str, tuple]] = field(default_factory=list)
    values: list[int] = field(default_factory=list)  # home: the label of each entry
    clipped: bool = False  # speed: some grains are faster than the top of the scale

    def colorbar(self, fig, axes, **kw) -> None:
        if self.norm is not None:
            fig.colorbar(ScalarMappable(norm=self.norm, cmap=self.cmap), ax=axes, label="speed |v| [m/s]",
                         shrink=0.85, extend="max" if self.clipped else "neither", **kw)


HEAD_ON, OFF_CENTRE = 2, 1  # the picture's vertical axis: z for a head-on collision, y (the offset) otherwise
_AXIS_NAMES = "xyz"


@dataclass
class View:
    """The picture's window [m] in the plane of x (horizontal) and `vertical` (z, or y for an off-centre
    collision), and the slab's centre and width along the line of sight (the third axis)."""

    center: np.ndarray
    half_x: float
    half_z: float  # half height, along `vertical`
    slab: float
    vertical: int = HEAD_ON

    @property
    def depth(self) -> int:
        """The axis along the line of sight: y when z is up, z when y is up."""
        return 3 - self.vertical

    @property
    def extent(self) -> tuple[float, float, float, float]:
        cx, cv = self.center[0], self.center[self.vertical]
        return (cx - self.half_x, cx + self.half_x, cv - self.half_z, cv + self.half_z)

    def outside(self, shot: Shot) -> int:
        """How many of the shot's grains have their centre outside the window."""
        x0, x1, v0, v1 = self.extent
        x, v = shot.positions[:, 0], shot.positions[:, self.vertical]
        return int(np.sum((x < x0) | (x > x1) | (v < v0) | (v > v1)))


# ---------------------------------------------------------------------------
# frames and colours
# ---------------------------------------------------------------------------
def default_times(frame_times: np.ndarray) -> list[float]:
    """Fig. 2's times that lie within the run, and the run's last frame when the run ends before 50 us."""
    t = np.asarray(frame_times, dtype=float) - frame_times[0]
    end = float(t[-1])
    half = 0.5 * float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    wanted = [w for w in PAPER_TIMES if w <= end + half]
    if end > wanted[-1] + half:
        wanted.append(end)
    return wanted


def select_frames(frame_times: np.ndarray, times: Sequence[float] | None) -> list[tuple[float, int]]:
    """(requested time, index of the nearest frame) for each time after the first frame (default:
    default_times); DustError for a time outside the run."""
    wanted = default_times(frame_times) if times is None else [float(w) for w in times]
    return list(zip(wanted, _frame_indices(np.asarray(frame_times, dtype=float), wanted), strict=True))


def _load_shot(rf: RunFile, index: int, requested: float, radius: np.ndarray, home: np.ndarray | None,
               t0: float) -> Shot:
    fr = rf.frame(index, extra=())
    ok = fr.present & np.all(np.isfinite(fr.positions), axis=1)
    v = fr.velocities[ok] if fr.velocities is not None else np.full((int(ok.sum()), 3), np.nan)
    return Shot(index=index, requested=requested, time=fr.time - t0, positions=fr.positions[ok],
                radius=radius[ok], speed=np.linalg.norm(v, axis=1), home=None if home is None else home[ok],
                removed=int((~ok).sum()))


def make_key(shots: Sequence[Shot], mode: str) -> Key:
    """The colour scale shared by all panels (see the module's docstring); fragment labels are set here."""
    if mode not in COLOR_MODES:
        raise DustError(f"--color {mode!r}: choose one of {', '.join(COLOR_MODES)}")
    if mode == "speed":
        speeds = np.concatenate([s.speed for s in shots])
        speeds = speeds[np.isfinite(speeds)]
        if not len(speeds):
            raise DustError("run.h5 holds no velocities (no vx vy vz in the dump); use --color home or fragment")
        top = float(np.percentile(speeds, 99.0))
        top = top if top > 0 else 1.0
        return Key(mode, norm=Normalize(0.0, top), clipped=bool(speeds.max() > top * (1 + 1e-9)))
    if mode == "home":
        if shots[0].home is None:
            raise DustError("run.h5 has no home-aggregate labels (/atoms/home); use --color speed or fragment")
        values = np.unique(np.concatenate([s.home for s in shots]))
        counts = {h: int(np.sum(shots[0].home == h)) for h in values}
        return Key(mode, entries=[(f"aggregate {h} ({counts[h]} grains)", to_rgba(_PALETTE[k % len(_PALETTE)]))
                                  for k, h in enumerate(values)], values=[int(h) for h in values])
    for s in shots:
        s.labels = fragment_labels(s.positions, s.radius)
    shown = max(int(s.labels.max()) + 1 for s in shots) if shots else 0
    names = ["largest", "2nd", "3rd"] + [f"{k}th" for k in range(4, len(_PALETTE) + 2)]
    entries = [(f"{names[k]} fragment", to_rgba(c)) for k, c in enumerate(_PALETTE[:shown])]
    if shown > len(_PALETTE):
        entries.append((f"{names[len(_PALETTE)]} and smaller", to_rgba(_OTHER)))
    return Key(mode, entries=entries)


def grain_colors(shot: Shot, key: Key) -> np.ndarray:
    """RGBA (n, 4) of each grain of the shot on the key's scale."""
    if key.mode == "speed":
        return matplotlib.colormaps[key.cmap](key.norm(shot.speed))
    if key.mode == "home":
        lut = {h: c for h, (_, c) in zip(key.values, key.entries, strict=True)}
        return np.array([lut[int(h)] for h in shot.home]).reshape(-1, 4)
    palette = np.array([to_rgba(c) for c in _PALETTE] + [to_rgba(_OTHER)])
    return palette[np.minimum(shot.labels, len(_PALETTE))]


def make_view(shots: Sequence[Shot], first: Shot, slab: float | None, vertical: int = HEAD_ON) -> View:
    """A window common to all panels, in the plane of x and `vertical` (HEAD_ON: z; OFF_CENTRE: y, the
    impact parameter's offset): centred on the first frame's centre of the grains (which momentum
    conservation keeps in place), holding all of the first frame's grains and 99 % of every other
    frame's (fragments flung far leave the picture rather than shrink the aggregates; each panel counts
    them), 5 % margin."""
    center = first.positions.mean(axis=0)
    half_x = half_z = 0.0
    for s in [first, *shots]:
        dx = np.abs(s.positions[:, 0] - center[0]) + s.radius
        dz = np.abs(s.positions[:, vertical] - center[vertical]) + s.radius
        q = 100.0 if s is first else 99.0
        half_x, half_z = max(half_x, np.percentile(dx, q)), max(half_z, np.percentile(dz, q))
    r = float(np.median(first.radius))
    return View(center=center, half_x=1.05 * half_x, half_z=1.05 * half_z,
                slab=_SLAB_RADII * r if slab is None else float(slab), vertical=vertical)


def view_axis(spec: dict) -> int:
    """The picture's vertical axis for a run of this spec: OFF_CENTRE when it has an impact parameter."""
    b = spec.get("impact_parameter") if isinstance(spec, dict) else None
    return OFF_CENTRE if isinstance(b, (int, float)) and b > 0 else HEAD_ON


# ---------------------------------------------------------------------------
# renderers
# ---------------------------------------------------------------------------
def ovito_available() -> bool:
    try:
        _import_ovito()
    except ImportError:
        return False
    return True


def _import_ovito():
    """OVITO's modules, or ImportError (also when a system library it links to is missing)."""
    try:
        importlib.import_module("ovito")
        return (importlib.import_module("ovito.data"), importlib.import_module("ovito.pipeline"),
                importlib.import_module("ovito.vis"))
    except ImportError:
        raise
    except OSError as exc:  # e.g. libvulkan.so.1 missing
        raise ImportError(f"ovito cannot be loaded: {exc}") from exc


def resolve_renderer(renderer: str) -> tuple[str, str | None]:
    """(renderer used, note why the fallback is used or None)."""
    if renderer not in RENDERERS:
        raise DustError(f"--renderer {renderer!r}: choose one of {', '.join(RENDERERS)}")
    if renderer == "matplotlib":
        return "matplotlib", None
    try:
        _import_ovito()
    except ImportError as exc:
        hint = ("install it with `pip install 'dustcampaign[snapshot]'` (or `pip install ovito`; on Debian "
                "also `apt-get install libvulkan1 mesa-vulkan-drivers`)")
        if renderer == "ovito":
            raise DustError(f"--renderer ovito: OVITO is not available ({exc}); {hint}") from None
        return "matplotlib", f"OVITO is not available ({exc}): drawing a slab with matplotlib; {hint}"
    return "ovito", None


def ovito_image(shot: Shot, colors: np.ndarray, view: View, size_px: int, quality: bool = True) -> np.ndarray:
    """RGBA image (H, W, 4) uint8, its longer side size_px, of every grain as a sphere: an orthographic
    view along +y of exactly view.extent (transparent background). `quality`: ambient occlusion (soft
    shading that shows depth, several times slower) and more antialiasing."""
    from PIL import Image

    data_mod, pipeline_mod, vis = _import_ovito()
    data = data_mod.DataCollection()
    particles = data_mod.Particles(count=len(shot.positions))
    particles.create_property("Position", data=shot.positions)
    particles.create_property("Radius", data=shot.radius)
    particles.create_property("Color", data=np.ascontiguousarray(colors[:, :3]))
    data.objects.append(particles)
    pipeline = pipeline_mod.Pipeline(source=pipeline_mod.StaticSource(data=data))
    d = view.depth
    # orthographic: the camera's distance only has to put every grain in front of it
    distance = float(np.max(np.abs(shot.positions[:, d] - view.center[d]), initial=0.0)) + 4 * max(view.half_x,
                                                                                                   view.half_z)
    # head-on: along +y from -y, z up; off-centre: along -z from +z, y up (x to the right in both)
    look = np.zeros(3)
    look[d] = 1.0 if d == 1 else -1.0
    up = np.zeros(3)
    up[view.vertical] = 1.0
    viewport = vis.Viewport(type=vis.Viewport.Type.Ortho, camera_pos=tuple(view.center - distance * look),
                            camera_dir=tuple(look), camera_up=tuple(up), fov=view.half_z)
    scale = size_px / max(view.half_x, view.half_z)
    width_px, height_px = max(1, round(scale * view.half_x)), max(1, round(scale * view.half_z))
    renderer = vis.TachyonRenderer(ambient_occlusion=quality, ambient_occlusion_samples=4,
                                   antialiasing_samples=6 if quality else 4)
    pipeline.add_to_scene()
    try:
        with tempfile.TemporaryDirectory(prefix="dustcampaign-ovito-") as tmp:
            path = Path(tmp) / "frame.png"
            viewport.render_image(filename=str(path), size=(width_px, height_px), alpha=True, renderer=renderer)
            with Image.open(path) as image:
                return np.asarray(image.convert("RGBA"))
    finally:
        pipeline.remove_from_scene()


def _draw_slab(ax, shot: Shot, colors: np.ndarray, view: View) -> None:
    """The grains of the slab as circles of their true radius in data coordinates (um), far ones first."""
    along = shot.positions[:, view.depth] - view.center[view.depth]  # along the line of sight
    inside = np.abs(along) < 0.5 * view.slab
    # head-on the camera looks along +y (larger y farther), off-centre along -z (smaller z farther)
    order = np.argsort(-along[inside] if view.depth == 1 else along[inside])
    x = shot.positions[inside][order][:, [0, view.vertical]] * _UM
    d = 2 * shot.radius[inside][order] * _UM
    ax.add_collection(EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=x,
                                        offset_transform=ax.transData, facecolors=colors[inside][order],
                                        edgecolors="0.15", linewidths=0.3))


def _draw(ax, shot: Shot, key: Key, view: View, renderer: str, size_px: int = 800, quality: bool = True,
          letter: str = "") -> None:
    """The shot in `ax`: its grains, the time (after the panel's `letter`) top left and, for the
    matplotlib slab, its width bottom right."""
    colors = grain_colors(shot, key)
    x0, x1, z0, z1 = (e * _UM for e in view.extent)
    if renderer == "ovito":
        if shot.image is None:
            shot.image = ovito_image(shot, colors, view, size_px, quality)
        ax.imshow(shot.image, extent=(x0, x1, z0, z1), origin="upper", interpolation="antialiased")
    else:
        _draw_slab(ax, shot, colors, view)
        r = float(np.median(shot.radius)) if len(shot.radius) else 0.0
        ax.text(0.99, 0.01, f"slab |{_AXIS_NAMES[view.depth]}| < {0.5 * view.slab / r:.3g} r" if r else "slab",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.35")
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_aspect("equal")
    ax.annotate(f"{letter} t = {shot.time * _US:.3g} µs".strip(), (0, 1), xycoords="axes fraction", xytext=(6, -6),
                textcoords="offset points", ha="left", va="top", fontsize=10, fontweight="bold",
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.5})


def hidden_grains(shot: Shot, view: View, sep: str = ", ") -> str:
    """What a panel does not show, in words ("" if it shows every grain): the grains removed from the
    run as departed and those outside the window, one per `sep`."""
    outside = view.outside(shot)
    hidden = ([f"{_grains(shot.removed)} removed as departed"] if shot.removed else []) + (
        [f"{_grains(outside)} outside the picture"] if outside else [])
    return "not shown: " + sep.join(hidden) if hidden else ""


def _grains(count: int) -> str:
    return f"{count} grain" + ("" if count == 1 else "s")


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
    _draw(ax, shot, key, view, renderer, size_px, quality)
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
        _draw(ax, shot, key, view, renderer, letter=f"({chr(ord('a') + k)})")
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
    shots = [_load_shot(rf, int(i), float(rf.times[i]) - t0, radius, home, t0) for i in indices]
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
        radius, _ = _grain_constants(rf, None, None)
        home = rf.atoms("home")
        frame_times = rf.times
        t0 = float(frame_times[0])
        chosen = select_frames(frame_times, times)
        shots = [_load_shot(rf, i, w, radius, home, t0) for w, i in chosen]
        first = shots[0] if shots[0].index == 0 else _load_shot(rf, 0, 0.0, radius, home, t0)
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


# ---------------------------------------------------------------------------
# Fig. 2 of a campaign
# ---------------------------------------------------------------------------
def figure_run_of(table, run_dirs: Mapping[str, Path]) -> str | None:
    """The figure run (store.frames.figure_run: the paper's own Fig. 2 collision, else Table 1's) among
    the table's runs that have a directory (or run file) in `run_dirs`; None if none is in those sets."""
    rows = table[table["run_id"].isin(list(run_dirs))]
    return figure_run({row["run_id"]: row for row in rows.to_dict("records")})


def figure2(table, run_dirs: Mapping[str, Path], path: Path, renderer: str = "auto") -> Path | None:
    """Fig. 2 (snapshots.png of snapshot_run) of the figure run (figure_run_of), written to `path`; None
    if the table has none."""
    run_id = figure_run_of(table, run_dirs)
    if run_id is None:
        return None
    with tempfile.TemporaryDirectory(prefix=".fig2-", dir=path.parent) as tmp:
        result = snapshot_run(run_dirs[run_id], tmp, renderer=renderer, panels=False, heading="Fig. 2: ")
        os.replace(result["row"], path)
    return path
