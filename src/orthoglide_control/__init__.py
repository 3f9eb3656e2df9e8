"""Outer-loop controllers of the Orthoglide (paper: Lara-Molina et al. 2012) in RST form.

Only :mod:`orthoglide_control.rst` (standard library only) is imported eagerly, because the
controller FMUs import this package at run time. The design modules (``ctc``, ``gpc``,
``youla``, ``analysis``, ``frequency``, ``templates``, ``designs``, ``builtin``...) are imported on first attribute
access.
"""

from importlib import import_module

from .rst import RstController, RstFilter

__all__ = ["RstController", "RstFilter", "ctc", "gpc", "youla", "analysis", "frequency", "templates", "builtin",
           "builtin_solve", "design_drift",
           "designs"]

_LAZY = {"ctc", "gpc", "youla", "analysis", "frequency", "templates", "designs", "builtin", "builtin_solve",
         "design_drift"}


def __getattr__(name):
    if name in _LAZY:
        return import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
