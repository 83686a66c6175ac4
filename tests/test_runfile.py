"""run.h5: layout, atomic writes (no half file), byte-identical re-parse, streaming reader; analyze_run
and `campaign analyze --json` on a synthetic run whose energy balance closes by construction."""

from __future__ import annotations

import json
import time

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from dustcampaign.analysis.summary import ChannelNames, analyze_run, channel_names_from_options
from dustcampaign.cli import main
from dustcampaign.errors import DustError
from dustcampaign.io.runfile import RunFile, iter_frames, write_run
from dustcampaign.testing import MASS, R, two_clusters, write_binary_dump, write_log

COLS = ["id", "type", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz", "radius", "mass",
        "f_dust_energy[1]", "f_dust_energy[2]", "f_dust_energy[3]", "f_dust_energy[4]", "f_dust_energy[5]",
        "f_dust_energy[6]"]
DT = 5e-11
N = 40
CHANNEL_NAMES = ["e_pot", "w_fn", "w_fs", "w_tr", "w_ts", "w_tt"]  # f_dust_energy[6], [1..5], sorted
V0 = 10.0


def _scene(tmp_path, n_frames=11, every=4000, with_thermo_channels=True):
    """Two clusters approaching at V0; their speed decays as exp(-t/tau) and the lost kinetic energy
    goes 60/40 into f_n and f_s, so the balance closes exactly; 'fragments' after 1 us."""
    x0, home = two_clusters(N, seed=11)
    n = len(x0)
    ids = np.arange(1, n + 1)
    sign = np.where(home == 0, 1.0, -1.0)
    tau = 1e-6
    e0 = 0.5 * MASS * n * (V0 / 2) ** 2
    frames, th = [], {k: [] for k in ("Step", "KinEng", "w_fn", "w_fs", "w_tr", "w_ts", "w_tt", "e_pot")}
    rng = np.random.default_rng(0)
    for k in range(n_frames):
        step = k * every
        t = step * DT
        speed = V0 / 2 * np.exp(-t / tau)
        v = np.zeros((n, 3))
        v[:, 0] = sign * speed
        x = x0.copy()
        if t > 1e-6:  # scatter one cluster into single grains
            x[home == 1] += rng.normal(scale=5 * R, size=(int((home == 1).sum()), 3))
        ke = 0.5 * MASS * n * speed**2
        lost = e0 - ke
        per_atom = np.column_stack([np.full(n, -0.6 * lost / n), np.full(n, -0.4 * lost / n),
                                    np.zeros((n, 4))])
        data = np.column_stack([ids, np.ones(n), x, v, np.zeros((n, 3)), np.full(n, R), np.full(n, MASS), per_atom])
        perm = rng.permutation(n)
        frames.append((step, data[perm]))
        for key, val in (("Step", step), ("KinEng", ke), ("w_fn", -0.6 * lost), ("w_fs", -0.4 * lost),
                         ("w_tr", 0.0), ("w_ts", 0.0), ("w_tt", 0.0), ("e_pot", 0.0)):
            th[key].append(val)
    if not with_thermo_channels:
        th = {k: th[k] for k in ("Step", "KinEng")}
    dump = write_binary_dump(tmp_path / "dump.bin", frames, nchunks=2)
    log = write_log(tmp_path / "log.liggghts", "dump.bin", COLS, {k: np.array(v) for k, v in th.items()}, DT)
    return dump, log, home, e0


SPEC = {"material": {"grain_radius": R, "density": 2000.0}, "n_grains": N, "velocity": V0}
VERSIONS = {"liggghts": "3.8.0", "dustcampaign": "0.1.0"}


def test_layout_and_stream(tmp_path):
    dump, log, home, _ = _scene(tmp_path)
    out = write_run(tmp_path / "run" / "run.h5", dump, log, SPEC, VERSIONS, home)
    with h5py.File(out) as h5:
        assert h5["frames/positions"].shape == (11, 2 * N, 3)
        assert h5["frames/positions"].chunks == (1, 2 * N, 3)
        assert sorted(h5["frames/extra"]) == CHANNEL_NAMES  # by channel: w_fn ... e_pot, not f_dust_energy[k]
        assert [h5[f"frames/extra/{name}"].attrs["dump_column"] for name in CHANNEL_NAMES] == \
            [f"f_dust_energy[{k}]" for k in (6, 1, 2, 3, 4, 5)]
        assert h5.attrs["format"] == "dustcampaign-run"
    with RunFile(out) as rf:
        assert rf.spec == SPEC and rf.versions == VERSIONS
        assert rf.columns == COLS and rf.dt == DT
        np.testing.assert_array_equal(rf.ids, np.arange(1, 2 * N + 1))
        np.testing.assert_array_equal(rf.atoms("home"), home)
        np.testing.assert_allclose(rf.times, np.arange(11) * 4000 * DT)
        assert rf.thermo()["w_fn"].shape == (11,)
    frames = iter_frames(out)
    first = next(frames)
    assert first.positions.shape == (2 * N, 3) and first.ids.tolist() == list(range(1, 2 * N + 1))
    assert set(first.extra) == set(CHANNEL_NAMES)
    assert sum(1 for _ in frames) == 10


