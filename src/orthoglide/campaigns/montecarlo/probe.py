"""The environment probe sent to every worker before a campaign. It travels by value (its code, not
a reference to this module), so it runs on a worker that lacks this package and reports that,
instead of the worker failing to unpickle a task (which, in Dask, closes the worker)."""

from __future__ import annotations

import builtins
import types

__all__ = ["probe_worker", "detached"]

_NOT_A_MODULE = "__orthoglide_worker_probe__"


def detached(function: types.FunctionType) -> types.FunctionType:
    """A copy of ``function`` (which must use no module-level names) whose module cannot be
    imported: pickle then refuses it by reference and Dask's fallback, cloudpickle, sends its code."""
    return types.FunctionType(function.__code__, {"__builtins__": builtins, "__name__": _NOT_A_MODULE},
                              function.__name__)


def probe_worker() -> dict:
    """On a worker: its :func:`~.environment.describe_environment`, or ``{"error": ...}`` if the
    package cannot be imported there. Imports nothing at module level (it must unpickle anywhere)."""
    try:
        from orthoglide.campaigns.montecarlo.environment import describe_environment
    except Exception as err:  # ImportError, or a broken install
        return {"error": f"{type(err).__name__}: {err}"}
    return describe_environment()
