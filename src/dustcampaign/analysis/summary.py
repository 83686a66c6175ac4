"""Per-run summary from run.h5: fragments over time (X, N_s, N1, N2, outcome), energies and the
Table 1 balance with its closure error. Reads one run.h5, streaming frames; it must not parse dumps,
run the engine or write anything.

Where the channels are is configurable (`ChannelNames`); the defaults follow native/README.md and
liggghts_templates/contact_model.j2: thermo columns w_fn w_fs w_tr w_ts w_tt (cumulative work done, J)
and e_pot (stored elastic + adhesive energy, J), which LIGGGHTS prints for `v_w_fn` etc. (it drops
the v_ prefix); failing those, the per-grain columns of the same names in run.h5 (the dump's f_dust_energy[1..6])
summed over atoms.
"""

from __future__ import annotations

from collections.abc import Mapping
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..channels import POTENTIAL, WORK_CHANNELS
from ..errors import DustError
from ..io.runfile import RunFile, grain_mass
from .energy import (
    CHANNELS,
    energy_balance,
    relative_translational_energy,
    rotational_energy,
    translational_energy,
)
from .fragments import DEFAULT_TOL, fragment_labels, fragment_sizes, fragment_summary, outcome_class
from .mass_transfer import outcome_class as transfer_class
from .mass_transfer import target_fate

__all__ = ["ChannelNames", "DEFAULT_CHANNEL_NAMES", "channel_names_from_options", "grain_constants", "analyze_run"]


def _default_thermo() -> dict[str, str]:
    return {c.key: c.engine for c in WORK_CHANNELS}


@dataclass(frozen=True)
class ChannelNames:
    """Where analysis finds the channel work and the potential energy (thermo first, then per-atom)."""

    thermo: Mapping[str, str] = field(default_factory=_default_thermo)
    potential_thermo: str = POTENTIAL.engine
    per_atom: Mapping[str, str] = field(default_factory=_default_thermo)  # run.h5 names them as the thermo does
    potential_per_atom: str = POTENTIAL.engine

    def as_dict(self) -> dict:
        return {"thermo": dict(self.thermo), "potential_thermo": self.potential_thermo,
                "per_atom": dict(self.per_atom), "potential_per_atom": self.potential_per_atom}


DEFAULT_CHANNEL_NAMES = ChannelNames()


def channel_names_from_options(options: list[str] | tuple[str, ...]) -> ChannelNames:
    """ChannelNames with thermo names overridden by "CH=NAME" strings (CH in f_n..t_t or E_pot)."""
    thermo = _default_thermo()
    potential = DEFAULT_CHANNEL_NAMES.potential_thermo
    for opt in options:
        key, sep, value = opt.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not value or (key not in CHANNELS and key != "E_pot"):
            raise DustError(f"--channel {opt!r}: expected CH=NAME with CH one of {list(CHANNELS)} or E_pot")
        if key == "E_pot":
            potential = value
        else:
            thermo[key] = value
    return ChannelNames(thermo=thermo, potential_thermo=potential)


def _clean(obj):
    """NaN/inf -> None, numpy scalars -> Python, so the summary is strict JSON."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def grain_constants(rf: RunFile, radius: float | None, mass: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Each grain's radius and mass [m, kg] of a run file: `radius` and `mass` when given, else the file's
    columns, else the spec's material (grain_radius, density); DustError when neither has them."""
    n = len(rf.ids)
    r = rf.atoms("radius")
    m = rf.atoms("mass")
    spec = rf.spec
    mat = spec.get("material") if isinstance(spec.get("material"), Mapping) else {}
    if radius is not None:  # files of format 2 have no radius or mass: the spec's then
        r = np.full(n, float(radius))
    elif r is None and "grain_radius" in mat:
        r = np.full(n, float(mat["grain_radius"]))
    if mass is not None:
        m = np.full(n, float(mass))
    elif m is None and r is not None and "density" in mat:
        m = grain_mass(r, float(mat["density"]))
    if r is None or m is None:
        raise DustError(f"{rf.path}: no grain radius/mass: dump the 'radius' and 'mass' columns, or put "
                        "material.grain_radius and material.density in the spec")
    return np.asarray(r, dtype=np.float64), np.asarray(m, dtype=np.float64)


