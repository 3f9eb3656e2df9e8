"""The errors of the master: a malformed system, a parameter of the wrong type, a failed FMU, a
checkpoint that cannot be written or continued.

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from typing import Sequence

from orthoglide_errors import OrthoglideError

__all__ = ["SpecError", "ParameterTypeError", "FmuError", "CheckpointError"]


class SpecError(OrthoglideError, ValueError):
    """A system description is malformed (the message names the offending entry)."""


class ParameterTypeError(OrthoglideError, ValueError):
    """A parameter value does not fit the FMI type its FMU declares."""


class FmuError(OrthoglideError, RuntimeError):
    """An FMI call failed or an FMU is unusable; the message names component, call and time.

    Parameters
    ----------
    component : str
        Name of the component.
    call : str
        The FMI call that failed (or ``"load"``).
    time : float or None
        Simulation time of the failure [s], None before the experiment.
    detail : str
        What went wrong.
    log : sequence of str
        The FMU's log; its last 8 lines join the message.
    """

    def __init__(self, component: str, call: str, time: float | None, detail: str, log: Sequence[str] = ()):
        where = f" at t = {time:.6g} s" if time is not None else ""
        text = f"{component}: {call} failed{where}: {detail}"
        if log:
            text += "\n  FMU log:\n    " + "\n    ".join(log[-8:])
        super().__init__(text)
        self.component, self.call, self.time, self.detail = component, call, time, detail
        self.log = list(log)


class CheckpointError(OrthoglideError, ValueError):
    """A checkpoint cannot be saved or continued: a damaged or foreign file, FMUs other than the
    checkpoint's, a save time off the grid or outside the run, an FMU that cannot serialize its
    state (the message names the file or the setting, its value and what is allowed)."""
