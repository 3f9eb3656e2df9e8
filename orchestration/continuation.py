"""Saving a running co-simulation as a :class:`~orchestration.checkpoint.Checkpoint`, and checking
and restoring one before a run continues from it (:meth:`orchestration.master.Master.run` with
``save_at`` or ``restart``; docs/checkpoint.md).

A checkpoint is taken at a communication point before its exchange: every FMU has stepped to T,
no input of T is set. The FMU states and the step index are then the whole co-simulation: the
master's value cache is refilled at every point before any of its values is set as an input (each
output is read before an input that it feeds is set, in both exchanges), so the master keeps
nothing of its own between points. Nor does a continuation call an FMU between the restore and the
first exchange: setting the inputs of T - h again, values the state holds already, is not neutral
(it makes a controller evaluate its law again on the next read: measured, 86 N on a CTC force at T
in the Jacobi exchange).
"""

from __future__ import annotations

from typing import Mapping, Sequence

from .checkpoint import Checkpoint, ComponentState, file_sha256, identity_problems
from .errors import CheckpointError
from .fmu_state import require_state_support, restore_state, save_state

__all__ = ["capture", "check_restart", "restore"]


def capture(components: Sequence, step: int, start_time: float, step_size: float, exchange: str,
            columns: Sequence[str], units: Mapping, application: Mapping) -> Checkpoint:
    """The checkpoint of the initialised ``components`` (FmuComponent, in step order) at ``step``.

    Parameters
    ----------
    components : sequence of FmuComponent
        The running instances, in step order.
    step : int
        Step index n of T = start_time + n·step_size.
    start_time : float
        t0 [s].
    step_size : float
        h [s].
    exchange : str
        The master's exchange.
    columns : sequence of str
        The run's output columns.
    units : mapping
        Column -> unit.
    application : mapping
        The caller's record (JSON-serializable).
    """
    states = []
    for c in components:
        md = c.model_description
        states.append(ComponentState(c.name, str(md.fmiVersion), md.modelName, md.guid, c.path.name,
                                     file_sha256(c.path), save_state(c)))
    return Checkpoint(step, start_time, step_size, exchange, tuple(columns), dict(units), tuple(states),
                      dict(application))


def check_restart(checkpoint: Checkpoint, components: Sequence, start_time: float, step_size: float,
                  exchange: str, steps: int, columns: Sequence[str]) -> None:
    """Raise :class:`CheckpointError` unless ``checkpoint`` continues this system: the same
    components (FMU files), grid, exchange and columns, and a stop after its time.

    Parameters
    ----------
    checkpoint : Checkpoint
        The checkpoint.
    components : sequence of FmuComponent
        The loaded components of the system.
    start_time : float
        t0 [s] of the run.
    step_size : float
        h [s].
    exchange : str
        The master's exchange.
    steps : int
        Steps from t0 to the stop time.
    columns : sequence of str
        The run's value-cache columns.
    """
    require_state_support(components, "cannot restart from a checkpoint")
    problems = identity_problems(checkpoint, components)
    if problems:
        raise CheckpointError("the checkpoint holds the states of other FMUs: " + "; ".join(problems))
    if (checkpoint.start_time, checkpoint.step_size) != (start_time, step_size):
        raise CheckpointError(f"the checkpoint's grid is t0 = {checkpoint.start_time!r} s, h = "
                              f"{checkpoint.step_size!r} s; this run's t0 = {start_time!r} s, h = {step_size!r} s")
    if checkpoint.exchange != exchange:
        raise CheckpointError(f"the checkpoint was saved in the {checkpoint.exchange} exchange, this run is "
                              f"{exchange}")
    if tuple(columns) != checkpoint.columns:
        raise CheckpointError("the checkpoint's value cache has other columns than this system's outputs")
    if not checkpoint.step < steps:
        raise CheckpointError(f"stop_time = {start_time + steps * step_size!r} s must be after the checkpoint's "
                              f"time {checkpoint.time!r} s (at least one step of {step_size!r} s)")


def restore(checkpoint: Checkpoint, components: Sequence) -> None:
    """Set every initialised component to its state in ``checkpoint``.

    Parameters
    ----------
    checkpoint : Checkpoint
        The checkpoint, checked by :func:`check_restart`.
    components : sequence of FmuComponent
        The initialised instances.
    """
    for component in components:
        component.time = checkpoint.time
        restore_state(component, checkpoint.component(component.name).state)
