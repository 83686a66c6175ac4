"""What `campaign run` prints: store paths, run ids and engine messages appear as they are (rich
must not read '[/data/in.file]' or '[abc123...]' as markup, nor ':smile:' as an emoji code)."""

from __future__ import annotations

import io
import json
from pathlib import Path

from rich.console import Console

from dustcampaign.store.store import Store
from dustcampaign.workflow import campaign
from dustcampaign.workflow.campaign import Plan
from dustcampaign.workflow.runner import RunResult, RunTask

ENGINE_ERROR = "ERROR: Cannot open file [/data/in.file] :smile: (../read_data.cpp:42)"
RUN_IDS = ["abcdef0123456789", "bead0123456789ab", "0123456789abcdef"]


def console() -> Console:
    return Console(file=io.StringIO(), width=400, force_terminal=False)


def test_progress_lines_keep_brackets(tmp_path):
    store = Store(tmp_path / "br[/x]" / "store")
    tasks = [RunTask("{}", run_id, str(store.root), "agg.h5", 1, {}) for run_id in RUN_IDS]
    results = {RUN_IDS[0]: RunResult(RUN_IDS[0], "failed", 0.0, 1.0, 1.0, ENGINE_ERROR),
               RUN_IDS[1]: RunResult(RUN_IDS[1], "done", 1e-6, 1.0, 1.0),
               RUN_IDS[2]: RunResult(RUN_IDS[2], "skipped", 0.0, 0.0, 0.0, "running in process [node1]:12")}

    class Finished:  # an executor whose runs have these results
        def run(self, func, tasks, on_start=None, on_wait=None):
            return ((t, results[t.run_id]) for t in tasks)

    out = console()
    campaign._execute(tasks, {r: f"N=12 [{r[:2]}]" for r in RUN_IDS}, store, Finished(), True, out)
    text = out.file.getvalue()
    assert f"N=12 [ab] [{RUN_IDS[0]}]: FAILED: {ENGINE_ERROR}" in text
    assert f"[{RUN_IDS[1]}]: simulated 1.00 us" in text
    assert f"[{RUN_IDS[2]}]: skipped: running in process [node1]:12" in text


def test_the_summary_keeps_brackets(tmp_path):
    store = Store(tmp_path / "br[/x]" / "store")
    run_dir = store.run_dir(RUN_IDS[0])
    run_dir.mkdir(parents=True)
    (run_dir / "failure.json").write_text(json.dumps({"message": ENGINE_ERROR, "exit_code": 1}))
    plan = Plan(Path("s.yaml"), "s", store, [], RUN_IDS[:1], {})
    out = console()
    campaign._print_summary(plan, store.status(RUN_IDS[:1]), out)
    text = out.file.getvalue()
    assert f"(store: {store.root})" in text
    assert f"failed {RUN_IDS[0]}: {ENGINE_ERROR} (exit code 1; log in {run_dir})" in text


def test_a_long_line_stays_one_line():
    narrow = Console(file=io.StringIO(), width=40, force_terminal=False)
    text = f"  failed {RUN_IDS[0]}: {ENGINE_ERROR} (exit code 1; log in /a/long/path/to/the/store/runs)"
    campaign.say(narrow, text)
    assert narrow.file.getvalue() == text + "\n"
