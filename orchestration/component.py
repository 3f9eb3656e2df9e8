"""One co-simulation FMU instance behind a small typed API: variables by name, parameters with
type checks, every FMI status worse than OK turned into one exception naming the component, the
call and the simulation time, and the FMU's log kept for the message.

FMI 2.0 FMUs run through FMPy's ``FMU2Slave``, FMI 3.0 FMUs through ``FMU3Slave`` (chosen from the
modelDescription's fmiVersion). The API is the same for both: a Real of FMI 2 and a Float64 of
FMI 3 are both "real" here (:data:`REAL_TYPES`), an Integer and an Int32 both "integer". Where the
FMU is unzipped is :mod:`.extraction`'s concern.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Mapping, Sequence

from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from ctypes import c_void_p, cdll
from ctypes.util import find_library

from . import extraction
from .model_descriptions import model_description
from .parameter_types import convert_parameter
from .prototypes import memoized
from .raw_access import RawAccess
from .errors import FmuError

__all__ = ["FmuComponent", "FmuError", "STATUS_LABELS", "REAL_TYPES", "INTEGER_TYPES"]

STATUS_LABELS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
REAL_TYPES = ("Real", "Float64")  # FMI 2, FMI 3
INTEGER_TYPES = ("Integer", "Enumeration", "Int32")

# the FMI function behind each operation of this module, per FMI major version
_CALLS = {
    2: {"instantiate": "fmi2Instantiate", "get_real": "fmi2GetReal", "set_real": "fmi2SetReal",
        "set_integer": "fmi2SetInteger", "set_boolean": "fmi2SetBoolean", "set_string": "fmi2SetString",
        "enter_init": "fmi2EnterInitializationMode", "exit_init": "fmi2ExitInitializationMode",
        "do_step": "fmi2DoStep", "reset": "fmi2Reset"},
    3: {"instantiate": "fmi3InstantiateCoSimulation", "get_real": "fmi3GetFloat64", "set_real": "fmi3SetFloat64",
        "set_integer": "fmi3SetInt32", "set_boolean": "fmi3SetBoolean", "set_string": "fmi3SetString",
        "enter_init": "fmi3EnterInitializationMode", "exit_init": "fmi3ExitInitializationMode",
        "do_step": "fmi3DoStep", "reset": "fmi3Reset"},
}

_FMU2Slave, _FMU3Slave = memoized(FMU2Slave), memoized(FMU3Slave)  # FMPy's, loading faster (.prototypes)
_libc = cdll.LoadLibrary(find_library("c"))
_libc.calloc.restype = c_void_p


def _returned(status: int) -> str:
    """What a failed call's status says: ``the FMU returned Error (status 3)``."""
    name = STATUS_LABELS[status].capitalize() if 0 <= status < len(STATUS_LABELS) else "an illegal status"
    return f"the FMU returned {name} (status {status})"


