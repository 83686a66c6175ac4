"""Dump and log readers: synthetic bytes in the LIGGGHTS 3.8 layout, corrupt files, and a real dump
written by the stock `liggghts` binary (engine test)."""

from __future__ import annotations

import shutil
import subprocess

import numpy as np
import pytest

from dustcampaign.errors import DustError
from dustcampaign.io.dumps import (
    dump_columns_from_log,
    read_binary_dump,
    read_dump,
    read_text_dump,
    read_thermo,
    scan_binary_dump,
    timestep_from_log,
)
from dustcampaign.testing import binary_frame, write_binary_dump

COLS = ("id", "type", "x", "y", "z", "vx", "vy", "vz")


def _frame_data(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    data = rng.normal(size=(n, len(COLS)))
    data[:, 0] = rng.permutation(n) + 1  # ids shuffled, as MPI ranks write them
    data[:, 1] = 1
    return data


def _sorted(data: np.ndarray) -> np.ndarray:
    return data[np.argsort(data[:, 0])]


@pytest.mark.parametrize("nchunks", [1, 3])
def test_synthetic_binary_round_trip_sorted_by_id(tmp_path, nchunks):
    frames = [(100 * k, _frame_data(17, k)) for k in range(4)]
    path = write_binary_dump(tmp_path / "d.bin", frames, nchunks=nchunks)
    got = list(read_binary_dump(path, COLS))
    assert [f.timestep for f in got] == [0, 100, 200, 300]
    for (_, ref), fr in zip(frames, got, strict=True):
        np.testing.assert_array_equal(fr.data, _sorted(ref))
        assert fr.columns == COLS and fr.natoms == 17
    assert got[0].column("id").tolist() == list(range(1, 18))
    assert [s[1:] for s in scan_binary_dump(path)] == [(0, 17), (100, 17), (200, 17), (300, 17)]


def test_reader_is_a_generator(tmp_path):
    path = write_binary_dump(tmp_path / "d.bin", [(k, _frame_data(5, k)) for k in range(3)])
    it = read_binary_dump(path, COLS)
    assert next(it).timestep == 0 and next(it).timestep == 1


def test_triclinic_and_empty_frames(tmp_path):
    path = tmp_path / "t.bin"
    path.write_bytes(binary_frame(5, _frame_data(4, 0), tilt=(1e-6, 0.0, 2e-6))
                     + binary_frame(6, np.empty((0, len(COLS)))))
    a, b = read_binary_dump(path, COLS)
    np.testing.assert_array_equal(a.tilt, [1e-6, 0.0, 2e-6])
    assert b.natoms == 0 and b.timestep == 6


@pytest.mark.parametrize("cut", [-1, -8, -300, -400])
def test_truncated_dump_names_file_and_frame(tmp_path, cut):
    data = b"".join(binary_frame(k, _frame_data(20, k)) for k in range(3))
    path = tmp_path / "trunc.bin"
    path.write_bytes(data[:cut])  # a frame is 100 + 4 + 20*8*8 = 1384 bytes: all cuts hit frame 2
    with pytest.raises(DustError, match=r"trunc\.bin.*frame 2"):
        list(read_binary_dump(path, COLS))
    with pytest.raises(DustError, match=r"trunc\.bin.*frame 2"):
        scan_binary_dump(path)


def test_corrupt_header_and_wrong_columns(tmp_path):
    good = binary_frame(0, _frame_data(3, 0))
    path = tmp_path / "bad.bin"
    path.write_bytes(good + b"\xff" * 200)
    with pytest.raises(DustError, match=r"bad\.bin.*frame 1"):
        list(read_binary_dump(path, COLS))
    path.write_bytes(good)
    with pytest.raises(DustError, match="8 columns per atom but 3 names"):
        list(read_binary_dump(path, ("id", "x", "y")))
    # a chunk length that is not a multiple of the column count
    raw = bytearray(good)
    raw[100:104] = np.int32(23).tobytes()
    path.write_bytes(bytes(raw))
    with pytest.raises(DustError, match=r"frame 0"):
        list(read_binary_dump(path, COLS))


def test_default_column_names_without_sorting(tmp_path):
    ref = _frame_data(6, 1)
    path = write_binary_dump(tmp_path / "d.bin", [(0, ref)])
    (fr,) = read_binary_dump(path)
    assert fr.columns[:2] == ("c0", "c1")
    np.testing.assert_array_equal(fr.data, ref)


def test_text_dump(tmp_path):
    ref = _frame_data(5, 2)
    lines = []
    for step in (0, 10):
        lines += ["ITEM: TIMESTEP", str(step), "ITEM: NUMBER OF ATOMS", "5", "ITEM: BOX BOUNDS ff ff ff",
                  "-1 1", "-1 1", "-1 1", "ITEM: ATOMS " + " ".join(COLS)]
        lines += [" ".join(repr(float(v)) for v in row) for row in ref]
    path = tmp_path / "d.txt"
    path.write_text("\n".join(lines) + "\n")
    frames = list(read_dump(path))
    assert [f.timestep for f in frames] == [0, 10]
    np.testing.assert_array_equal(frames[1].data, _sorted(ref))
    path.write_text("\n".join(lines[:-2]) + "\n")
    with pytest.raises(DustError, match=r"d\.txt: frame 1"):
        list(read_text_dump(path))


LOG = """LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)
variable dt equal 5e-11
timestep ${dt}
timestep 5e-11
dump d all custom 200 post/dump.bin id type x y z vx vy vz
Setting up run at now

Memory usage per processor = 8.59801 Mbytes
    Step    Atoms         KinEng            rke           chan           chan
       0        3  9.1938918e-14              0              1              2
WARNING: something happened (../fix.cpp:10)
     200        3  9.1938918e-14              0              3              4
Loop time of 0.000424276 on 1 procs for 200 steps with 3 atoms

Memory usage per processor = 8.59801 Mbytes
    Step    Atoms         KinEng
     200        3  9.0e-14
     400        3  8.0e-14
Loop time of 0.000424276 on 1 procs for 200 steps with 3 atoms
"""


def test_thermo_and_log_commands(tmp_path):
    log = tmp_path / "log.liggghts"
    log.write_text(LOG)
    th = read_thermo(log)
    assert list(th) == ["Step", "Atoms", "KinEng", "rke", "chan[1]", "chan[2]"]
    np.testing.assert_array_equal(th["Step"], [0, 200, 400])
    assert th["KinEng"][1] == 9.0e-14  # of a repeated step, the newer run's row is kept
    assert th["chan[2]"][0] == 2 and np.isnan(th["chan[2]"][1])  # step 200 comes from the second run
    assert np.isnan(th["rke"][2]) and np.isnan(th["rke"][1])
    assert dump_columns_from_log(log, "dump.bin") == COLS
    assert timestep_from_log(log) == 5e-11
    with pytest.raises(DustError, match="other.bin"):
        dump_columns_from_log(log, "other.bin")


def test_missing_file_is_a_dust_error(tmp_path):
    with pytest.raises(DustError, match="nothere.bin"):
        list(read_binary_dump(tmp_path / "nothere.bin"))


# ---------------------------------------------------------------------------
# the real engine
# ---------------------------------------------------------------------------
ENGINE_COLS = "id type x y z vx vy vz omegax omegay omegaz radius mass"
DECK = f"""atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
hard_particles yes
region box block -1e-5 1e-5 -1e-5 1e-5 -1e-5 1e-5 units box
create_box 1 box
neighbor 2e-7 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.4e10
fix m2 all property/global poissonsRatio peratomtype 0.17
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.9
fix m4 all property/global coefficientFriction peratomtypepair 1 0.5
pair_style gran model hertz tangential history
pair_coeff * *
timestep 5e-11
create_atoms 1 single -0.9e-6 0 0 units box
create_atoms 1 single 0.9e-6 0.3e-6 0 units box
create_atoms 1 single 0 3e-6 0 units box
set atom * diameter 1.52e-6 density 2000
velocity all set 0 0 0 units box
set atom 1 vx 5
set atom 2 vx -5
fix integr all nve/sphere
compute rke all erotate/sphere
thermo_style custom step atoms ke c_rke
thermo 100
thermo_modify norm no
dump d all custom 20 dump.bin {ENGINE_COLS}
dump t all custom 20 dump.txt {ENGINE_COLS}
dump_modify t format "%d %d {' '.join(['%.17g'] * 11)}"
run 2000
"""


@pytest.fixture(scope="module")
def engine_run(tmp_path_factory):
    exe = shutil.which("liggghts")
    if exe is None:
        pytest.skip("the stock liggghts binary is not installed")
    d = tmp_path_factory.mktemp("engine")
    (d / "in.deck").write_text(DECK)
    proc = subprocess.run(["nice", exe, "-in", "in.deck", "-log", "log.liggghts"], cwd=d,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return d


@pytest.mark.engine
def test_real_binary_dump_equals_full_precision_text(engine_run):
    d = engine_run
    cols = dump_columns_from_log(d / "log.liggghts", "dump.bin")
    assert cols == tuple(ENGINE_COLS.split())
    binary = list(read_binary_dump(d / "dump.bin", cols))
    text = list(read_text_dump(d / "dump.txt"))
    assert len(binary) == len(text) == 101
    for b, t in zip(binary, text, strict=True):
        assert b.timestep == t.timestep
        np.testing.assert_array_equal(b.data, t.data)
        np.testing.assert_array_equal(b.box, t.box)
    th = read_thermo(d / "log.liggghts")
    np.testing.assert_array_equal(th["Step"], np.arange(0, 2001, 100))
    ke0 = 0.5 * (binary[0].column("mass") * (binary[0].vector(("vx", "vy", "vz")) ** 2).sum(1)).sum()
    assert ke0 == pytest.approx(th["KinEng"][0], rel=1e-7)
    assert timestep_from_log(d / "log.liggghts") == 5e-11


@pytest.mark.engine
def test_real_dump_shows_the_collision(engine_run):
    from dustcampaign.analysis.fragments import fragment_labels, fragment_summary

    frames = list(read_binary_dump(engine_run / "dump.bin", ENGINE_COLS.split()))
    n1 = [fragment_summary(fragment_labels(f.vector(("x", "y", "z")), 0.76e-6))["N1"] for f in frames]
    assert n1[0] == 1 and max(n1) == 2 and n1[-1] == 1  # the pair touches, then bounces off
    assert np.abs(frames[-1].vector(("omegax", "omegay", "omegaz"))).max() > 0  # oblique: spin


@pytest.mark.engine
def test_real_run_into_run_h5_and_energies_match_engine(engine_run, tmp_path):
    from dustcampaign.analysis.summary import analyze_run
    from dustcampaign.io.runfile import RunFile, write_run

    d = engine_run
    out = write_run(tmp_path / "run.h5", d / "dump.bin", d / "log.liggghts", {"scene": "three grains"},
                    {"liggghts": "3.8.0"}, np.array([0, 1, 0]))
    with RunFile(out) as rf:
        assert rf.n_frames == 101 and rf.dt == 5e-11
        np.testing.assert_allclose(rf.times, np.arange(101) * 20 * 5e-11)
    res = analyze_run(out, series=True)
    th = read_thermo(d / "log.liggghts")
    # frames every 20 steps, thermo every 100: compare where both exist (thermo prints 8 digits)
    e_kin = np.array(res["series"]["E_kin"])[::5]
    e_rot = np.array(res["series"]["E_rot"])[::5]
    np.testing.assert_allclose(e_kin, th["KinEng"], rtol=1e-7)
    np.testing.assert_allclose(e_rot, th["rke"], rtol=1e-7, atol=1e-7 * th["KinEng"].max())
    assert th["rke"].max() > 0  # the solid-sphere inertia is checked against a spinning grain
    assert res["N1"] == 1 and res["n_fragments"] == 3
