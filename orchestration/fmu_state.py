"""An instance's FMU state as bytes, through FMPy: get, serialize and free to save it; deserialize,
set and free to restore it (FMI 2.0 ``fmi2GetFMUstate`` ... ``fmi2DeSerializeFMUstate``, FMI 3.0
``fmi3GetFMUState`` ... ``fmi3DeserializeFMUState``).

The bytes are the FMU's own serialized format, opaque to the master (ours: docs/fmu-state.md); a
failed call raises :class:`~orchestration.errors.FmuError` with the FMU's log, as every other call
of :class:`~orchestration.component.FmuComponent`.
"""

from __future__ import annotations

from .component import FmuComponent
from .errors import CheckpointError

__all__ = ["state_support", "require_state_support", "save_state", "restore_state"]

_CALLS = {2: ("fmi2GetFMUstate", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate", "fmi2SetFMUstate",
              "fmi2FreeFMUstate"),
          3: ("fmi3GetFMUState", "fmi3SerializeFMUState", "fmi3DeserializeFMUState", "fmi3SetFMUState",
              "fmi3FreeFMUState")}
_FLAGS = {2: ("canGetAndSetFMUstate", "canSerializeFMUstate"), 3: ("canGetAndSetFMUState", "canSerializeFMUState")}


def state_support(component: FmuComponent) -> list[str]:
    """The capability flags ``component``'s modelDescription leaves false (empty: it can save and
    restore a serialized state), under the names of its FMI version.

    Parameters
    ----------
    component : FmuComponent
        A loaded FMU.
    """
    cs = component.model_description.coSimulation
    names = _FLAGS[component.fmi_major]
    return [name for name, value in zip(names, (cs.canGetAndSetFMUstate, cs.canSerializeFMUstate)) if not value]


def require_state_support(components, purpose: str) -> None:
    """Raise :class:`CheckpointError` naming every one of ``components`` that does not declare both
    state flags.

    Parameters
    ----------
    components : iterable of FmuComponent
        Loaded FMUs.
    purpose : str
        What needs the state, for the message.
    """
    lacking = [f"{c.name} ({c.path.name}, FMI {c.fmi_major}.0) declares "
               f"{' and '.join(f'{m}=false' for m in state_support(c))}" for c in components if state_support(c)]
    if lacking:
        raise CheckpointError(f"{purpose}: {'; '.join(lacking)} (a state that cannot be saved or restored)")


def save_state(component: FmuComponent) -> bytes:
    """The serialized FMU state of the instance now (get, serialize, free).

    Parameters
    ----------
    component : FmuComponent
        An initialised instance.
    """
    get, serialize, _, _, free = _CALLS[component.fmi_major]
    slave = component._slave
    state = component._call(get, slave.getFMUState)
    try:
        return bytes(component._call(serialize, slave.serializeFMUState, state))
    finally:
        component._call(free, slave.freeFMUState, state)


def restore_state(component: FmuComponent, blob: bytes) -> None:
    """Set the instance to the serialized FMU state ``blob`` (deserialize, set, free).

    Parameters
    ----------
    component : FmuComponent
        An initialised instance of the FMU that serialized ``blob``.
    blob : bytes
        A state from :func:`save_state`.
    """
    _, _, deserialize, set_state, free = _CALLS[component.fmi_major]
    slave = component._slave
    state = component._call(deserialize, slave.deserializeFMUState, blob)
    try:
        component._call(set_state, slave.setFMUState, state)
    finally:
        component._call(free, slave.freeFMUState, state)