class FmuComponent(RawAccess):
    """An FMI 2.0 or FMI 3.0 co-simulation FMU instantiated under ``name``.

    Parameters
    ----------
    name : str
        Instance name (also the prefix of its result columns).
    path : path
        The ``.fmu`` file.
    reuse_extraction : bool
        Share one unzipped copy of the FMU among the instances of this process (campaigns run many
        simulations per process); it is removed when the process exits instead of by :meth:`close`.
    """

    def __init__(self, name: str, path: str | Path, reuse_extraction: bool = False):
        self.name = name
        self.path = Path(path)
        if not self.path.is_file():
            raise FmuError(name, "load", None, f"{self.path} is not a file")
        try:
            self.model_description = model_description(self.path)
        except Exception as err:  # FMPy raises plain Exceptions for a bad archive or XML
            raise FmuError(name, "load", None, f"{self.path} is not a valid FMU: {err}") from err
        if self.model_description.coSimulation is None:
            raise FmuError(name, "load", None, f"{self.path} does not support co-simulation")
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.log: list[str] = []
        self.time: float | None = None
        self._reuse = reuse_extraction
        version = str(self.model_description.fmiVersion)
        if not version.startswith(("2.", "3.")):
            raise FmuError(name, "load", None, f"{self.path} is an FMI {version} FMU; FMI 2.0 and 3.0 are supported")
        self.fmi_major = int(version[0])
        self._calls = _CALLS[self.fmi_major]
        self._unzip_dir = extraction.extract(self.path, reuse_extraction)
        slave = _FMU2Slave if self.fmi_major == 2 else _FMU3Slave
        self._slave = slave(
            guid=self.model_description.guid,  # FMPy's name for FMI 3's instantiationToken too
            unzipDirectory=self._unzip_dir,
            modelIdentifier=self.model_description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self._callbacks = self._make_callbacks()
        self._instantiated = False
        self._initialized = False
        self._loaded = True  # FMPy loaded the library; close() unloads it once

    # -- variables -----------------------------------------------------------------------------
    def variable(self, name: str):
        """The FMPy ScalarVariable of ``name``; KeyError lists the available names.

        Parameters
        ----------
        name : str
            Variable name.
        """
        try:
            return self.variables[name]
        except KeyError:
            names = ", ".join(sorted(self.variables))
            raise KeyError(f"{self.name}: no variable {name!r} in {self.path.name}; available: {names}") from None

    def value_references(self, names: Iterable[str]) -> list[int]:
        """Value references of the variables ``names``, in order.

        Parameters
        ----------
        names : iterable of str
            Variable names.
        """
        return [self.variable(n).valueReference for n in names]

    def names_with(self, causality: str) -> list[str]:
        """Names of the variables of causality ``causality``, in modelDescription order.

        Parameters
        ----------
        causality : str
            ``"input"``, ``"output"``, ``"parameter"``, ...
        """
        return [v.name for v in self.model_description.modelVariables if v.causality == causality]

    def output_dependencies(self) -> dict[str, list[str] | None]:
        """Output name -> names of the inputs it depends on (None: undeclared, i.e. all)."""
        deps = {}
        for unknown in self.model_description.outputs:
            if unknown.dependencies is None:
                deps[unknown.variable.name] = None
            else:
                deps[unknown.variable.name] = [v.name for v in unknown.dependencies if v.causality == "input"]
        return deps

    # -- lifecycle -----------------------------------------------------------------------------
    def _log(self, status, message) -> None:
        label = STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status)
        self.log.append(f"[{label}] {message.decode('utf-8', 'replace') if message else ''}")

    def _make_callbacks(self):
        if self.fmi_major == 3:  # FMI 3 logger: (environment, status, category, message)
            return lambda env, status, category, message: self._log(status, message)

        def logger(env, instance, status, category, message):
            self._log(status, message)

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_libc.free)
        return callbacks

    def _call(self, call: str, function, *args):
        try:
            return function(*args)
        except FMICallException as err:  # FMPy's text repeats the call's name: say the status only
            raise FmuError(self.name, call, self.time, _returned(err.status), self.log) from err
        except Exception as err:
            raise FmuError(self.name, call, self.time, repr(err), self.log) from err

    def instantiate(self, logging_on: bool = True) -> None:
        """Instantiate the FMU (fmi2Instantiate / fmi3InstantiateCoSimulation), not visible.

        Parameters
        ----------
        logging_on : bool
            Ask the FMU to log (its messages go to :attr:`log`).
        """
        if not self._loaded:
            raise FmuError(self.name, self._calls["instantiate"], self.time, "the component is closed")
        if self.fmi_major == 3:
            # (visible, loggingOn, eventModeUsed, earlyReturnAllowed, logMessage)
            self._call(self._calls["instantiate"], self._slave.instantiate, False, logging_on, False, False,
                       self._callbacks)
        else:
            self._call("fmi2Instantiate", self._slave.instantiate, False, self._callbacks, logging_on)
        self._instantiated = True

    def set_parameters(self, values: Mapping[str, object]) -> None:
        """Set start values by name; the Python type must fit the variable's FMI type.

        Parameters
        ----------
        values : mapping of str to object
            Variable name -> value.
        """
        for name, value in values.items():
            self.set_value(name, value)

    def set_value(self, name: str, value: object) -> None:
        """Set one start value, converted to the variable's FMI type (:mod:`.parameter_types`).

        Parameters
        ----------
        name : str
            Variable name.
        value : object
            Start value, in the variable's unit; converted to its FMI type.
        """
        var = self.variable(name)
        vr = [var.valueReference]
        value = convert_parameter(f"{self.name}.{name}", value, var.type)
        fmi3 = self.fmi_major == 3
        calls = self._calls
        if var.type in REAL_TYPES:
            setter = self._slave.setFloat64 if fmi3 else self._slave.setReal
            self._call(f"{calls['set_real']}({name})", setter, vr, [value])
        elif var.type in INTEGER_TYPES:
            setter = self._slave.setInt32 if fmi3 else self._slave.setInteger
            self._call(f"{calls['set_integer']}({name})", setter, vr, [value])
        elif var.type == "Boolean":
            self._call(f"{calls['set_boolean']}({name})", self._slave.setBoolean, vr, [value])
        else:
            self._call(f"{calls['set_string']}({name})", self._slave.setString, vr, [value])

    def check_parameters(self, values: Mapping[str, object]) -> dict:
        """``values`` converted to their variables' FMI types, without any FMI call (before instantiation).

        Parameters
        ----------
        values : mapping of str to object
            Variable name -> value.
        """
        return {name: convert_parameter(f"{self.name}.{name}", value, self.variable(name).type)
                for name, value in values.items()}

    def initialize(self, start_time: float, stop_time: float | None = None) -> None:
        """Set up the experiment and pass Initialization Mode; an error the FMU logged there raises.

        Parameters
        ----------
        start_time : float
            Start of the experiment [s].
        stop_time : float or None
            End of the experiment [s], or None if open.
        """
        self.time = start_time
        if self.fmi_major == 3:  # FMI 3: the experiment is passed on entering Initialization Mode
            self._call("fmi3EnterInitializationMode", self._slave.enterInitializationMode, None, start_time,
                       stop_time)
        else:
            self._call("fmi2SetupExperiment", self._slave.setupExperiment, None, start_time, stop_time)
            self._call("fmi2EnterInitializationMode", self._slave.enterInitializationMode)
        logged = len(self.log)
        self._call(self._calls["exit_init"], self._slave.exitInitializationMode)
        self._initialized = True
        errors = [m for m in self.log[logged:] if m.startswith(("[ERROR]", "[FATAL]"))]
        if errors:
            # a user's FMU may report a bad parameter only through its logger (ours answer Error)
            raise FmuError(self.name, self._calls["exit_init"], start_time,
                           "the FMU logged errors during initialisation", self.log)

    def get_real(self, vrs: Sequence[int]) -> list[float]:
        """The real values of the value references ``vrs``.

        Parameters
        ----------
        vrs : sequence of int
            Value references.
        """
        getter = self._slave.getFloat64 if self.fmi_major == 3 else self._slave.getReal
        return self._call(self._calls["get_real"], getter, vrs)

    def set_real(self, vrs: Sequence[int], values: Sequence[float]) -> None:
        """Set the real values of the value references ``vrs``.

        Parameters
        ----------
        vrs : sequence of int
            Value references.
        values : sequence of float
            The values, each in its variable's unit [per variable].
        """
        setter = self._slave.setFloat64 if self.fmi_major == 3 else self._slave.setReal
        self._call(self._calls["set_real"], setter, vrs, values)

    def do_step(self, time: float, step_size: float) -> None:
        """One fmi2DoStep / fmi3DoStep from ``time`` over ``step_size``.

        Parameters
        ----------
        time : float
            Current communication point [s].
        step_size : float
            Communication step [s].
        """
        self.time = time
        self._call(self._calls["do_step"], self._slave.doStep, time, step_size)

    # -- hot path (RawAccess): the raw FMI functions, after instantiate -------------------------
    def _raw(self, name: str):
        if not self._instantiated:
            raise FmuError(self.name, name, self.time, "the FMU is not instantiated")
        return self._slave._functions[name], self._slave.component

    def _status(self, call: str, status: int) -> None:
        label = STATUS_LABELS[status] if 0 <= status < len(STATUS_LABELS) else str(status)
        raise FmuError(self.name, call, self.time, f"{call} returned {label}", self.log)

    def _call_failed(self, call: str, status: int) -> None:
        """Raise the FmuError of a raw call that returned ``status``, worded as :meth:`_call` words it."""
        raise FmuError(self.name, call, self.time, _returned(status), self.log)

    def _fail(self, call: str, time: float, detail: str) -> None:
        raise FmuError(self.name, call, time, detail, self.log)

    def reset(self) -> None:
        """Reset the instance (fmi2Reset / fmi3Reset) to the state after instantiation."""
        self._call(self._calls["reset"], self._slave.reset)
        self._initialized = False

    def release(self) -> None:
        """Terminate (if initialised) and free the instance, but keep the library loaded and its
        files, for a fresh :meth:`instantiate` (:class:`~orchestration.pool.ComponentPool`).

        FMPy's ``freeInstance`` also unloads the library; here only ``fmi2FreeInstance`` /
        ``fmi3FreeInstance`` is called. Never raises, like :meth:`close`.
        """
        if not self._reuse:
            raise ValueError(f"{self.name}: release() needs reuse_extraction=True (its files are removed "
                             "with the instance otherwise); use close()")
        self._end(unload=False)

    def close(self) -> None:
        """Terminate (if initialised) and free the instance, then remove the extracted files.

        Never raises: it runs on failure paths too, where the FMU may already be in an error state.
        """
        try:
            self._end(unload=True)
        finally:
            if not self._reuse:
                extraction.remove(self._unzip_dir)

    def _end(self, unload: bool) -> None:
        """Terminate (if initialised), free the instance (if any) and, with ``unload``, the library;
        every failure is ignored (the FMU may be in an error state already)."""
        free_instance = self._slave.fmi3FreeInstance if self.fmi_major == 3 else self._slave.fmi2FreeInstance
        steps = [(self._initialized, self._slave.terminate, ()),
                 (self._instantiated, free_instance, (self._slave.component,)),
                 (unload and self._loaded, self._slave.freeLibrary, ())]
        try:
            for due, call, args in steps:
                if due:
                    try:
                        call(*args)
                    except Exception:
                        pass
        finally:
            self._initialized = self._instantiated = False
            self._loaded = self._loaded and not unload

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
