"""The errors of the FMUs' shared plumbing (fmu_support).

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["CallRefused", "LoaderError", "ReadRefused", "StateFormatError"]


class LoaderError(OrthoglideError, RuntimeError):
    """The patched loader cannot be built here (the message says what is missing)."""


class CallRefused(OrthoglideError, ValueError):
    """An FMI call the FMU refuses with fmi2Error, its instance usable as the native twin's: a
    failed initialisation (the message names the parameter, its value and the allowed range) and
    the calls the native FMI layer refuses after it; the message is what the FMU logs.

    Raised from a pythonfmu callback. pythonfmu's loader answers any exception of a callback with
    fmi2Fatal; our patched loader (fmu_support/loader/pythonfmu-loader.patch, items 8 and 10)
    recognises this class by :attr:`fmi2_error` and answers fmi2Error with the message logged under
    category logStatusError, as the native twin does.
    """

    fmi2_error = True  # the loader's mark: look the name up there before renaming it


class ReadRefused(CallRefused):
    """An FMU's read refused (an output that is not finite, a wrong value reference); the message
    names the variable and its value. A getter's refusal: fmi2Error, as :class:`CallRefused`."""


class ParameterFixed(CallRefused):
    """A fixed parameter set after Initialization Mode: its setter does not know which FMI call
    set it, so the caller (``DescribedSlave._guarded``) refuses the call with the native text."""

    def __init__(self, name: str):
        super().__init__(name)
        self.name = name


class StateFormatError(OrthoglideError, ValueError):
    """A serialized FMU state that is not a valid state of this FMU (truncated, corrupted, of another
    model, build or format version, malformed): the message says what is wrong
    (fmu_support.state_format, docs/fmu-state.md)."""