def _interp(t: np.ndarray, v: np.ndarray, at: np.ndarray | float) -> np.ndarray:
    ok = np.isfinite(v)
    return np.interp(at, t[ok], v[ok])


@dataclass
class _FrameSeries:
    """What the frames give, one value per frame: fragment counts and kinetic energies (`values`), the
    per-atom sums of the channels and of the potential energy (None where the dump lacks them), and the
    last frame's fragments: its summary, the grains' labels and the grains they are of (`order`)."""

    values: dict[str, np.ndarray]
    channels: dict[str, np.ndarray] | None
    potential: np.ndarray | None
    last_summary: dict
    last_labels: np.ndarray
    last_order: np.ndarray
    has_omegas: bool  # whether the last frame holds omega columns


@dataclass(frozen=True)
class _Source:
    """Where an energy series was found ("thermo" or "per_atom") and its values against time."""

    name: str
    times: np.ndarray
    values: object  # {channel: series} for the channels, one series for the potential


def _read_frames(rf: RunFile, r: np.ndarray, m: np.ndarray, n_agg: float, names: ChannelNames,
                 tol: float) -> _FrameSeries:
    """Stream the frames of `rf`: fragments (with the grains the deck deleted, below), energies, and the
    per-atom channel and potential sums where the dump has those columns."""
    home = rf.atoms("home")
    n_atoms, nf = len(rf.ids), len(rf.times)
    per_atom_cols = [names.per_atom[c] for c in CHANNELS]
    have_per_atom = all(c in rf.extra_names for c in per_atom_cols)
    have_pot_atom = names.potential_per_atom in rf.extra_names
    wanted = (per_atom_cols if have_per_atom else []) + ([names.potential_per_atom] if have_pot_atom else [])
    s = {k: np.full(nf, np.nan) for k in ("N1", "N2", "X", "Ns", "n_fragments", "E_kin", "E_rot", "E_kin_rel")}
    s_ch = {c: np.full(nf, np.nan) for c in CHANNELS}
    s_pot = np.full(nf, np.nan)
    # every grain is in the first frame; one missing later was deleted by the deck with its fragment,
    # which had left for good (analysis.departure): the fragment keeps its size and the state of the
    # last frame that held it, and its grains, all gone after the same frame, are found again as a
    # fragment from their positions there
    velocities = np.full((n_atoms, 3), np.nan)
    omegas = np.full((n_atoms, 3), np.nan)
    per_atom = {col: np.full(n_atoms, np.nan) for col in wanted}
    left_labels = np.empty(0, dtype=np.int64)  # of the grains that left, in the order of `gone`
    gone = np.empty(0, dtype=np.int64)
    previous = None
    for fr in rf.frames(extra=wanted):
        i, ok = fr.index, fr.present
        _check_presence(rf, fr, previous)
        if previous is not None and np.any(previous.present & ~ok):
            now_gone = np.flatnonzero(previous.present & ~ok)
            found = fragment_labels(previous.positions[now_gone], r[now_gone], tol)
            left_labels = np.concatenate([left_labels, left_labels.max(initial=-1) + 1 + found])
            gone = np.concatenate([gone, now_gone])
        if fr.velocities is not None:
            velocities[ok] = fr.velocities[ok]
        if fr.omegas is not None:
            omegas[ok] = fr.omegas[ok]
        labels = fragment_labels(fr.positions[ok], r[ok], tol)
        if gone.size:  # the fragments that left, after those present
            labels = np.concatenate([labels, labels.max(initial=-1) + 1 + left_labels])
        summ = fragment_summary(labels, n_agg)
        for k in ("N1", "N2", "X", "Ns", "n_fragments"):
            s[k][i] = summ[k]
        if fr.velocities is not None:
            s["E_kin"][i] = translational_energy(velocities, m).sum()
            if home is not None:
                s["E_kin_rel"][i] = relative_translational_energy(velocities, m, home).sum()
        s["E_rot"][i] = rotational_energy(omegas, m, r).sum() if fr.omegas is not None else 0.0
        for col in wanted:  # per-atom energies, the departed grains' from their last frame
            per_atom[col][ok] = fr.extra[col][ok]
        if have_per_atom:
            for c, col in zip(CHANNELS, per_atom_cols, strict=True):
                s_ch[c][i] = np.nansum(per_atom[col])
        if have_pot_atom:
            s_pot[i] = np.nansum(per_atom[names.potential_per_atom])
        last = (summ, labels, np.concatenate([np.flatnonzero(ok), gone]))
        previous = fr
    return _FrameSeries(values=s, channels=s_ch if have_per_atom else None, potential=s_pot if have_pot_atom else None,
                        last_summary=last[0], last_labels=last[1], last_order=last[2],
                        has_omegas=fr.omegas is not None)


