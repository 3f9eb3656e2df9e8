"""The errors of the design library (orthoglide_control).

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["UnstableDesignError", "YoulaDesignError", "BuiltinDesignError"]


class UnstableDesignError(OrthoglideError, ValueError):
    """An RST design has a closed-loop pole on or outside the unit circle."""


class YoulaDesignError(OrthoglideError, ValueError):
    """The robustification problem is infeasible or the solver failed."""


class BuiltinDesignError(OrthoglideError, ValueError):
    """A committed built-in design file is missing, damaged, or stale against today's defaults."""
