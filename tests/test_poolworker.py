"""A pool worker says an exception it can only ignore in one line: h5py's ObjectID.__dealloc__ on a full disk
(Cython) prints its traceback through sys.excepthook and then passes the same exception to
sys.unraisablehook; a worker prints neither traceback and says the exception once."""

import subprocess
import sys

SCRIPT = """
import sys
from dustcampaign.workflow.poolworker import ignored_exceptions_as_one_line

ignored_exceptions_as_one_line()
exc = RuntimeError("Can't decrement id ref count (file write failed:\\n errno = 28, 'No space left on device')")

class Closing:  # an object whose finaliser fails, as h5py's does on a full disk
    def __del__(self):
        raise exc

sys.excepthook(type(exc), exc, exc.__traceback__)  # what Cython's __Pyx_WriteUnraisable prints first
obj = Closing()
del obj                                               # then the same exception, unraisable
other = Closing
exc = ValueError("another one")
del other
sys.excepthook(type(exc), exc, None)
"""


def test_an_ignored_exception_printed_and_then_raised_is_one_line():
    proc = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stderr.splitlines() == [
        "warning: RuntimeError ignored (Can't decrement id ref count (file write failed: errno = 28, "
        "'No space left on device'))",
        "warning: ValueError ignored (another one)",
    ]
