"""The two renderers of a snapshot panel, drawing the same view (snapshot_scene.View): ``ovito``, every grain
as a shaded sphere ray-traced headless by OVITO's Tachyon renderer (the ``[snapshot]`` extra), and
``matplotlib``, the grains of a slab through the collision axis as circles of their true radius; and which
of them a request gets (``auto``: OVITO when it can be imported)."""

from __future__ import annotations

import importlib
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.collections import EllipseCollection

from ..errors import DustError
from .snapshot_scene import AXIS_NAMES, Key, Shot, View, grain_colors

__all__ = ["RENDERERS", "ovito_available", "resolve_renderer", "ovito_image", "draw_shot"]

RENDERERS = ("auto", "ovito", "matplotlib")
_UM, _US = 1e6, 1e6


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


def draw_shot(ax, shot: Shot, key: Key, view: View, renderer: str, size_px: int = 800, quality: bool = True,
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
        ax.text(0.99, 0.01, f"slab |{AXIS_NAMES[view.depth]}| < {0.5 * view.slab / r:.3g} r" if r else "slab",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.35")
    ax.set_xlim(x0, x1)
    ax.set_ylim(z0, z1)
    ax.set_aspect("equal")
    ax.annotate(f"{letter} t = {shot.time * _US:.3g} µs".strip(), (0, 1), xycoords="axes fraction", xytext=(6, -6),
                textcoords="offset points", ha="left", va="top", fontsize=10, fontweight="bold",
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.5})