def test_second_parse_is_byte_identical(tmp_path):
    dump, log, home, _ = _scene(tmp_path)
    a = write_run(tmp_path / "a" / "run.h5", dump, log, SPEC, VERSIONS, home)
    time.sleep(1.1)  # HDF5 timestamps have one-second resolution
    b = write_run(tmp_path / "b" / "run.h5", dump, log, SPEC, VERSIONS, home)
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize("cut", [10, 700])
def test_truncated_dump_leaves_no_run_file(tmp_path, cut):
    dump, log, home, _ = _scene(tmp_path)
    raw = dump.read_bytes()
    dump.write_bytes(raw[:-cut])
    run_dir = tmp_path / "run"
    with pytest.raises(DustError, match=r"dump\.bin.*frame 10"):
        write_run(run_dir / "run.h5", dump, log, SPEC, VERSIONS, home)
    assert not run_dir.exists() or list(run_dir.iterdir()) == []  # neither run.h5 nor a temporary file


def test_error_while_writing_removes_the_temporary_file(tmp_path):
    x, home = two_clusters(5, seed=1)
    n = len(x)
    good = np.column_stack([np.arange(1, n + 1), x])
    dup = good.copy()
    dup[1, 0] = 1  # duplicate atom id in frame 2: found only when the frame is parsed
    dump = write_binary_dump(tmp_path / "d.bin", [(0, good), (10, good), (20, dup), (30, good)])
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    with pytest.raises(DustError, match=r"d\.bin: frame 2 has duplicate atom ids"):
        write_run(run_dir / "run.h5", dump, None, {}, {}, home, columns=["id", "x", "y", "z"], dt=1e-9)
    assert list(run_dir.iterdir()) == []


def test_bad_home_labels_and_missing_columns(tmp_path):
    dump, log, home, _ = _scene(tmp_path)
    with pytest.raises(DustError, match="home-aggregate labels"):
        write_run(tmp_path / "r" / "run.h5", dump, log, SPEC, VERSIONS, home[:-1])
    with pytest.raises(DustError, match="19 columns per atom but 3 names"):
        write_run(tmp_path / "r" / "run.h5", dump, log, SPEC, VERSIONS, home, columns=["id", "x", "y"])
    assert not (tmp_path / "r" / "run.h5").exists()


def test_atoms_leaving_are_nan_rows(tmp_path):
    x, home = two_clusters(5, seed=1)
    n = len(x)
    cols = ["id", "x", "y", "z"]
    full = np.column_stack([np.arange(1, n + 1), x])
    dump = write_binary_dump(tmp_path / "d.bin", [(0, full), (10, full[[0, 1, 2, 4, 5, 6, 7, 8, 9]])])
    out = write_run(tmp_path / "run.h5", dump, None, {}, {}, None, columns=cols, dt=1e-9)
    with RunFile(out) as rf:
        fr = rf.frame(1)
        assert fr.ids[3] == -1 and np.isnan(fr.positions[3]).all()
        assert fr.present.sum() == n - 1 and rf.atoms("home") is None


