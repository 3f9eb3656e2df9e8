"""The errors of the native FMUs' builder.

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["BuildDateError", "CompileError", "NativeBuildError"]


class CompileError(OrthoglideError, RuntimeError):
    """The C compiler failed (the message holds its output)."""


class NativeBuildError(OrthoglideError, RuntimeError):
    """A native FMU could not be built or does not validate."""


class BuildDateError(OrthoglideError, ValueError):
    """``SOURCE_DATE_EPOCH`` is set to something that is not a build date (the message says what is)."""
