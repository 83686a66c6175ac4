"""The one exception type a user can cause (bad YAML, missing engine, corrupt dump).

The CLI prints its message without a traceback and exits with `exit_code`; it must
not be used for programming errors, which should stay ordinary exceptions.
"""

from __future__ import annotations


class DustError(Exception):
    """An error the user can fix; the message names the file, the key and the fix."""

    exit_code = 2

    def __init__(self, message: str, exit_code: int | None = None) -> None:
        super().__init__(message)
        if exit_code is not None:
            self.exit_code = exit_code
