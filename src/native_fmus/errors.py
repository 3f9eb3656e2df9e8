"""The errors of the native FMUs' builder.

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["CompileError", "NativeBuildError"]


class CompileError(OrthoglideError, RuntimeError):
    """The C compiler failed (the message holds its output)."""


class NativeBuildError(OrthoglideError, RuntimeError):
    """A native FMU could not be built or does not validate."""
