"""Writes tests/data/run_format2.h5: the run of tests/_engine_like_run.py as the run.h5 writer of format 2
(src/dustcampaign/io/runfile.py at commit 92f8219) wrote it. Run from the repository's root:
PYTHONPATH=src:tests python tests/data/make_run_format2.py"""

import subprocess
import sys
import tempfile
import types
from pathlib import Path

import _engine_like_run as scene

source = subprocess.run(["git", "show", "92f8219:src/dustcampaign/io/runfile.py"], check=True, capture_output=True,
                        text=True).stdout
module = types.ModuleType("dustcampaign.io.runfile_format2")
module.__package__ = "dustcampaign.io"
sys.modules[module.__name__] = module
exec(compile(source, "runfile_format2.py", "exec"), module.__dict__)
with tempfile.TemporaryDirectory() as tmp:
    dump, log, home = scene.write_inputs(Path(tmp))
    module.write_run(Path(__file__).parent / "run_format2.h5", dump, log, scene.SPEC, scene.VERSIONS, home)
