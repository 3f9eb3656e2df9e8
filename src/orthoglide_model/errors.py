"""Exceptions of the robot model; each names the offending value and the allowed range.

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from orthoglide_errors import OrthoglideError

__all__ = ["ParameterError", "WorkspaceError"]


class ParameterError(OrthoglideError, ValueError):
    """A model parameter is outside its allowed range (the message names it, its value and the range)."""


class WorkspaceError(OrthoglideError, ValueError):
    """A pose or joint vector is outside the workspace, the joint range or the working assembly mode."""
