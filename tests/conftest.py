from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def repo_root() -> Path:
    return REPO_ROOT


def run_sweep(tmp_path: Path, text: str, name: str = "sweep", timeout: float = 900) -> list[tuple[Path, dict]]:
    """`campaign run` a sweep (its `store: store` lands in tmp_path), then `campaign analyze --json`
    every finished run: [(run directory, analysis summary)], sorted by run id."""
    import json
    import subprocess
    import sys

    from dustcampaign.store import Store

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
