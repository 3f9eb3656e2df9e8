"""The states an instance had right after Initialization Mode, kept in the FMU's memory and set
again instead of resetting and initialising it anew for a run with the same parameter values.

A campaign runs each FMU thousands of times; most of its runs give the trajectory generator and
the controller the same parameters (only the plant's change from one drawn plant to the next).
Initialising the trajectory generator checks the figure's feasibility, which costs about a tenth
of a native closed loop. An FMU that declares ``canGetAndSetFMUstate`` (FMI 3.0:
``canGetAndSetFMUState``) can give its state after initialisation (``fmi2GetFMUstate``) and be set
back to it (``fmi2SetFMUstate``): the same state, so the same run to the bit, as the state format
holds everything a step reads (docs/fmu-state.md).

The key of a kept state is every parameter value set before initialisation (as the FMU was given
it: a float by its exact bits, so 0.0 and -0.0 differ) and the experiment's start and stop time.
At most :data:`KEPT_PER_INSTANCE` states are kept per instance, the first ones made; the others
are not kept. A plant whose parameters change every run fills its few places once and then only
misses: after :data:`UNUSED_RUNS` runs with its places full and none of its states set again, its
runs are no longer keyed (:attr:`KeptStates.in_use`). :meth:`KeptStates.free` gives the states
back to the FMU before its instance is freed.
"""

from __future__ import annotations

import pickle
from ctypes import byref, c_void_p
from typing import Sequence

from .raw_access import holding_the_gil

__all__ = ["KeptStates", "KEPT_PER_INSTANCE", "UNUSED_RUNS", "can_keep_states", "state_key"]

KEPT_PER_INSTANCE = 4  # a setting's tracking and load-step runs need two; a plant's are never reused
UNUSED_RUNS = 16  # runs after the places are full with no kept state set again: stop keying them
_PROTOCOL = 4  # a fixed pickle protocol: the same key for the same values on every Python
_CALLS = {2: ("fmi2GetFMUstate", "fmi2SetFMUstate", "fmi2FreeFMUstate"),
          3: ("fmi3GetFMUState", "fmi3SetFMUState", "fmi3FreeFMUState")}


def state_key(values: Sequence[object], start_time: float, stop_time: float) -> bytes:
    """The exact identity of a set-up: ``values`` and the start and stop time [s], pickled (a
    float by its 8 bytes, so 0.0 and -0.0 differ; an int, a bool and a float of one value differ).

    Parameters
    ----------
    values : sequence
        The parameter values as the FMU is given them.
    start_time, stop_time : float
        The experiment's start and end [s].

    Examples
    --------
    >>> state_key([0.0], 0.0, 1.0) == state_key([-0.0], 0.0, 1.0)
    False
    """
    return pickle.dumps((tuple(values), float(start_time), float(stop_time)), protocol=_PROTOCOL)


def can_keep_states(component) -> bool:
    """Whether ``component``'s modelDescription declares that it can get and set its state.

    Parameters
    ----------
    component : orchestration.component.FmuComponent
        A loaded FMU.
    """
    cs = component.model_description.coSimulation
    return bool(cs.canGetAndSetFMUstate)


class KeptStates:
    """The post-initialisation states of one instantiated component, by :func:`state_key`.

    Parameters
    ----------
    component : orchestration.component.FmuComponent
        An instantiated component that can get and set its state (:func:`can_keep_states`).
    """

    def __init__(self, component):
        self.component = component
        self.calls = _CALLS[component.fmi_major]
        get, set_, free = (component._raw(name) for name in self.calls)
        self.instance = get[1]
        self._get, self._set, self._free = (holding_the_gil(f) for f, _ in (get, set_, free))
        self._states: dict[bytes, c_void_p] = {}
        self.in_use = True  # False once the kept states proved useless (module docstring)
        self.hits = 0  # runs that started from a kept state
        self._misses_when_full = 0

    def __len__(self) -> int:
        return len(self._states)

    def restore(self, key: bytes) -> bool:
        """Set the instance to the state kept under ``key``; False if none is kept.

        Parameters
        ----------
        key : bytes
            A :func:`state_key`.
        """
        state = self._states.get(key)
        if state is None:
            if len(self._states) >= KEPT_PER_INSTANCE and not self.hits:
                self._misses_when_full += 1
                self.in_use = self._misses_when_full < UNUSED_RUNS
            return False
        self.hits += 1
        status = self._set(self.instance, state)
        if status > 1:  # as the component's own calls say it
            self.component._call_failed(self.calls[1], status)
        self.component._initialized = True
        return True

    def keep(self, key: bytes) -> None:
        """Keep the instance's state now under ``key`` (if there is room).

        Parameters
        ----------
        key : bytes
            A :func:`state_key`.
        """
        if key in self._states or len(self._states) >= KEPT_PER_INSTANCE:
            return
        state = c_void_p()
        status = self._get(self.instance, byref(state))
        if status > 1:
            self.component._call_failed(self.calls[0], status)
        self._states[key] = state

    def free(self) -> None:
        """Give every kept state back to the FMU (before its instance is freed); never raises."""
        states, self._states = self._states, {}
        for state in states.values():
            try:
                self._free(self.instance, byref(state))
            except Exception:  # noqa: BLE001 - the instance is freed next anyway
                pass
