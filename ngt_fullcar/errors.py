"""Exceptions of ngt_fullcar. This module imports nothing of the package.

Every error a user can cause or meet (bad input, a failed run, a broken FMU, an
unwritable folder) is a ``UserError``: the command line prints its first line
as ``ngt-fullcar: error: ...`` and exits with 2, without a traceback. Internal
errors (bugs) stay ordinary exceptions, so that they do show a traceback.
"""

from __future__ import annotations


class UserError(Exception):
    """A problem the user can fix, reported as one line (exit code 2)."""


class ParameterError(UserError, ValueError):
    """A parameter is outside its allowed range, of the wrong type, or unknown."""


class SimulationError(UserError, RuntimeError):
    """The solver failed or produced non-finite values; nothing was written."""


class FMUError(UserError, RuntimeError):
    """An FMU cannot be used (malformed, missing variables) or an FMI call failed."""


class OutputError(UserError, OSError):
    """An output or cache folder cannot be written."""


class RunFailed(UserError):
    """A run of a study failed (twice, if it was retried); the other runs are kept."""


def shorten(text, n: int = 120) -> str:
    """``text`` (a path, a name) as a string of at most ``n`` characters, cut in the
    middle, for one-line messages."""
    s = str(text)
    return s if len(s) <= n else s[: n // 2 - 2] + "..." + s[-(n // 2 - 1):]
