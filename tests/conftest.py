import os
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def repo_root() -> Path:
    return REPO_ROOT


def fake_engine_env(tmp_path: Path, script: str, base: dict | None = None, **extra) -> dict:
    """`base` (default: this environment) whose engine directory (DUSTCAMPAIGN_ENGINE) is one in tmp_path
    holding tests/<script> as liggghts-dust, a test double that runs the real engine
    ($DUSTCAMPAIGN_REAL_ENGINE), and the built libdustgraph.so."""
    from dustcampaign.engine.launch import engine_path
    from dustcampaign.engine.native import ENGINE_NAME, GRAPH_LIBRARY

    real = engine_path()
    engine_dir = tmp_path / f"engine-{Path(script).stem}"
    engine_dir.mkdir(exist_ok=True)
    for name, target in ((ENGINE_NAME, REPO_ROOT / "tests" / script), (GRAPH_LIBRARY, real.parent / GRAPH_LIBRARY)):
        if target.exists() and not (engine_dir / name).exists():
            (engine_dir / name).symlink_to(target)
    return dict(base or os.environ, DUSTCAMPAIGN_REAL_ENGINE=str(real), DUSTCAMPAIGN_ENGINE=str(engine_dir), **extra)


def run_sweep(tmp_path: Path, text: str, name: str = "sweep", timeout: float = 900) -> list[tuple[Path, dict]]:
    """`campaign run` a sweep (its `store: store` lands in tmp_path), then `campaign analyze --json`
    every finished run: [(run directory, analysis summary)], sorted by run id."""
    import json
    import subprocess
    import sys

    from dustcampaign.store.store import Store

    sweep = tmp_path / f"{name}.yaml"
    sweep.write_text(text)
    subprocess.run([sys.executable, "-m", "dustcampaign.cli", "run", str(sweep)], check=True,
                   capture_output=True, timeout=timeout)
    store = Store(tmp_path / "store")
    out = []
    for run_id in store.done_runs():
        summary = subprocess.run([sys.executable, "-m", "dustcampaign.cli", "analyze", str(store.run_dir(run_id)),
                                  "--json"], check=True, capture_output=True, text=True, timeout=300).stdout
        out.append((store.run_dir(run_id), json.loads(summary)))
    return out
