"""Exceptions of the robot model; each names the offending value and the allowed range."""

__all__ = ["ParameterError", "WorkspaceError"]


class ParameterError(ValueError):
    """A model parameter is outside its allowed range (the message names it, its value and the range)."""


class WorkspaceError(ValueError):
    """A pose or joint vector is outside the workspace, the joint range or the working assembly mode."""
