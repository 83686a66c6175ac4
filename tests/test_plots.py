"""`campaign plot`: the three PNGs of one run (synthetic run.h5, and a tiny real run), user errors
(no run.h5, a time outside the run, a malformed --times) exit 2 without writing, no pyplot state."""

from __future__ import annotations

import struct
import subprocess
import sys

import pytest
from click.testing import CliRunner

from dustcampaign.cli import main
from dustcampaign.errors import DustError
from dustcampaign.io.runfile import RunFile
from dustcampaign.report.plots import FIGURES, parse_times, plot_run
from dustcampaign.testing import R, write_collision_run

SPEC = {"material": {"grain_radius": R, "density": 2000.0}, "n_grains": 30, "velocity": 10.0, "damping_ratio": 0.75}
VERSIONS = {"liggghts": "3.8.0", "dustcampaign": "0.1.0"}


def _run(tmp_path, channels=True):
    """The synthetic collision of dustcampaign.testing.write_collision_run (2 us, frames every 0.2 us), in
    tmp_path/runs/abc123/run.h5; returns the run directory."""
    run_dir = tmp_path / "runs" / "abc123"
    write_collision_run(tmp_path, run_dir / "run.h5", SPEC, VERSIONS, channels=channels)
    return run_dir


def _png_size(path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def _check_pngs(out_dir, min_bytes=20_000):
    for name in FIGURES:
        path = out_dir / f"{name}.png"
        assert path.is_file(), f"{path} missing"
        assert path.stat().st_size > min_bytes
        w, h = _png_size(path)
        assert 500 <= w <= 4000 and 400 <= h <= 4000, (name, w, h)
    assert not list(out_dir.glob(".*.tmp"))


def test_cli_writes_three_pngs_in_run_dir_figures(tmp_path):
    import matplotlib.pyplot as plt

    run_dir = _run(tmp_path)
    before = plt.get_fignums()
    result = CliRunner().invoke(main, ["plot", str(run_dir)])
    assert result.exit_code == 0, result.output
    assert result.output.count("wrote ") == 3
    _check_pngs(run_dir / "figures")
    assert plt.get_fignums() == before, "plot must not leave pyplot figures behind"


def test_plot_run_default_times_and_facts(tmp_path):
    run_dir = _run(tmp_path)
    res = plot_run(run_dir / "run.h5", tmp_path / "out")
    _check_pngs(tmp_path / "out")
    facts = res["facts"]
    # the default times are those of 0, 1, 2, 3 us that lie within the run (2 us long)
    assert facts["density"]["times_s"] == pytest.approx([0.0, 1e-6, 2e-6])
    assert facts["energy"]["closure_max_rel"] < 1e-9  # the synthetic balance closes by construction
    assert facts["final_Ns"] > 0.4  # one cluster scattered into single grains


def test_plot_run_opens_the_run_file_once(tmp_path, monkeypatch):
    """The summary and the three figures read one open run.h5 (the summary, analyze_run, is given it)."""
    run_dir = _run(tmp_path)
    opened = []
    real_init = RunFile.__init__

    def counting_init(self, *args, **kwargs):
        opened.append(args[0] if args else kwargs)
        real_init(self, *args, **kwargs)

    monkeypatch.setattr(RunFile, "__init__", counting_init)
    res = plot_run(run_dir, tmp_path / "out")
    assert opened == [run_dir / "run.h5"]
    assert sorted(res["files"]) == sorted(FIGURES)


def test_the_closure_counts_the_energy_the_deleted_grains_took(tmp_path):
    """After the deck deletes departed grains, the thermo's E_kin leaves them out and e_left holds what they
    took; the balance closes only with it (here 30 % of E_kin from 1 us on)."""
    run_dir = tmp_path / "runs" / "left"
    write_collision_run(tmp_path, run_dir / "run.h5", SPEC, VERSIONS, left_after=1e-6)
    facts = plot_run(run_dir, tmp_path / "out")["facts"]
    assert facts["energy"]["closure_max_rel"] < 1e-9


def test_run_without_channels_nearest_frames(tmp_path):
    run_dir = _run(tmp_path, channels=False)
    res = plot_run(run_dir, times=[0.0, 0.55e-6, 2e-6])
    _check_pngs(run_dir / "figures", min_bytes=10_000)
    assert res["facts"]["density"]["times_s"] == pytest.approx([0.0, 0.6e-6, 2e-6])  # frames every 0.2 us
    assert "closure_max_rel" not in res["facts"]["energy"]


def test_user_errors_exit_2_and_write_nothing(tmp_path):
    run_dir = _run(tmp_path)
    out = tmp_path / "figs"
    for args, words in (
        (["plot", str(run_dir), "-o", str(out), "--times", "0,5e-6"], "outside the run"),
        (["plot", str(run_dir), "-o", str(out), "--times", "-1e-6"], "outside the run"),
        (["plot", str(run_dir), "-o", str(out), "--times", "0,soon"], "not a number"),
        (["plot", str(tmp_path / "runs"), "-o", str(out)], "run.h5"),
        (["plot", str(tmp_path / "nowhere"), "-o", str(out)], "no such directory"),
    ):
        result = CliRunner().invoke(main, args)
        assert result.exit_code == 2, (args, result.output)
        assert words in result.output and "Traceback" not in result.output
    assert not out.exists()
    with pytest.raises(DustError, match="outside the run"):
        plot_run(run_dir, out, [3e-6])
    assert parse_times(" 0, 1e-6 ,") == [0.0, 1e-6]


@pytest.mark.engine
def test_plot_a_real_run(tmp_path):
    sweep = tmp_path / "t.yaml"
    sweep.write_text("name: t\nstore: store\naxes:\n  n_grains: [12]\n  velocity: [5.0]\n  damping_ratio: [1.0]\n"
                     "  repeats: 1\nnumerics:\n  timestep: 50.0e-12\n  duration: 0.4e-6\n"
                     "  thermo_interval: 10.0e-9\n  dump_interval: 0.1e-6\n")

    def campaign(*args):
        return subprocess.run([sys.executable, "-m", "dustcampaign.cli", *map(str, args)], capture_output=True,
                              text=True, timeout=600)

    proc = campaign("run", sweep)
    assert proc.returncode == 0, proc.stderr
    (run_dir,) = [p for p in (tmp_path / "store" / "runs").iterdir() if (p / "run.h5").is_file()]
    proc = campaign("plot", run_dir, "--times", "0,0.2e-6,0.4e-6")
    assert proc.returncode == 0, proc.stderr
    _check_pngs(run_dir / "figures", min_bytes=10_000)
    proc = campaign("plot", run_dir, "-o", tmp_path / "late", "--times", "0,1e-6")
    assert proc.returncode == 2 and "outside the run" in proc.stderr
    assert not (tmp_path / "late").exists()