def _check_presence(rf: RunFile, frame, previous) -> None:
    """Every grain is in the first frame, and none comes back once gone."""
    ok = frame.present
    if frame.index == 0 and not ok.all():
        raise DustError(f"{rf.path}: the first frame lacks {int((~ok).sum())} of the run's atoms")
    if previous is not None and np.any(ok & ~previous.present):
        raise DustError(f"{rf.path}: frame {frame.index} holds atoms that an earlier frame lacked")


def _energy_sources(rf: RunFile, names: ChannelNames, frames: _FrameSeries,
                    notes: list[str]) -> tuple[_Source | None, _Source | None]:
    """The channels' and the potential energy's series: from the thermo output first, else the per-atom
    sums of the frames; None (with a note) where neither has them."""
    thermo = rf.thermo()
    lower = {k.lower(): k for k in thermo}
    t_th = None
    if "step" in lower:
        t_th = thermo[lower["step"]] * rf.dt
    elif "time" in lower:
        t_th = thermo[lower["time"]]
    has_thermo = t_th is not None and len(t_th) > 0
    channels = potential = None
    if has_thermo and all(names.thermo[c] in thermo for c in CHANNELS):
        channels = _Source("thermo", t_th, {c: thermo[names.thermo[c]] for c in CHANNELS})
    elif frames.channels is not None:
        channels = _Source("per_atom", rf.times, frames.channels)
    else:
        notes.append(f"no energy channels found (thermo {sorted(names.thermo.values())} or per-atom "
                     f"{[names.per_atom[c] for c in CHANNELS]}); table1 channels and closure are None")
    if has_thermo and names.potential_thermo in thermo:
        potential = _Source("thermo", t_th, thermo[names.potential_thermo])
    elif frames.potential is not None:
        potential = _Source("per_atom", rf.times, frames.potential)
    else:
        notes.append(f"no stored potential energy found (thermo {names.potential_thermo!r} or per-atom "
                     f"{names.potential_per_atom!r}); E_pot taken as 0 in the closure")
    return channels, potential


def _table1(times: np.ndarray, values: dict[str, np.ndarray], channels: _Source | None, potential: _Source | None,
            time: float, notes: list[str]) -> tuple[dict, float | None]:
    """Table 1's balance `time` after the first frame (the last frame's if the run is shorter, with a
    note), and the largest relative closure error over the run (None without the channels)."""
    t0 = float(times[0])
    t_eval = t0 + float(time)
    if t_eval > times[-1]:
        notes.append(f"run ends {times[-1] - t0:.4g} s after its first frame, before the requested "
                     f"{time:.4g} s; table1 is evaluated at the last frame")
        t_eval = float(times[-1])

    def channels_at(t):
        return {c: _interp(channels.times, channels.values[c], t) for c in CHANNELS}

    def pot_at(t):
        if potential is None:
            return np.zeros_like(np.asarray(t, dtype=float))
        return _interp(potential.times, potential.values, t)

    e_kin_t = float(np.interp(t_eval, times, values["E_kin"]))
    e_rot_t = float(np.interp(t_eval, times, values["E_rot"]))
    e_kin0, e_rot0 = float(values["E_kin"][0]), float(values["E_rot"][0])
    closure_max = None
    if channels is not None:
        c0 = channels_at(t0)
        e0 = e_kin0 + e_rot0 + float(pot_at(t0)) - sum(float(v) for v in c0.values())  # E_diss = -sum W
        table1 = energy_balance({c: float(v) for c, v in channels_at(t_eval).items()}, e_kin_t, e_rot_t,
                                float(pot_at(t_eval)), e0, collision_energy=e_kin0 + e_rot0)
        total = values["E_kin"] + values["E_rot"] + pot_at(times) - sum(channels_at(times).values())
        closure_max = float(np.nanmax(np.abs((total - e0) / e0)))
    else:
        table1 = {c: None for c in CHANNELS}
        table1.update({"sum": None, "E": e_kin0 + e_rot0, "E0": None, "E_kin": e_kin_t, "E_rot": e_rot_t,
                       "E_pot": float(pot_at(t_eval)) if potential is not None else None, "E_diss": None,
                       "E_fin": None, "closure_error": None})
    table1["time"] = t_eval - t0
    return table1, closure_max


