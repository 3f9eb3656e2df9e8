"""The hot path of :class:`~orchestration.component.FmuComponent`: functions over preallocated
ctypes buffers that call the FMU's raw FMI functions (no FMPy wrapper, no per-call allocation),
made once per run by the masters' loops. The component provides ``_raw(call)`` (the function and
the instance), ``_status(call, status)`` and ``_fail(call, time, detail)`` (raise its FmuError)."""

from __future__ import annotations

from ctypes import PYFUNCTYPE, byref, c_double, c_uint, c_void_p, cast
from typing import Callable, Sequence

from fmpy.fmi3 import fmi3Boolean, fmi3Float64

__all__ = ["RawAccess", "Reinitializer", "holding_the_gil"]


def holding_the_gil(function):
    """The ctypes foreign function ``function`` (with its argtypes and restype) called without
    releasing the GIL: for a call of microseconds, in a process whose other threads take the GIL
    (a Dask worker's event loop), releasing and taking it back costs more than the call, and on a
    loaded machine the thread may wait for the GIL a whole time slice of the other thread.

    Parameters
    ----------
    function : ctypes foreign function
        An FMI function of a loaded FMU (FMPy's, with its prototype).
    """
    prototype = PYFUNCTYPE(function.restype, *(function.argtypes or ()))
    return prototype(cast(function, c_void_p).value)


class RawAccess:
    """Reader, writer and stepper functions of an instantiated FMI 2.0 or 3.0 component (a mixin
    of :class:`~orchestration.component.FmuComponent`)."""

    def real_reader(self, vrs: Sequence[int]) -> Callable[[], list[float]]:
        """A function returning the real values of ``vrs`` (one fmi2GetReal / fmi3GetFloat64 call,
        reused buffers).

        Parameters
        ----------
        vrs : sequence of int
            Value references.
        """
        call = self._calls["get_real"]
        function, component = self._raw(call)
        n = len(vrs)
        refs, values = (c_uint * n)(*vrs), (c_double * n)()
        counts = (n, n) if self.fmi_major == 3 else (n,)  # FMI 3 passes nValueReferences and nValues

        def read() -> list[float]:
            status = function(component, refs, counts[0], values, *counts[1:])
            if status > 1:
                self._status(call, status)
            return values[:]
        return read

    def real_writer(self, vrs: Sequence[int]) -> Callable[[Sequence[float]], None]:
        """A function setting the real values of ``vrs`` (one fmi2SetReal / fmi3SetFloat64 call,
        reused buffers).

        Parameters
        ----------
        vrs : sequence of int
            Value references.
        """
        call = self._calls["set_real"]
        function, component = self._raw(call)
        n = len(vrs)
        refs, values = (c_uint * n)(*vrs), (c_double * n)()
        counts = (n, n) if self.fmi_major == 3 else (n,)

        def write(new: Sequence[float]) -> None:
            values[:] = new
            status = function(component, refs, counts[0], values, *counts[1:])
            if status > 1:
                self._status(call, status)
        return write

    def stepper(self) -> Callable[[float, float], None]:
        """A function doing one fmi2DoStep / fmi3DoStep(t, h) (time kept for error messages)."""
        call = self._calls["do_step"]
        function, component = self._raw(call)
        if self.fmi_major == 2:
            def step(time: float, step_size: float) -> None:
                self.time = time
                status = function(component, time, step_size, 1)
                if status > 1:
                    self._status(call, status)
            return step
        event, terminate, early, last = fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64()
        outputs = (byref(event), byref(terminate), byref(early), byref(last))

        def step3(time: float, step_size: float) -> None:
            self.time = time
            status = function(component, time, step_size, True, *outputs)
            if status > 1:
                self._status(call, status)
            if terminate.value:  # the FMU asks to end the simulation (FMI 3.0 fmi3DoStep)
                self._fail(call, time, "the FMU set terminateSimulation")
        return step3

    def reinitializer(self) -> "Reinitializer":
        """Functions that reset the instance (fmi2Reset / fmi3Reset) and pass Initialization Mode,
        with the calls and arguments of ``reset`` and ``initialize``, one raw call each."""
        return Reinitializer(self)


class Reinitializer:
    """``reset()`` (fmi2Reset / fmi3Reset) and ``initialize(start_time, stop_time)`` [s] (set-up
    of the experiment, Initialization Mode entered and left; an error the FMU logged there raises
    as in :meth:`FmuComponent.initialize <orchestration.component.FmuComponent.initialize>`) of an
    instantiated component, through its raw FMI functions.

    Parameters
    ----------
    component : RawAccess
        The instantiated component.
    """

    def __init__(self, component: RawAccess):
        self.component = component
        calls = self.calls = component._calls
        reset, self.instance = component._raw(calls["reset"])
        self._reset = holding_the_gil(reset)
        self._enter = holding_the_gil(component._raw(calls["enter_init"])[0])
        self._leave = holding_the_gil(component._raw(calls["exit_init"])[0])
        self.fmi3 = component.fmi_major == 3
        self._setup = None if self.fmi3 else holding_the_gil(component._raw("fmi2SetupExperiment")[0])

    def _check(self, call: str, status: int) -> None:
        if status > 1:  # as FmuComponent.reset and .initialize say it
            self.component._call_failed(call, status)

    def reset(self) -> None:
        """Back to the state after instantiation (the start values)."""
        self.component._initialized = False
        self._check(self.calls["reset"], self._reset(self.instance))

    def initialize(self, start_time: float, stop_time: float) -> None:
        """Set up the experiment from ``start_time`` to ``stop_time`` [s] and pass Initialization Mode.

        Parameters
        ----------
        start_time, stop_time : float
            Start and end of the experiment [s].
        """
        component, instance = self.component, self.instance
        component.time = start_time
        if self.fmi3:
            self._check("fmi3EnterInitializationMode", self._enter(instance, False, 0.0, start_time, True, stop_time))
        else:
            self._check("fmi2SetupExperiment", self._setup(instance, 0, 0.0, start_time, 1, stop_time))
            self._check("fmi2EnterInitializationMode", self._enter(instance))
        logged = len(component.log)
        self._check(self.calls["exit_init"], self._leave(instance))
        component._initialized = True
        if any(m.startswith(("[ERROR]", "[FATAL]")) for m in component.log[logged:]):
            component._fail(self.calls["exit_init"], start_time, "the FMU logged errors during initialisation")
