"""PNG figures of one finished run: fragments over time, energies and power per channel, density maps.
It draws what analysis, energy, fragments and density compute; it must not compute physics of its own."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, NullFormatter

from ..analysis.density import contact_midpoints, density_map
from ..analysis.energy import (
    CHANNELS,
    POWER_SMOOTHING_S,
    grain_energy,
    relative_translational_energy,
    smoothed_power,
)
from ..analysis.fragments import DEFAULT_TOL, contact_pairs
from ..analysis.summary import DEFAULT_CHANNEL_NAMES, ChannelNames, analyze_run, grain_constants
from ..channels import BY_KEY
from ..errors import DustError
from ..io.atomic import atomic_path
from ..io.runfile import RunFile

__all__ = ["CHANNEL_COLORS", "DEFAULT_TIMES", "FIGURES", "parse_times", "resolve_run_file", "plot_run",
           "density_figure", "frame_indices", "new_figure", "save_figure"]

DEFAULT_TIMES = (0.0, 1e-6, 2e-6, 3e-6)  # the times of the paper's Figs. 3-5 (a-d) [s]
FIGURES = ("fragments", "energy", "density")
RUN_FILE = "run.h5"

# thermo columns of the kinetic energies (liggghts_templates/contact_model.j2: v_e_kin, v_e_rot) and of the
# energy the grains deleted as departed took with them, kinetic and spin (collision.lmp.j2: v_e_left)
_THERMO_KIN, _THERMO_ROT, _THERMO_LEFT = "e_kin", "e_rot", "e_left"
# one colour per dissipation channel, in every figure that draws them
CHANNEL_COLORS = {"f_n": "tab:blue", "f_s": "tab:orange", "t_r": "tab:green", "t_s": "tab:red", "t_t": "tab:purple"}
_PJ, _UW, _US, _UM = 1e12, 1e6, 1e6, 1e6  # J -> pJ, W -> uW, s -> us, m -> um
_DPI = 120


def parse_times(text: str) -> list[float]:
    """'0,1e-6,2e-6' -> [0.0, 1e-6, 2e-6] (seconds after the first frame)."""
    out = []
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        try:
            value = float(item)
        except ValueError:
            raise DustError(f"--times {text!r}: {item!r} is not a number; give seconds separated by commas, "
                            "e.g. 0,1e-6,2e-6,3e-6") from None
        if not math.isfinite(value):
            raise DustError(f"--times {text!r}: {item!r} is not a finite time")
        out.append(value)
    if not out:
        raise DustError(f"--times {text!r}: no time given; e.g. --times 0,1e-6,2e-6,3e-6")
    return out


def resolve_run_file(run_dir: str | Path) -> Path:
    """RUN_DIR/run.h5 (or RUN_DIR itself if it is a file); DustError if there is none."""
    path = Path(run_dir)
    if not path.exists():
        raise DustError(f"{path}: no such directory; give a finished run's directory STORE/runs/<run-id>/")
    if path.is_dir():
        path = path / RUN_FILE
    if not path.is_file():
        raise DustError(f"{path}: no such file; give a finished run's directory STORE/runs/<run-id>/ "
                        "(it holds run.h5 once the run is done; see `campaign status`)")
    return path


def _run_label(run_h5: Path, spec: dict, n_per_aggregate: float) -> str:
    # STORE/runs/<run-id>/run.h5, or a frame excerpt RECORDS/<campaign>/frames/<run-id>.h5
    run_id = run_h5.resolve().parent.name if run_h5.name == RUN_FILE else run_h5.stem
    n = spec.get("n_grains", n_per_aggregate)
    parts = [f"run {run_id}", f"N = {n:g} grains per aggregate" if isinstance(n, (int, float)) else f"N = {n}"]
    if isinstance(spec.get("velocity"), (int, float)):
        parts.append(f"v = {spec['velocity']:g} m/s")
    if isinstance(spec.get("damping_ratio"), (int, float)):
        parts.append(f"A/A$_\\mathrm{{orig}}$ = {spec['damping_ratio']:g}")
    return ", ".join(parts)


def new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: Path) -> Path:
    with atomic_path(path) as tmp:  # a half-written PNG never appears under its name
        fig.savefig(tmp, format="png", dpi=_DPI)
    return path


def frame_indices(times: np.ndarray, wanted: Sequence[float] | None) -> list[int]:
    """Frame nearest to each requested time (seconds after the first frame); DustError outside the run."""
    t = times - times[0]
    end = float(t[-1])
    half = 0.5 * float(np.median(np.diff(t))) if len(t) > 1 else 0.0
    if wanted is None:  # the defaults that lie within the run
        wanted = [w for w in DEFAULT_TIMES if w <= end + half] or [0.0]
    bad = [w for w in wanted if w < -half or w > end + half]
    if bad:
        raise DustError(f"--times {','.join(f'{w:g}' for w in bad)}: outside the run, whose frames span "
                        f"0 to {end:g} s after the first frame ({len(t)} frames, every {2 * half:g} s)")
    return [int(np.argmin(np.abs(t - w))) for w in wanted]


# ---------------------------------------------------------------------------
# fragments.png
# ---------------------------------------------------------------------------
def _plot_fragments(series: dict, title: str, path: Path) -> Path:
    t = np.asarray(series["time"], dtype=float) * _US
    fig = new_figure(7.0, 6.0)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(t, series["Ns"], "-o", ms=3, color="tab:red", label="$N_s = 1 - (N_1 + N_2)/2N$ (Eq. 17)")
    ax1.plot(t, series["X"], "-s", ms=3, color="tab:blue", label="$X = (N_1 - N_2)/2N$ (Eq. 16)")
    ax1.set_ylim(-0.03, 1.03)
    ax1.set_ylabel("fragmentation $N_s$, agglomeration $X$")
    ax1.set_title("(a) fragmentation and agglomeration parameters", loc="left", fontsize="medium")
    ax1.legend(loc="best", fontsize="small")
    ax1.grid(alpha=0.3)
    nfrag = np.asarray(series["n_fragments"], dtype=float)
    ax2.plot(t, nfrag, "-o", ms=3, color="k")
    if np.nanmax(nfrag) > 50:
        ax2.set_yscale("log")
        ax2.yaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
        ax2.yaxis.set_minor_formatter(NullFormatter())
    ax2.set_ylabel("number of fragments")
    ax2.set_xlabel("time after the first frame t (µs)")
    ax2.set_title("(b) fragments (connected clusters, single grains included)", loc="left", fontsize="medium")
    ax2.grid(alpha=0.3, which="both")
    fig.suptitle(f"Fragmentation over time\n{title}")
    return save_figure(fig, path)


# ---------------------------------------------------------------------------
# energy.png
# ---------------------------------------------------------------------------
def _thermo_series(rf: RunFile, t0: float) -> tuple[np.ndarray | None, dict]:
    """Thermo time (s after the first frame, increasing) and columns by name; (None, {}) if no time."""
    thermo = rf.thermo()
    lower = {k.lower(): k for k in thermo}
    if "step" in lower:
        t = thermo[lower["step"]] * rf.dt
    elif "time" in lower:
        t = thermo[lower["time"]]
    else:
        return None, {}
    order = np.argsort(t, kind="stable")
    t = t[order]
    keep = np.concatenate([np.diff(t) > 0, [True]]) if len(t) else np.zeros(0, bool)  # newest of equal times
    cols = {k: v[order][keep] for k, v in thermo.items()}
    return t[keep] - t0, cols


def _plot_energy(rf: RunFile, names: ChannelNames, series: dict, t0: float, title: str,
                 path: Path) -> tuple[Path, dict]:
    t, th = _thermo_series(rf, t0)
    have_channels = t is not None and len(t) >= 2 and all(names.thermo[c] in th for c in CHANNELS)
    notes: list[str] = []
    facts: dict = {}
    fig = new_figure(10.5, 8.0)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    if t is not None and _THERMO_KIN in th:
        tk, e_kin = t, th[_THERMO_KIN]
        e_rot = th.get(_THERMO_ROT, np.zeros_like(e_kin))
        source = "thermo"
    else:  # kinetic energies from the frames (analysis), channels need the thermo
        tk = np.asarray(series["time"], dtype=float)
        e_kin = np.asarray(series["E_kin"], dtype=float)
        e_rot = np.asarray(series["E_rot"], dtype=float)
        source = "frames"
        notes.append(f"no thermo column {_THERMO_KIN!r}: E_kin, E_rot from the dump frames")
    ax1.plot(tk * _US, e_kin * _PJ, color="k", lw=2, label="$E_\\mathrm{kin}$ (translational)")
    ax1.plot(tk * _US, e_rot * _PJ, color="0.5", lw=2, label="$E_\\mathrm{rot}$ (rotational)")
    e_pot = th.get(names.potential_thermo) if t is not None else None
    if e_pot is not None:
        ax1.plot(t * _US, e_pot * _PJ, color="tab:brown", lw=1.5, label="$E_\\mathrm{pot}$ (elastic + adhesive)")
    e_left = th.get(_THERMO_LEFT) if source == "thermo" else None  # the thermo's E_kin, E_rot leave them out
    if e_left is not None:
        ax1.plot(t * _US, e_left * _PJ, color="tab:olive", lw=1.5,
                 label="$E_\\mathrm{left}$ (taken by the grains\ndeleted as departed)")
    if have_channels:
        work = {c: th[names.thermo[c]] for c in CHANNELS}
        for c in CHANNELS:
            ax1.plot(t * _US, -work[c] * _PJ, color=CHANNEL_COLORS[c], lw=1.5,
                     label=f"$-W_{{\\mathrm{{{BY_KEY[c].subscript}}}}}$ ({BY_KEY[c].label})")
        if source == "thermo":
            closure = (e_kin + e_rot + (e_pot if e_pot is not None else 0.0) + (e_left if e_left is not None else 0.0)
                       - sum(work.values()))
            label = ("closure $E_\\mathrm{kin} + E_\\mathrm{rot} + E_\\mathrm{pot}"
                     + (" + E_\\mathrm{left}" if e_left is not None else "") + " - \\Sigma W$")
            if closure[0] != 0:
                err = float(np.max(np.abs(closure - closure[0])) / abs(closure[0]))
                facts["closure_max_rel"] = err
                label += f"\n(max |ΔE/E$_0$| = {err:.1e})"
            ax1.plot(t * _US, closure * _PJ, "--", color="tab:cyan", lw=2, label=label)
        powers = {c: smoothed_power(t, work[c], POWER_SMOOTHING_S) for c in CHANNELS}
        for c in CHANNELS:
            ax2.plot(t * _US, powers[c] * _UW, color=CHANNEL_COLORS[c], lw=1.5,
                     label=f"$P_{{\\mathrm{{{BY_KEY[c].subscript}}}}}$ ({BY_KEY[c].label})")
        ax2.plot(t * _US, sum(powers.values()) * _UW, color="k", lw=1, alpha=0.6, label="sum")
        ax2.axhline(0.0, color="0.6", lw=0.8)
        ax2.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
        facts["E_diss_end_J"] = -float(sum(w[-1] for w in work.values()))
        facts["peak_power_W"] = {c: float(powers[c][np.argmax(np.abs(powers[c]))]) for c in CHANNELS}
    else:
        notes.append(f"no channel work in the thermo (columns {', '.join(sorted(names.thermo.values()))}): "
                     "no dissipated energy, closure or power")
        ax2.text(0.5, 0.5, "no energy-channel columns in the thermo", transform=ax2.transAxes,
                 ha="center", va="center")
    facts["E_kin0_J"] = float(e_kin[0])
    ax1.set_ylabel("energy (pJ)")
    ax1.set_title("(a) energies and dissipated energy per channel (−W > 0: dissipated)", loc="left",
                  fontsize="medium")
    ax1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    ax1.grid(alpha=0.3)
    ax2.set_ylabel("power P = dW/dt (µW)")
    ax2.set_xlabel("time after the first frame t (µs)")
    ax2.set_title(f"(b) power per channel, Gaussian smoothing σ = {POWER_SMOOTHING_S * 1e9:g} ns "
                  "(P < 0: dissipated)", loc="left", fontsize="medium")
    ax2.grid(alpha=0.3)
    if notes:
        ax2.text(0.01, 0.02, "\n".join(f"note: {n}" for n in notes), transform=ax2.transAxes,
                 fontsize="x-small", va="bottom", ha="left")
    fig.suptitle(f"Energy balance and dissipation\n{title}")
    return save_figure(fig, path), facts


# ---------------------------------------------------------------------------
# density.png
# ---------------------------------------------------------------------------
_ROWS = (
    ("grains", "grain density (µm$^{-3}$)", 1e-18, "viridis"),
    ("contacts", "contact density (µm$^{-3}$)", 1e-18, "viridis"),
    ("energy", "kinetic-energy density\nrel. to home aggregate (fJ µm$^{-3}$)", 1e-3, "magma"),
)


def _plot_density(rf: RunFile, indices: list[int], r: np.ndarray, m: np.ndarray, tol: float,
                  title: str, path: Path, max_pixels: int) -> tuple[Path, dict]:
    times = rf.times
    home = rf.atoms("home")
    radius = float(np.mean(r))
    first = rf.frame(0, extra=[])
    origin = first.positions[first.present].mean(axis=0)  # a central collision's axis passes through it
    # one extent for every column: the shown frames' grains (in the plane's x, y) plus the kernel's reach
    pad = 5.0 * 2.0 * radius
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for i in indices:  # first pass: positions only, one frame at a time
        fr = rf.frame(i, extra=[])
        d = fr.positions[fr.present][:, :2] - origin[:2]
        lo, hi = np.minimum(lo, d.min(axis=0)), np.maximum(hi, d.max(axis=0))
    half = np.maximum(np.abs(lo), np.abs(hi)) + pad  # symmetric about the centre
    extent = (-half[0], half[0], -half[1], half[1])
    step = 2.0 * half.max() / max_pixels
    shape = (max(int(round(2 * half[0] / step)), 2), max(int(round(2 * half[1] / step)), 2))
    maps: dict[str, list] = {k: [] for k, *_ in _ROWS}
    facts: dict = {"times_s": [], "peak_grain_density_um3": [], "peak_contact_density_um3": [],
                   "E_rel_J": []}
    energy_note = None
    for i in indices:  # second pass: the maps, one frame at a time
        fr = rf.frame(i, extra=[])
        ok = fr.present
        x = fr.positions[ok]
        kw = {"origin": origin, "normal": (0.0, 0.0, 1.0), "extent": extent, "shape": shape}
        maps["grains"].append(density_map(x, radius, **kw).values)
        pairs = contact_pairs(x, r[ok], tol)
        maps["contacts"].append(density_map(contact_midpoints(x, pairs), radius, **kw).values)
        if home is None or fr.velocities is None:
            energy_note = "run.h5 has no home-aggregate labels" if home is None else "the dump has no velocities"
            maps["energy"].append(None)
        else:
            if fr.omegas is not None:
                e = grain_energy(fr.velocities[ok], fr.omegas[ok], m[ok], r[ok], home[ok])
            else:
                e = relative_translational_energy(fr.velocities[ok], m[ok], home[ok])
            maps["energy"].append(density_map(x, radius, weights=e, **kw).values)
            facts["E_rel_J"].append(float(e.sum()))
        facts["times_s"].append(float(times[i] - times[0]))
        facts["peak_grain_density_um3"].append(float(maps["grains"][-1].max() * 1e-18))
        facts["peak_contact_density_um3"].append(float(maps["contacts"][-1].max() * 1e-18))

    ncol = len(indices)
    aspect = half[1] / half[0]
    col_w = 3.0
    fig = new_figure(col_w * ncol + 1.6, (col_w * aspect + 0.45) * len(_ROWS) + 0.8)
    axes = np.atleast_2d(fig.subplots(len(_ROWS), ncol, sharex=True, sharey=True, squeeze=False))
    ext_um = [e * _UM for e in extent]
    for row, (key, label, scale, cmap) in enumerate(_ROWS):
        valid = [v for v in maps[key] if v is not None]
        vmax = max((float(v.max()) for v in valid), default=0.0) * scale or 1.0
        im = None
        for col, i in enumerate(indices):
            ax = axes[row, col]
            values = maps[key][col]
            if values is None:
                ax.text(0.5, 0.5, f"not available:\n{energy_note}", transform=ax.transAxes, ha="center",
                        va="center", fontsize="small")
            else:
                im = ax.imshow(values.T * scale, origin="lower", extent=ext_um, cmap=cmap, vmin=0.0,
                               vmax=vmax, interpolation="bilinear", aspect="equal")
            if row == 0:
                ax.set_title(f"t = {(times[i] - times[0]) * _US:.3g} µs", fontsize="medium")
            if row == len(_ROWS) - 1:
                ax.set_xlabel("x, collision axis (µm)")
            if col == 0:
                ax.set_ylabel("y (µm)")
        if im is not None:
            cb = fig.colorbar(im, ax=list(axes[row, :]), shrink=0.95, pad=0.01)
            cb.set_label(label, fontsize="small")
    fig.suptitle(f"Densities (Eq. 18, σ = 2r) on the plane z = z$_c$ through the collision axis x\n{title}")
    return save_figure(fig, path), facts


def density_figure(run_file: str | Path, path: str | Path, times: Sequence[float] | None = None, *,
                   tol: float = DEFAULT_TOL, max_pixels: int = 240) -> tuple[Path, dict]:
    """density.png of plot_run alone (Figs. 3-5) of a run directory, run.h5 or frame excerpt
    (store.frames), at `times` (default DEFAULT_TIMES within the run); (path, the facts of plot_run's
    "density")."""
    run_h5 = resolve_run_file(run_file)
    with RunFile(run_h5) as rf:
        indices = frame_indices(rf.times, times)
        r, m = grain_constants(rf, None, None)
        title = _run_label(run_h5, rf.spec, len(r) / 2)
        return _plot_density(rf, indices, r, m, tol, title, Path(path), max_pixels)


# ---------------------------------------------------------------------------
def plot_run(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    times: Sequence[float] | None = None,
    *,
    names: ChannelNames = DEFAULT_CHANNEL_NAMES,
    tol: float = DEFAULT_TOL,
    max_pixels: int = 240,
) -> dict:
    """Write the PNGs of one run into `out_dir` (default RUN_DIR/figures):

    - fragments.png  N_s(t) and X(t) (paper Eqs. 16-17, Fig. 9) and the number of fragments
    - energy.png     (a) E_kin, E_rot, E_pot, -W per channel and the closure E_kin + E_rot + E_pot - sum W
                     from the thermo; (b) power per channel smoothed with a 15 ns Gaussian (Fig. 10)
    - density.png    grain, contact and kinetic-energy (relative to the home aggregate) density on the
                     plane z = z_c through the collision axis x (Figs. 3-5): a row per quantity, a column
                     per time, one colour scale per row

    `times`: density-map times after the first frame [s]; default those of 0, 1, 2, 3 us within the
    run; each is drawn at its nearest frame, and one outside the run is a DustError (raised before
    anything is written). Frames are read one at a time. Figures are Figure objects on the Agg canvas
    (no pyplot). Returns {"files": {name: path}, "facts": numbers shown in the figures, SI units}."""
    run_h5 = resolve_run_file(run_dir)
    out = Path(out_dir) if out_dir is not None else run_h5.parent / "figures"
    with RunFile(run_h5) as rf:  # opened once, for the summary and every figure
        frame_times = rf.times
        if len(frame_times) == 0:  # check the user's input before the slow part
            raise DustError(f"{run_h5}: run.h5 holds no frame")
        indices = frame_indices(frame_times, times)
        summary = analyze_run(rf, names=names, tol=tol, series=True)  # streams every frame once
        series = summary["series"]
        files: dict[str, Path] = {}
        facts: dict = {"final_Ns": summary["final_Ns"], "final_X": summary["final_X"],
                       "max_Ns": float(np.nanmax(np.asarray(series["Ns"], dtype=float))),
                       "n_fragments_end": summary["n_fragments"], "final_time_s": summary["final_time"]}
        title = _run_label(run_h5, rf.spec, summary["N"])
        r, m = grain_constants(rf, None, None)
        files["fragments"] = _plot_fragments(series, title, out / "fragments.png")
        files["energy"], facts["energy"] = _plot_energy(rf, names, series, float(frame_times[0]), title,
                                                        out / "energy.png")
        files["density"], facts["density"] = _plot_density(rf, indices, r, m, tol, title,
                                                           out / "density.png", max_pixels)
    return {"files": files, "facts": facts}
