"""The errors of the FMUs' shared plumbing (fmu_support).

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["LoaderError"]


class LoaderError(OrthoglideError, RuntimeError):
    """The patched loader cannot be built here (the message says what is missing)."""