def test_the_h5md_view_links_the_datasets_and_names_their_units(tmp_path):
    dump, log, home, _ = _scene(tmp_path)
    out = write_run(tmp_path / "run.h5", dump, log, SPEC, VERSIONS, home)
    with h5py.File(out) as h5:
        assert h5["h5md"].attrs["version"].tolist() == [1, 1]
        assert h5["h5md/creator"].attrs["name"] == "dustcampaign" and "name" in h5["h5md/author"].attrs
        assert h5["h5md/modules/units"].attrs["system"] == "SI"
        part = h5["particles/all"]
        assert part["box"].attrs["dimension"] == 3 and list(part["box"].attrs["boundary"]) == ["none"] * 3
        for element, frames, unit in (("position", "positions", "m"), ("velocity", "velocities", "m s-1"),
                                      ("angular_velocity", "omegas", "rad s-1"), ("id", "ids", "1"),
                                      ("w_fn", "extra/w_fn", "J"), ("e_pot", "extra/e_pot", "J")):
            assert part[f"{element}/value"] == h5[f"frames/{frames}"], f"{element} is a link, not a copy"
            assert part[f"{element}/step"] == h5["frames/step"] and part[f"{element}/time"] == h5["frames/time"]
            assert part[f"{element}/value"].attrs.get("unit") == unit
        assert h5["frames/time"].attrs["unit"] == "s" and part["id/value"].fillvalue == -1
        assert part["species"] == h5["atoms/type"] and part["mass"].attrs["unit"] == "kg"
        np.testing.assert_array_equal(part["home"][()], home)
        obs = h5["observables"]
        assert sorted(obs) == sorted(["KinEng", "w_fn", "w_fs", "w_tr", "w_ts", "w_tt", "e_pot"])
        np.testing.assert_array_equal(obs["w_fn/step"][()], h5["frames/step"][()])  # thermo every frame here
        assert obs["w_fn/value"] == h5["thermo/w_fn"] and obs["w_fn/value"].attrs["unit"] == "J"
        assert obs["KinEng/step"] == obs["w_fn/step"] and obs["w_fn/time"].attrs["unit"] == "s"


def test_mdanalysis_reads_a_run_as_h5md(tmp_path):
    """MDAnalysis's H5MD reader (as io.universe extends its unit table) gives the positions, velocities,
    times and steps our reader gives, an absent atom included, in SI units: no unit converted."""
    from dustcampaign.io.universe import _reader_class

    x, _ = two_clusters(5, seed=1)
    n = len(x)
    full = np.column_stack([np.arange(1, n + 1), x, np.ones((n, 3))])
    frames = [(0, full), (10, full[[0, 1, 2, 4, 5, 6, 7, 8, 9]]), (20, full[[0, 1, 2, 4, 5, 6, 7, 8, 9]])]
    dump = write_binary_dump(tmp_path / "d.bin", frames)
    out = write_run(tmp_path / "run.h5", dump, None, {}, {}, None, columns=["id", "x", "y", "z", "vx", "vy", "vz"],
                    dt=1e-9)
    reader = _reader_class()(str(out), convert_units=False)
    try:
        assert reader.units["length"] == "m" and reader.units["velocity"] == "m/s" and reader.units["time"] == "s"
        with RunFile(out) as rf:
            assert (reader.n_atoms, reader.n_frames) == (n, rf.n_frames) == (n, 3)
            for ts, ours in zip(reader, rf.frames(), strict=True):
                assert (ts.time, ts.data["step"]) == (pytest.approx(ours.time), ours.step)
                np.testing.assert_allclose(ts.positions, ours.positions, rtol=1e-6)  # float32 in MDAnalysis
                np.testing.assert_allclose(ts.velocities, ours.velocities, rtol=1e-6)
                assert ts.dimensions is None  # an open box
                np.testing.assert_array_equal(np.isnan(ts.positions).all(axis=1), ~ours.present)
            assert not rf.frame(1).present[3]
    finally:
        reader.close()


