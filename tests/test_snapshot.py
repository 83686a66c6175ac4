"""`campaign snapshot`: panels of a synthetic run.h5 (two planar grids of grains whose speeds are known),
the nearest frame for each time, colours that follow the speed pixel for pixel, the matplotlib fallback
when OVITO is absent, OVITO's spheres when it is installed, the GIF movie, Fig. 2 and the user errors."""

from __future__ import annotations

import shutil
import sys

import matplotlib
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from PIL import Image

from dustcampaign.cli import main
from dustcampaign.errors import DustError
from dustcampaign.io.runfile import RunFile, write_run
from dustcampaign.report import figs2_5, snapshot, snapshot_render, snapshot_scene
from dustcampaign.report.plots import new_figure
from dustcampaign.testing import MASS, R, write_binary_dump, write_log

COLUMNS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius", "mass"]
SPEC = {"material": {"grain_radius": R, "density": 2000.0}, "n_grains": 20, "velocity": 4.0, "damping_ratio": 1.0,
        "orientation_seed": 0}
DT, EVERY, N_FRAMES = 5e-11, 2000, 6  # frames every 1e-7 s, 0 to 5e-7 s
SPEEDS = np.linspace(0.0, 4.0, 40)  # grain i moves at SPEEDS[i] m/s along x in every frame


def _grid(x0: float) -> np.ndarray:
    """5 x 4 touching grains in the x-z plane (y = 0), the lower left one at (x0, 0, 0)."""
    i, k = np.meshgrid(np.arange(5), np.arange(4), indexing="ij")
    return np.column_stack([x0 + 2 * R * i.ravel(), np.zeros(i.size), 2 * R * k.ravel()])


def _positions(frame: int) -> np.ndarray:
    """Aggregate 0 at rest on the left, aggregate 1 drifting right by R per frame; in the last frame
    its last grain has flown off upwards (three fragments: 20, 19 and 1 grains)."""
    x = np.vstack([_grid(-10 * R), _grid(2 * R)])
    x[20:, 0] += frame * R
    if frame == N_FRAMES - 1:
        x[39, 2] += 12 * R
    return x


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    work = tmp_path_factory.mktemp("snap")
    ids = np.arange(1, 41)
    frames = []
    for k in range(N_FRAMES):
        v = np.zeros((40, 3))
        v[:, 0] = SPEEDS
        frames.append((k * EVERY, np.column_stack([ids, np.ones(40), _positions(k), v, np.full(40, R),
                                                   np.full(40, MASS)])))
    return _write_run(work, frames, SPEC, "synthetic")


def _write_run(work, frames, spec, name):
    """RUN/run.h5 of the dump frames [(step, rows of COLUMNS)], with a thermo and the home labels."""
    dump = write_binary_dump(work / "dump.bin", frames)
    steps = np.arange(0, (N_FRAMES - 1) * EVERY + 1, 200, dtype=float)
    log = write_log(work / "log.liggghts", "dump.bin", COLUMNS, {"Step": steps, "e_kin": np.ones_like(steps)}, DT)
    run = work / "runs" / name
    write_run(run / "run.h5", dump, log, spec, {"code": "test"}, np.repeat([0, 1], 20))
    return run


def _shots(run_dir, times, color="speed"):
    with RunFile(run_dir / "run.h5") as rf:
        r = rf.atoms("radius")
        shots = [snapshot_scene.load_shot(rf, i, w, r, rf.atoms("home"), 0.0)
                 for w, i in snapshot_scene.select_frames(rf.times, times)]
    key = snapshot_scene.make_key(shots, color)
    return shots, key, snapshot_scene.make_view(shots, shots[0], None)


def _not_blank(path, min_colours=20):
    """A PNG with drawn content: many pixels far from white, many distinct colours."""
    a = np.asarray(Image.open(path).convert("RGB")).astype(int)
    dark = (a.sum(axis=2) < 600).mean()
    colours = len(np.unique(a.reshape(-1, 3), axis=0))
    assert dark > 0.02 and colours >= min_colours, (path, dark, colours)
    return a


