"""What a picture of one collision shows (snapshot.py draws it): the frames nearest the requested times, the
grains of each as a Shot, the colour of every grain on one scale for all panels (Key: speed, home aggregate or
fragment), and the window and line of sight common to all panels (View; head-on seen along +y with z up, an
off-centre collision along -z with y up). It reads run.h5 and the fragment labels; it draws nothing."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import matplotlib
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize, to_rgba

from ..analysis.fragments import fragment_labels
from ..errors import DustError
from ..io.runfile import RunFile
from .paper_values import PAPER_TIMES
from .plots import frame_indices

__all__ = ["COLOR_MODES", "SPEED_CMAP", "PALETTE", "HEAD_ON", "OFF_CENTRE", "AXIS_NAMES", "Shot", "Key", "View",
           "default_times", "select_frames", "load_shot", "make_key", "grain_colors", "make_view", "view_axis",
           "hidden_grains"]

COLOR_MODES = ("speed", "home", "fragment")
SPEED_CMAP = "viridis"
PALETTE = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:olive")
_OTHER = "#b4b4b4"  # fragments beyond the palette
_SLAB_RADII = 6.0  # fallback slab width in grain radii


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
AXIS_NAMES = "xyz"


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
    return list(zip(wanted, frame_indices(np.asarray(frame_times, dtype=float), wanted), strict=True))


def load_shot(rf: RunFile, index: int, requested: float, radius: np.ndarray, home: np.ndarray | None,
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
        return Key(mode, entries=[(f"aggregate {h} ({counts[h]} grains)", to_rgba(PALETTE[k % len(PALETTE)]))
                                  for k, h in enumerate(values)], values=[int(h) for h in values])
    for s in shots:
        s.labels = fragment_labels(s.positions, s.radius)
    shown = max(int(s.labels.max()) + 1 for s in shots) if shots else 0
    names = ["largest", "2nd", "3rd"] + [f"{k}th" for k in range(4, len(PALETTE) + 2)]
    entries = [(f"{names[k]} fragment", to_rgba(c)) for k, c in enumerate(PALETTE[:shown])]
    if shown > len(PALETTE):
        entries.append((f"{names[len(PALETTE)]} and smaller", to_rgba(_OTHER)))
    return Key(mode, entries=entries)


def grain_colors(shot: Shot, key: Key) -> np.ndarray:
    """RGBA (n, 4) of each grain of the shot on the key's scale."""
    if key.mode == "speed":
        return matplotlib.colormaps[key.cmap](key.norm(shot.speed))
    if key.mode == "home":
        lut = {h: c for h, (_, c) in zip(key.values, key.entries, strict=True)}
        return np.array([lut[int(h)] for h in shot.home]).reshape(-1, 4)
    palette = np.array([to_rgba(c) for c in PALETTE] + [to_rgba(_OTHER)])
    return palette[np.minimum(shot.labels, len(PALETTE))]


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


def hidden_grains(shot: Shot, view: View, sep: str = ", ") -> str:
    """What a panel does not show, in words ("" if it shows every grain): the grains removed from the
    run as departed and those outside the window, one per `sep`."""
    outside = view.outside(shot)
    hidden = ([f"{_grains(shot.removed)} removed as departed"] if shot.removed else []) + (
        [f"{_grains(outside)} outside the picture"] if outside else [])
    return "not shown: " + sep.join(hidden) if hidden else ""


def _grains(count: int) -> str:
    return f"{count} grain" + ("" if count == 1 else "s")
