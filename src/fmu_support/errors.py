"""The errors of the FMUs' shared plumbing (fmu_support).

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["LoaderError", "ReadRefused"]


class LoaderError(OrthoglideError, RuntimeError):
    """The patched loader cannot be built here (the message says what is missing)."""


class ReadRefused(OrthoglideError, ValueError):
    """An FMU's read refused (an output that is not finite, a wrong value reference); the message
    names the variable and its value.

    Raised from a pythonfmu getter callback. pythonfmu's loader answers any exception of a callback
    with fmi2Fatal; our patched loader (fmu_support/loader/pythonfmu-loader.patch) recognises this
    class by :attr:`fmi2_error` and answers fmi2Error with the message logged under category
    logStatusError, as the native twin does: the instance stays usable.
    """

    fmi2_error = True  # the loader's mark: look the name up there before renaming it
