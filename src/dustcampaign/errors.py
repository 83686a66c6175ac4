"""The one exception type a user can cause (bad YAML, missing engine, corrupt dump), and the one
warning type (something the user should know that did not stop the command).

The CLI prints either message without a traceback, as one line, and exits with `exit_code` on an
error; neither must be used for programming errors, which should stay ordinary exceptions.
"""

from __future__ import annotations


class DustError(Exception):
    """An error the user can fix; the message names the file, the key and the fix."""

    exit_code = 2

    def __init__(self, message: str, exit_code: int | None = None) -> None:
        super().__init__(message)
        if exit_code is not None:
            self.exit_code = exit_code


class DustWarning(UserWarning):
    """Something a command did that the user should know of (a damaged cache computed again); it went on."""