def test_analyze_run_closes_and_finds_fragments(tmp_path):
    dump, log, home, e0 = _scene(tmp_path)
    run = write_run(tmp_path / "run" / "run.h5", dump, log, SPEC, VERSIONS, home)
    res = analyze_run(run)
    assert res["channel_source"] == "thermo" and res["potential_source"] == "thermo"
    # grains per aggregate, a count: `campaign analyze --json` prints it as such (it printed N = 60.0)
    assert json.loads(json.dumps({"N": res["N"]})) == {"N": len(home) // 2} and isinstance(res["N"], int)
    t1 = res["table1"]
    assert t1["time"] == pytest.approx(2e-6)
    assert t1["E"] == pytest.approx(e0)
    ke = e0 * np.exp(-2 * 2e-6 / 1e-6)
    assert t1["E_kin"] == pytest.approx(ke, rel=1e-9)
    assert t1["f_n"] == pytest.approx(-0.6 * (e0 - ke), rel=1e-9)
    assert t1["E_diss"] == pytest.approx(e0 - ke, rel=1e-9)
    assert abs(res["closure_error"]) < 1e-9 and res["closure_error_max"] < 1e-9
    assert res["N1"] == N and res["final_X"] == pytest.approx(0.5 - res["N2"] / (2 * N))
    assert res["outcome"] == "fragmentation"
    # per-atom accumulators give the same table when the thermo has no channels
    dump2, log2, home2, _ = _scene(tmp_path / "pa" if (tmp_path / "pa").mkdir() is None else tmp_path,
                                   with_thermo_channels=False)
    run2 = write_run(tmp_path / "pa" / "run.h5", dump2, log2, SPEC, VERSIONS, home2)
    res2 = analyze_run(run2)
    assert res2["channel_source"] == "per_atom"
    for key in ("f_n", "f_s", "E_kin", "E_diss"):
        assert res2["table1"][key] == pytest.approx(t1[key], rel=1e-9)


def test_analyze_without_channels_reports_none(tmp_path):
    x, home = two_clusters(5, seed=1)
    n = len(x)
    data = np.column_stack([np.arange(1, n + 1), x, np.ones((n, 3))])
    dump = write_binary_dump(tmp_path / "d.bin", [(0, data), (100, data)])
    out = write_run(tmp_path / "run.h5", dump, None, SPEC, {}, home, columns=["id", "x", "y", "z", "vx", "vy", "vz"],
                    dt=1e-9)
    res = analyze_run(out)
    assert res["closure_error"] is None and res["table1"]["f_n"] is None
    assert any("no energy channels" in note for note in res["notes"])
    json.dumps(res, allow_nan=False)


def test_cli_analyze_json(tmp_path):
    dump, log, home, _ = _scene(tmp_path)
    write_run(tmp_path / "run" / "run.h5", dump, log, SPEC, VERSIONS, home)
    result = CliRunner().invoke(main, ["analyze", str(tmp_path / "run"), "--json"])
    assert result.exit_code == 0, result.output
    out = json.loads(result.output)
    for key in ("final_X", "final_Ns", "N1", "N2", "closure_error", "table1"):
        assert key in out
    assert set(out["table1"]) >= {"f_n", "f_s", "t_r", "t_s", "t_t", "sum", "E", "E_kin", "E_rot", "E_diss", "E_fin"}
    bad = CliRunner().invoke(main, ["analyze", str(tmp_path / "run"), "--channel", "nonsense"])
    assert bad.exit_code != 0 and "CH=NAME" in bad.output
    human = CliRunner().invoke(main, ["analyze", str(tmp_path / "run")])
    assert human.exit_code == 0 and "closure error" in human.output


def test_cli_analyze_missing_file(tmp_path):
    result = CliRunner().invoke(main, ["analyze", str(tmp_path)])
    assert result.exit_code == 2 and "run.h5" in result.output


def test_channel_name_options():
    names = channel_names_from_options(["f_n=Wn", "E_pot=Ep"])
    assert names.thermo["f_n"] == "Wn" and names.potential_thermo == "Ep" and names.thermo["t_t"] == "w_tt"


# ---------------------------------------------------------------------------
# a run file that explains itself, and files of format 2 read as the new ones
# ---------------------------------------------------------------------------
def _engine_like(tmp_path):
    import _engine_like_run as scene

    dump, log, home = scene.write_inputs(tmp_path / "inputs")
    return write_run(tmp_path / "run.h5", dump, log, scene.SPEC, scene.VERSIONS, home), scene


def test_every_dataset_has_a_unit_and_a_description(tmp_path):
    out, scene = _engine_like(tmp_path)
    with h5py.File(out) as h5:
        named = [f"{group}/{name}" for group in ("atoms", "frames", "frames/extra", "thermo") for name in h5[group]
                 if isinstance(h5[f"{group}/{name}"], h5py.Dataset)]  # (visititems sees a hard link once)
        assert len(named) == 2 + 2 + 7 + 6 + 18
        assert {name: sorted(k for k in h5[name].attrs if k in ("unit", "description")) for name in named} == \
            {name: ["description", "unit"] for name in named}
        units = {name: h5[name].attrs["unit"] for name in named}
        assert {units[k] for k in ("thermo/Time", "frames/time")} == {"s"} and units["frames/box"] == "m"
        assert units["thermo/Step"] == units["frames/step"] == units["thermo/n_fragments"] == "1"
        assert units["atoms/radius"] == "m" and units["atoms/mass"] == "kg" and units["frames/extra/w_fs"] == "J"
        assert "aggregate" in h5["atoms/home"].attrs["description"]
        # the spec's grains where the dump has no radius or mass column
        np.testing.assert_array_equal(h5["atoms/radius"][()], np.full(20, R))
        np.testing.assert_allclose(h5["atoms/mass"][()], 4 / 3 * np.pi * R**3 * 2000.0, rtol=1e-15)
        # full names, not the log's Atoms and n_fragme; counts are integers
        assert {"n_atoms", "n_fragments"} <= set(h5["thermo"]) and not {"Atoms", "n_fragme"} & set(h5["thermo"])
        assert h5["thermo/n_fragments"].attrs["log_column"] == "n_fragme"
        assert h5["thermo/n_fragments"].dtype == h5["thermo/n1"].dtype == h5["thermo/n_atoms"].dtype == np.int64
        assert h5["thermo/n_fragments"][()].tolist() == [2, 2, 2, 2, 11]
        assert sorted(h5["observables"]) == sorted(set(h5["thermo"]) - {"Step", "Time"})
        assert sorted(h5["particles/all"]) == sorted(["box", "position", "velocity", "angular_velocity", "id",
                                                      *CHANNEL_NAMES, "species", "mass", "radius", "home"])


def test_a_run_file_of_format_2_reads_as_a_new_one(tmp_path, repo_root):
    """tests/data/run_format2.h5 (the old writer's file of the same inputs): the same thermo and extra
    columns under the full names, and the same analysis to the last bit."""
    new, scene = _engine_like(tmp_path)
    old = repo_root / "tests" / "data" / "run_format2.h5"
    with RunFile(old) as rf_old, RunFile(new) as rf_new:
        assert rf_old.h5.attrs["format_version"] == 2 and rf_new.h5.attrs["format_version"] == 3
        assert "n_fragme" in rf_old.h5["thermo"] and "f_dust_energy[1]" in rf_old.h5["frames/extra"]
        old_thermo, new_thermo = rf_old.thermo(), rf_new.thermo()
        assert sorted(old_thermo) == sorted(new_thermo)
        for name in new_thermo:
            np.testing.assert_array_equal(old_thermo[name], new_thermo[name])
        assert rf_old.extra_names == rf_new.extra_names == CHANNEL_NAMES
        for i in range(rf_new.n_frames):
            a, b = rf_old.frame(i), rf_new.frame(i, extra=["w_fn", "f_dust_energy[2]"])
            np.testing.assert_array_equal(a.extra["w_fn"], b.extra["w_fn"])
            np.testing.assert_array_equal(a.extra["w_fs"], b.extra["f_dust_energy[2]"])
    analysed = [analyze_run(path, time=2e-7, series=True) for path in (old, new)]
    assert analysed[0]["channel_source"] == "thermo" and analysed[0]["table1"]["f_n"] < 0
    assert json.dumps(analysed[0], sort_keys=True).replace(str(old), "RUN") == \
        json.dumps(analysed[1], sort_keys=True).replace(str(new), "RUN")
    from dustcampaign.channels import CHANNELS

    no_thermo = ChannelNames(thermo={c: f"no_{c}" for c in CHANNELS}, potential_thermo="no_e_pot")  # per grain then
    per_grain = [analyze_run(path, time=2e-7, names=no_thermo) for path in (old, new)]
    assert [res["channel_source"] for res in per_grain] == ["per_atom", "per_atom"]
    assert per_grain[0]["table1"] == per_grain[1]["table1"]
    assert per_grain[0]["table1"]["f_s"] == pytest.approx(analysed[0]["table1"]["f_s"], rel=1e-12)


@pytest.mark.parametrize("fixture", ["new", "format2"])
def test_one_call_opens_a_run_as_an_mdanalysis_universe(tmp_path, repo_root, fixture):
    """dustcampaign.universe: atoms with ids, radii, masses and their home aggregate as residue; frames in
    SI units (m, m/s, s), as RunFile reads them."""
    import dustcampaign

    path = _engine_like(tmp_path)[0] if fixture == "new" else repo_root / "tests" / "data" / "run_format2.h5"
    u = dustcampaign.universe(path)
    with RunFile(path) as rf:
        assert (len(u.atoms), u.trajectory.n_frames) == (20, rf.n_frames) == (20, 5)
        np.testing.assert_array_equal(u.atoms.ids, rf.ids)
        np.testing.assert_allclose(u.atoms.radii, R, rtol=1e-6)
        np.testing.assert_allclose(u.atoms.masses, 4 / 3 * np.pi * R**3 * 2000.0, rtol=1e-12)
        assert [len(u.select_atoms(f"resid {k}")) for k in (1, 2)] == [10, 10]
        np.testing.assert_array_equal(u.select_atoms("resid 2").ids, rf.ids[rf.atoms("home") == 1])
        assert u.trajectory.units["length"] == "m" and u.trajectory.units["time"] == "s"
        for ts, ours in zip(u.trajectory, rf.frames(), strict=True):
            assert ts.time == pytest.approx(ours.time)
            np.testing.assert_allclose(ts.positions, ours.positions, rtol=1e-6)
            np.testing.assert_allclose(ts.velocities, ours.velocities, rtol=1e-6)