def test_nearest_frame_and_its_time():
    t = np.array([0.0, 1e-7, 2e-7, 3e-7, 4e-7, 5e-7]) + 3e-6  # times after the first frame count
    got = snapshot_scene.select_frames(t, [0.0, 0.26e-6, 0.24e-6, 0.149e-6, 5.4e-7])
    assert [i for _, i in got] == [0, 3, 2, 1, 5]
    rng = np.random.default_rng(1)
    wanted = rng.uniform(0, 5e-7, 50)
    assert [i for _, i in snapshot_scene.select_frames(t, wanted)] == [int(np.argmin(np.abs(t - 3e-6 - w))) for w in wanted]
    for bad in ([-1e-7], [6e-7], [5e-5]):
        with pytest.raises(DustError, match="outside the run"):
            snapshot_scene.select_frames(t, bad)
    # Fig. 2's times in the run, and its end
    assert snapshot_scene.default_times(t) == [0.0, pytest.approx(5e-7)]
    assert snapshot_scene.default_times(np.arange(0, 60.05e-6, 0.1e-6)) == pytest.approx([0, 2e-6, 4e-6, 1e-5, 5e-5, 6e-5])


def test_panels_say_the_frame_time(run_dir, tmp_path):
    res = snapshot.snapshot_run(run_dir, tmp_path / "out", times=[0.0, 2.4e-7, 5e-7], renderer="matplotlib")
    assert [(p["index"], round(p["time"] * 1e9)) for p in res["panels"]] == [(0, 0), (2, 200), (5, 500)]
    names = sorted(p.name for p in (tmp_path / "out").glob("*.png"))
    assert names == ["snapshot_00_0.000us.png", "snapshot_01_0.200us.png", "snapshot_02_0.500us.png", "snapshots.png"]
    for p in res["panels"]:
        _not_blank(p["path"])
    _not_blank(res["row"])
    assert res["renderer"] == "matplotlib" and res["note"] is None
    assert not list((tmp_path / "out").glob(".*"))


def test_speed_colours_pixel_for_pixel(run_dir):
    """Each grain's centre pixel in the fallback's slab has the colour map's colour of its speed."""
    shots, key, view = _shots(run_dir, [0.0])
    top = np.percentile(SPEEDS, 99)
    assert key.norm.vmin == 0 and key.norm.vmax == pytest.approx(top) and key.clipped
    cmap = matplotlib.colormaps[snapshot_scene.SPEED_CMAP]
    expected = cmap(np.clip(SPEEDS / top, 0, 1))
    np.testing.assert_allclose(snapshot_scene.grain_colors(shots[0], key), expected)
    fig = new_figure(6, 4)
    ax = fig.subplots()
    snapshot_render.draw_shot(ax, shots[0], key, view, "matplotlib")
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    labels = [(text.get_bbox_patch() or text).get_window_extent() for text in ax.texts]  # time, slab width
    checked = 0
    for x, rgba in zip(shots[0].positions * 1e6, expected, strict=True):
        px, py = ax.transData.transform((x[0], x[2]))
        if any(label.contains(px, py) for label in labels):
            continue  # under a label
        pixel = image[image.shape[0] - int(round(py)), int(round(px))]
        np.testing.assert_allclose(pixel, rgba[:3], atol=0.02)
        checked += 1
    assert checked >= 35


def test_home_and_fragment_colours(run_dir):
    shots, key, _ = _shots(run_dir, [0.0, 5e-7], "home")
    colours = snapshot_scene.grain_colors(shots[1], key)
    assert len(np.unique(colours[:20], axis=0)) == 1 and len(np.unique(colours[20:], axis=0)) == 1
    assert not np.allclose(colours[0], colours[20])
    shots, key, _ = _shots(run_dir, [0.0, 5e-7], "fragment")
    assert np.bincount(shots[0].labels).tolist() == [20, 20]
    assert np.bincount(shots[1].labels).tolist() == [20, 19, 1]
    colours = snapshot_scene.grain_colors(shots[1], key)
    assert {tuple(c) for c in colours[:20]} == {matplotlib.colors.to_rgba(snapshot_scene.PALETTE[0])}
    assert {tuple(c) for c in colours[20:39]} == {matplotlib.colors.to_rgba(snapshot_scene.PALETTE[1])}
    assert tuple(colours[39]) == matplotlib.colors.to_rgba(snapshot_scene.PALETTE[2])
    assert [label for label, _ in key.entries] == ["largest fragment", "2nd fragment", "3rd fragment"]