def _outcome(frames: _FrameSeries, m: np.ndarray, home: np.ndarray | None, n_per_aggregate: float | None,
             notes: list[str]):
    """The outcome class of the last frame (by the two largest fragments' masses) and the target's fate
    (analysis.mass_transfer; None, with a note, without home aggregates)."""
    labels, order = frames.last_labels, frames.last_order  # order: the grains the labels are of
    mass_sizes = fragment_sizes(labels, m[order])
    agg_mass = float(m.sum()) / 2.0 if n_per_aggregate is None else float(n_per_aggregate * m.mean())
    outcome = outcome_class(float(mass_sizes[0]) if len(mass_sizes) else 0.0,
                            float(mass_sizes[1]) if len(mass_sizes) > 1 else 0.0, agg_mass)
    fate = target_fate(labels, home[order], m[order]) if home is not None else None
    if fate is None:
        notes.append("no home aggregates in run.h5: target_fate and outcome_class are None")
    return outcome, fate


def _opened(run: str | Path | RunFile) -> AbstractContextManager[RunFile]:
    """`run` itself when it is an open RunFile (whoever opened it closes it), else its path opened here and
    closed after."""
    return nullcontext(run) if isinstance(run, RunFile) else RunFile(run)


def analyze_run(
    run_h5_path: str | Path | RunFile,
    time: float = 2e-6,
    *,
    names: ChannelNames = DEFAULT_CHANNEL_NAMES,
    n_per_aggregate: float | None = None,
    tol: float = DEFAULT_TOL,
    radius: float | None = None,
    mass: float | None = None,
    series: bool = False,
) -> dict:
    """Summarise one run. `time` is the Table 1 time after the first frame [s] (clamped to the run's
    end, with a note). N defaults to (atoms in the first frame) / 2. Values are SI (J, s); quantities
    that the file cannot provide are None, and `notes` says why. `run_h5_path` may be a RunFile already
    open (plots.plot_run's), which is read and left open."""
    notes: list[str] = []
    with _opened(run_h5_path) as rf:
        r, m = grain_constants(rf, radius, mass)
        n_atoms = len(rf.ids)
        n_agg = float(n_per_aggregate) if n_per_aggregate is not None else n_atoms / 2.0
        times = rf.times
        if len(times) == 0:
            raise DustError(f"{rf.path}: run.h5 holds no frame")
        frames = _read_frames(rf, r, m, n_agg, names, tol)
        if not frames.has_omegas:
            notes.append("no omega columns in the dump: E_rot taken as 0")
        channels, potential = _energy_sources(rf, names, frames, notes)
        table1, closure_max = _table1(times, frames.values, channels, potential, time, notes)
        outcome, fate = _outcome(frames, m, rf.atoms("home"), n_per_aggregate, notes)
        summ, t0 = frames.last_summary, float(times[0])
        out = {
            "run": str(rf.path),
            "n_frames": len(times),
            "n_atoms": n_atoms,
            "N": int(n_agg) if float(n_agg).is_integer() else n_agg,  # grains per aggregate: a count where it is one
            "contact_tol": tol,
            "final_time": float(times[-1] - t0),
            "final_X": float(summ["X"]),
            "final_Ns": float(summ["Ns"]),
            "N1": int(summ["N1"]),
            "N2": int(summ["N2"]),
            "n_fragments": int(summ["n_fragments"]),
            "outcome": outcome,
            "outcome_class": transfer_class(fate) if fate is not None else None,
            "target_fate": fate.as_dict() if fate is not None else None,
            "size_distribution": summ["size_distribution"],
            "closure_error": table1["closure_error"],
            "closure_error_max": closure_max,
            "table1": table1,
            "channel_source": channels.name if channels is not None else None,
            "potential_source": potential.name if potential is not None else None,
            "channel_names": names.as_dict(),
            "notes": notes,
        }
        if series:
            out["series"] = {"time": (times - t0).tolist(), **{k: v.tolist() for k, v in frames.values.items()}}
    return _clean(out)
