"""The one base of every error that orthoglide-fmi raises: ``except OrthoglideError`` catches any.

Each package keeps its errors in one module: ``orthoglide_model.errors``,
``orthoglide_control.errors``, ``fmu_support.errors``, ``native_fmus.errors``,
``orchestration.errors`` and ``orthoglide.errors``. Every error also derives from the built-in
exception that fits it (``ValueError`` for a bad value, ``RuntimeError`` for a failure while
running), so code that catches those keeps working.

This package imports nothing, so that every floor of the import graph may use it: the model and
control packages (which the pythonfmu FMUs bundle, together with this one) and the master
(``orchestration`` imports FMPy and this package only).

Examples
--------
>>> from orthoglide_errors import OrthoglideError
>>> from orthoglide_model.errors import ParameterError
>>> issubclass(ParameterError, OrthoglideError) and issubclass(ParameterError, ValueError)
True
"""

__all__ = ["OrthoglideError"]


class OrthoglideError(Exception):
    """Base class of every error of the orthoglide-fmi packages."""
