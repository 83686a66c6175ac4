"""A wheel of this checkout, installed (not editable) in a fresh virtual environment, builds its engine
into the user cache and runs a sweep from a folder outside the checkout."""

import importlib
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from dustcampaign.engine.native import ENGINE_NAME, GRAPH_LIBRARY

REPO_ROOT = Path(__file__).resolve().parents[1]
PACKAGED = ["pyproject.toml", "README.md", "src", "liggghts_templates", "materials", "campaigns", "native"]
BUILT = shutil.ignore_patterns("__pycache__", "*.egg-info", "build", ENGINE_NAME, GRAPH_LIBRARY, "*.o")
DEPENDENCIES = ["numpy", "scipy", "jinja2", "pandas", "h5py", "matplotlib", "click", "yaml", "pydantic", "rich"]

SWEEP = """\
name: tiny
material: ice
store: store
axes: {n_grains: [20], velocity: [10.0], damping_ratio: [1.0], repeats: 1}
numerics: {duration: 0.5e-6, thermo_interval: 10.0e-9, dump_interval: 0.1e-6}
"""

pytestmark = [
    pytest.mark.engine,
    pytest.mark.skipif(not Path("/usr/include/liggghts/pair_gran.h").is_file() or not shutil.which("mpicxx"),
                       reason="needs LIGGGHTS's headers and mpicxx (make setup)"),
]


def _wheel(tmp_path: Path) -> Path:
    """A wheel built by pip from a copy of the checkout's files (so no build/ lands in the checkout)."""
    source = tmp_path / "source"
    source.mkdir()
    for name in PACKAGED:
        if (REPO_ROOT / name).is_dir():
            shutil.copytree(REPO_ROOT / name, source / name, ignore=BUILT)
        else:
            shutil.copy2(REPO_ROOT / name, source / name)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path / "dist"),
                    str(source)], check=True, capture_output=True, timeout=300)
    (wheel,) = (tmp_path / "dist").glob("dustcampaign-*.whl")
    return wheel


def _venv(tmp_path: Path) -> Path:
    """A virtual environment that sees this interpreter's installed dependencies but neither its
    dustcampaign nor any source tree: their directories are added by a plain path line, which, unlike
    --system-site-packages, does not run their .pth files (an editable install is one)."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=120)
    purelib = Path(sysconfig.get_path("purelib", vars={"base": str(venv), "platbase": str(venv)}))
    dirs = {str(Path(importlib.import_module(m).__file__).parents[1]) for m in DEPENDENCIES + ["pip"]}
    (purelib / "dependencies.pth").write_text("\n".join(sorted(dirs)) + "\n")
    return venv


def test_a_wheel_in_a_fresh_venv_builds_its_engine_and_runs_a_sweep_outside_the_checkout(tmp_path):
    wheel = _wheel(tmp_path)
    venv = _venv(tmp_path)
    python = venv / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
                   check=True, capture_output=True, timeout=300)
    work = tmp_path / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "DUSTCAMPAIGN_ENGINE")}
    env.update(PATH=f"{venv / 'bin'}:{env['PATH']}", XDG_CACHE_HOME=str(tmp_path / "cache"), PYTHONNOUSERSITE="1")

    def run(*words, timeout=300):
        proc = subprocess.run(list(words), cwd=work, env=env, capture_output=True, text=True, timeout=timeout)
        assert proc.returncode == 0, f"{words}: {proc.stderr[-2000:]}"
        return proc.stdout

    where = json.loads(run("python", "-c", "import json, dustcampaign.cli, dustcampaign.paths as p, sys; "
                           "print(json.dumps([p.TEMPLATE_DIR.as_posix(), p.IN_CHECKOUT, sorted("
                           "m.__file__ for n, m in sys.modules.items() if n.startswith('dustcampaign.'))]))"))
    site = (venv / "lib").resolve().as_posix()
    assert where[0].startswith(site) and where[1] is False
    assert where[2] and all(f.startswith(site) for f in where[2]), "dustcampaign comes from the venv alone"

    (work / "tiny.yaml").write_text(SWEEP)
    engine_missing = subprocess.run(["campaign", "run", "tiny.yaml"], cwd=work, env=env, capture_output=True,
                                    text=True, timeout=120)
    assert engine_missing.returncode == 2
    assert engine_missing.stderr.strip().endswith("liggghts-dust: run `campaign engine build`")

    assert "built " in run("campaign", "engine", "build", timeout=600)
    (built,) = (tmp_path / "cache" / "dustcampaign").glob("engine-*")
    assert (built / ENGINE_NAME).is_file() and (built / GRAPH_LIBRARY).is_file()

    run("python", "-m", "dustcampaign", "run", "tiny.yaml")
    status = json.loads(run("campaign", "status", "--store", "store", "--json"))
    assert (status["done"], status["total"]) == (1, 1)
    (run_dir,) = (work / "store" / "runs").glob("[!.]*")
    assert json.loads((run_dir / "spec.json").read_text())["spec"]["material"]["name"] == "ice"
    summary = json.loads(run("campaign", "analyze", str(run_dir), "--json"))
    assert summary["n_atoms"] == 40 and summary["n_frames"] > 1
    assert run("python", "-c", "import dustcampaign.engine.contact_graph as g; print(g.BACKEND)").strip() == "native"