def test_fallback_when_ovito_is_absent(run_dir, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ovito", None)  # `import ovito` raises ImportError
    assert not snapshot_render.ovito_available()
    used, note = snapshot_render.resolve_renderer("auto")
    assert used == "matplotlib" and "OVITO is not available" in note and "dustcampaign[snapshot]" in note
    with pytest.raises(DustError, match="OVITO is not available"):
        snapshot_render.resolve_renderer("ovito")
    result = CliRunner().invoke(main, ["snapshot", str(run_dir), "-o", str(tmp_path / "o"), "--times", "3e-7"])
    assert result.exit_code == 0, result.output
    assert "warning: OVITO is not available" in result.output and "renderer matplotlib" in result.output
    assert "t = 0.3 us: frame 3 at 0.3 us" in result.output
    assert [p.name for p in (tmp_path / "o").iterdir()] == ["snapshot_00_0.300us.png"]
    result = CliRunner().invoke(main, ["snapshot", str(run_dir), "--renderer", "ovito", "-o", str(tmp_path / "p")])
    assert result.exit_code == 2 and "pip install" in result.output and not (tmp_path / "p").exists()


def test_ovito_renders_spheres(run_dir, tmp_path):
    pytest.importorskip("ovito")
    shots, key, view = _shots(run_dir, [0.0])
    image = snapshot_render.ovito_image(shots[0], snapshot_scene.grain_colors(shots[0], key), view, 400, quality=False)
    h, w = image.shape[:2]
    assert max(h, w) == 400 and image[0, 0, 3] == 0  # transparent background
    x0, x1, z0, z1 = view.extent
    for x, rgba in zip(shots[0].positions, snapshot_scene.grain_colors(shots[0], key), strict=True):
        col, row = int((x[0] - x0) / (x1 - x0) * w), int((z1 - x[2]) / (z1 - z0) * h)
        pixel = image[row, col]
        assert pixel[3] == 255  # a sphere at each grain
        assert np.argmax(pixel[:3]) == np.argmax(rgba[:3]) or np.ptp(rgba[:3]) < 0.25  # its hue, shaded
    res = snapshot.snapshot_run(run_dir, tmp_path / "ov", times=[5e-7], renderer="ovito")
    assert res["renderer"] == "ovito" and len(res["panels"]) == 1 and res["row"] is None
    _not_blank(res["panels"][0]["path"])


def test_movie_gif_and_mp4_without_ffmpeg(run_dir, tmp_path, monkeypatch):
    res = snapshot.snapshot_run(run_dir, tmp_path / "m", times=[0.0], renderer="matplotlib", movie=tmp_path / "c.gif",
                                row=False)
    with Image.open(res["movie"]) as gif:
        assert gif.n_frames == N_FRAMES and gif.size[0] > 300
    assert res["row"] is None
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(DustError, match="needs ffmpeg"):
        snapshot.snapshot_run(run_dir, tmp_path / "n", renderer="matplotlib", movie=tmp_path / "c.mp4")
    assert not (tmp_path / "n").exists()


def test_user_errors(run_dir, tmp_path):
    runner = CliRunner()
    for args, message in ((["snapshot", str(tmp_path / "none")], "no such directory"),
                          (["snapshot", str(tmp_path)], "no such file"),
                          (["snapshot", str(run_dir), "--times", "0,1e-5"], "outside the run"),
                          (["snapshot", str(run_dir), "--movie", str(tmp_path / "m.avi")], ".gif")):
        result = runner.invoke(main, args)
        assert result.exit_code == 2, (args, result.output)
        assert message in result.output and len(result.output.strip().splitlines()) == 1, result.output


def test_figure2_picks_the_papers_or_table1_set(run_dir, tmp_path, monkeypatch):
    rows = [("a", 400, 10.0, 1.0, 0), ("b", 1250, 20.0, 0.5, 0), ("c", 1250, 20.0, 1.0, 3), ("d", 1250, 20.0, 1.0, 1)]
    table = pd.DataFrame(rows, columns=["run_id", "n_grains", "velocity", "damping_ratio", "orientation_seed"])
    run_dirs = {r: run_dir / ".." / ".." / "runs" / run_dir.name for r in table["run_id"]}
    run_dirs["d"] = run_dir  # the Table 1 set at A = A_orig, lowest orientation seed
    drawn = []
    real = snapshot.snapshot_run
    monkeypatch.setattr(figs2_5, "snapshot_run", lambda d, *a, **k: drawn.append(d) or real(d, *a, **k))
    path = figs2_5.figure2(table, run_dirs, tmp_path / "fig2.png", renderer="matplotlib")
    assert path == tmp_path / "fig2.png" and drawn == [run_dir]
    rows.append(("e", 3750, 10.0, 1.0, 5))  # the paper's own Fig. 2 collision wins
    run_dirs["e"] = run_dir / "."
    monkeypatch.setattr(figs2_5, "snapshot_run", lambda d, out, **k: drawn.append(d) or real(d, out, times=[0.0], **k))
    figs2_5.figure2(pd.DataFrame(rows, columns=table.columns), run_dirs, tmp_path / "fig2.png", renderer="matplotlib")
    assert drawn[-1] == run_dir / "."
    _not_blank(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig2.png"]
    assert figs2_5.figure2(table[table.n_grains == 400], run_dirs, tmp_path / "x.png") is None


def test_a_second_call_leaves_only_its_own_panels(run_dir, tmp_path):
    snapshot.snapshot_run(run_dir, tmp_path / "out", times=[0.0, 2.4e-7, 5e-7], renderer="matplotlib")
    (tmp_path / "out" / "notes.txt").write_text("mine")
    snapshot.snapshot_run(run_dir, tmp_path / "out", times=[1e-7], renderer="matplotlib")
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["notes.txt", "snapshot_00_0.100us.png",
                                                                     "snapshots.png"]


def test_a_failed_run_is_called_failed_not_damaged(tmp_path):
    from dustcampaign.io.atomic import write_json_atomic
    from dustcampaign.store.store import Store
    from dustcampaign.testing import VERSIONS, run_spec

    store = Store(tmp_path / "store")
    store.create()
    spec = run_spec()
    run_id = spec.run_id(VERSIONS)
    scratch = store.scratch_dir(run_id)
    write_json_atomic(scratch / "spec.json", {"run_id": run_id, "spec": spec.model_dump(mode="json"), "versions": VERSIONS})
    write_json_atomic(scratch / "failure.json", {"run_id": run_id, "exit_code": 1, "log_tail": [],
                                                 "message": "engine exited with code 1: ERROR: Lost atoms"})
    store.commit(scratch, run_id)
    for command in ("snapshot", "plot", "analyze"):
        result = CliRunner().invoke(main, [command, str(store.run_dir(run_id))])
        assert result.exit_code == 2
        assert result.output == (f"error: {store.run_dir(run_id)}: a failed run, with no run.h5 (engine exited with "
                                 "code 1: ERROR: Lost atoms); `campaign run SWEEP --retry-failed` runs it again\n")


OFF_CENTRE_SPEC = {**SPEC, "material": {**SPEC["material"], "name": "ice"}, "impact_parameter": 0.5}
OFFSET = 8 * R  # the projectile's offset along +y


@pytest.fixture(scope="module")
def off_centre_dir(tmp_path_factory):
    """The run of run_dir with aggregate 1 offset by OFFSET along +y (as assembly.scene offsets the
    projectile) and an impact parameter in its spec; in its last frame two grains of aggregate 1 are
    gone (removed as departed) and one has flown 100 R up along y (outside the picture)."""
    work = tmp_path_factory.mktemp("offcentre")
    ids = np.arange(1, 41)
    frames = []
    for k in range(N_FRAMES):
        x = _positions(k)
        x[39] = _positions(k - 1 if k else 0)[39]  # not the fixture's flight along z
        x[20:, 1] += OFFSET
        keep = np.ones(40, bool)
        if k == N_FRAMES - 1:
            x[37, 1] += 100 * R
            keep[[38, 39]] = False
        v = np.zeros((40, 3))
        frames.append((k * EVERY, np.column_stack([ids, np.ones(40), x, v, np.full(40, R), np.full(40, MASS)])[keep]))
    return _write_run(work, frames, OFF_CENTRE_SPEC, "offcentre")


def test_an_off_centre_collision_shows_its_offset(off_centre_dir):
    """Seen along z with y up, the projectile's grains lie OFFSET above the target's, and each drawn
    grain's centre pixel has its aggregate's colour; the title names the material and b."""
    with RunFile(off_centre_dir / "run.h5") as rf:
        assert snapshot_scene.view_axis(rf.spec) == snapshot_scene.OFF_CENTRE
        title = snapshot._describe(rf)
    assert "ice" in title and "impact parameter b = 0.5" in title
    with RunFile(off_centre_dir / "run.h5") as rf:
        shot = snapshot_scene.load_shot(rf, 0, 0.0, rf.atoms("radius"), rf.atoms("home"), 0.0)
    key = snapshot_scene.make_key([shot], "home")
    view = snapshot_scene.make_view([shot], shot, 8 * R, snapshot_scene.OFF_CENTRE)  # a slab holding every grain
    assert view.vertical == 1 and view.depth == 2
    fig = new_figure(6, 5)
    ax = fig.subplots()
    snapshot_render.draw_shot(ax, shot, key, view, "matplotlib")
    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3] / 255.0
    labels = [(text.get_bbox_patch() or text).get_window_extent() for text in ax.texts]
    colours = snapshot_scene.grain_colors(shot, key)
    checked = 0
    for x, rgba in zip(shot.positions * 1e6, colours, strict=True):
        px, py = ax.transData.transform((x[0], x[1]))  # x right, y up
        if any(label.contains(px, py) for label in labels):
            continue
        np.testing.assert_allclose(image[image.shape[0] - int(round(py)), int(round(px))], rgba[:3], atol=0.02)
        checked += 1
    assert checked >= 30
    assert np.mean(shot.positions[shot.home == 1, 1]) - np.mean(shot.positions[shot.home == 0, 1]) == pytest.approx(OFFSET)


def test_each_panel_counts_the_grains_it_does_not_show(off_centre_dir):
    with RunFile(off_centre_dir / "run.h5") as rf:
        r, home = rf.atoms("radius"), rf.atoms("home")
        shots = [snapshot_scene.load_shot(rf, i, w, r, home, 0.0) for w, i in snapshot_scene.select_frames(rf.times, [0.0, 5e-7])]
    view = snapshot_scene.make_view(shots, shots[0], None, snapshot_scene.OFF_CENTRE)
    assert [s.removed for s in shots] == [0, 2]
    assert snapshot_scene.hidden_grains(shots[0], view) == ""
    assert snapshot_scene.hidden_grains(shots[1], view) == "not shown: 2 grains removed as departed, 1 grain outside the picture"


def test_the_row_keeps_title_letters_legend_and_labels_apart(off_centre_dir, tmp_path, monkeypatch):
    """The `home` strip of three panels: the title overlaps no panel's letter, the legend no axis label."""
    drawn = []
    real = snapshot.save_figure
    monkeypatch.setattr(snapshot, "save_figure", lambda fig, path: drawn.append(fig) or real(fig, path))
    snapshot.snapshot_run(off_centre_dir, tmp_path / "row", times=[0.0, 2e-7, 5e-7], color="home",
                          renderer="matplotlib", panels=False)
    fig = drawn[-1]
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    legend = fig.legends[0].get_window_extent(renderer)
    axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(axes) == 3
    assert [ax.texts[-1].get_text()[:3] for ax in axes] == ["(a)", "(b)", "(c)"]  # letters with the times
    for ax in axes:
        assert not title.overlaps(ax.get_window_extent(renderer))
        for text in (*ax.texts, ax.xaxis.label, ax.yaxis.label):
            if text.get_text():
                box = text.get_window_extent(renderer)
                assert not title.overlaps(box) and not legend.overlaps(box), text.get_text()
    assert axes[0].get_ylabel().startswith("y [µm]")
    assert "not shown: 2 grains removed as departed" in axes[2].get_xlabel()
    assert "ice" in fig._suptitle.get_text() and "b = 0.5" in fig._suptitle.get_text()
