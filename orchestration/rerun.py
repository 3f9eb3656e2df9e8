"""One system's FMUs instantiated once and run again and again with new parameter values: a
campaign runs the same three FMUs thousands of times, and a fresh instance, its parameters set one
FMPy call at a time and its plan rebuilt cost more than the native closed loop itself.

A :class:`RerunnableSystem` takes its components from a :class:`~orchestration.pool.ComponentPool`,
instantiates them once and builds the master's plan and its C loop (:mod:`.c_loop`) once. A run
resets every instance (``fmi2Reset`` / ``fmi3Reset``: back to the state after instantiation, the
modelDescription's start values), sets the run's parameters in one raw FMI call per component and
type, passes Initialization Mode and runs the C loop: the FMI calls of a step and their order are
the master's, so the values are those of :meth:`~orchestration.master.Master.run` to the bit
(tests/orchestration/test_rerun.py). The run's time in the C loop is counted apart
(:attr:`RerunnableSystem.loop_seconds`, and the thread's CPU time there,
:attr:`RerunnableSystem.loop_cpu_seconds`), for the benchmarks' breakdown.

A failed run raises the :class:`~orchestration.errors.FmuError` of the failed call; the system is
then closed (its components are not given back to the pool) and a new one must be made.
"""

from __future__ import annotations

import math
import time
from ctypes import c_char_p, c_double, c_int, c_uint
from typing import Mapping

import numpy as np

from .c_loop import c_loop_library
from .component import INTEGER_TYPES, REAL_TYPES, FmuComponent
from .connections import check_connections
from .master import Master
from .parameter_types import INT32_MAX, INT32_MIN, convert_parameter
from .pool import ComponentPool
from .raw_access import holding_the_gil
from .system import SystemSpec

__all__ = ["RerunnableSystem"]


def _converted(label: str, value, fmi_type: str):
    """:func:`~orchestration.parameter_types.convert_parameter`, without its work for a float of a
    real or an int of an integer (that function returns those unchanged)."""
    kind = type(value)
    if (kind is float and fmi_type in REAL_TYPES) or (kind is int and fmi_type in INTEGER_TYPES
                                                      and INT32_MIN <= value <= INT32_MAX):
        return value
    return convert_parameter(label, value, fmi_type)


class _Writer:
    """Sets one component's parameters of known names: one raw FMI 2 call per type (FMI 3 through
    :meth:`FmuComponent.set_value`, one call per value)."""

    def __init__(self, component: FmuComponent, names):
        self.component, self.names = component, list(names)
        self.types = [component.variable(n).type for n in self.names]
        self.labels = [f"{component.name}.{n}" for n in self.names]
        self.groups = []  # (call, function, instance, ctypes value type, refs, positions)
        if component.fmi_major != 2:
            return
        kinds = (("set_real", REAL_TYPES, c_double), ("set_integer", INTEGER_TYPES, c_int),
                 ("set_boolean", ("Boolean",), c_int), ("set_string", ("String",), c_char_p))
        for call, types, ctype in kinds:
            positions = [i for i, t in enumerate(self.types) if t in types]
            if positions:
                name = component._calls[call]
                function, instance = component._raw(name)
                function = holding_the_gil(function)
                refs = (c_uint * len(positions))(*component.value_references([self.names[i] for i in positions]))
                self.groups.append((name, function, instance, ctype, refs, positions))

    def write(self, values: Mapping[str, object]) -> None:
        converted = [_converted(label, values[name], kind) for label, name, kind in zip(self.labels, self.names, self.types)]
        if self.component.fmi_major != 2:
            for name, value in zip(self.names, converted):
                self.component.set_value(name, value)
            return
        for call, function, instance, ctype, refs, positions in self.groups:
            picked = [converted[i] for i in positions]
            if ctype is c_char_p:
                picked = [str(v).encode("utf-8") for v in picked]
            status = function(instance, refs, len(positions), (ctype * len(positions))(*picked))
            if status > 1:  # as FmuComponent.set_value says it
                self.component._call_failed(call, status)


class RerunnableSystem:
    """The components of ``spec`` instantiated once, for many runs with other parameter values.

    Every run sets the parameters named in ``spec`` (the same names every run; their values
    change), as :meth:`Master.run <orchestration.master.Master.run>` would on fresh instances.

    Parameters
    ----------
    spec : SystemSpec
        Components (their parameters name the values every run sets) and connections.
    step_size : float
        Communication step h [s].
    pool : ComponentPool
        Where the loaded FMUs come from; they go back to it at :meth:`close`.
    exchange : {"ordered", "jacobi"}
        Data exchange at each communication point (:class:`~orchestration.master.Master`).

    Raises
    ------
    ValueError
        If the master's C loop is not available (no C compiler).
    FmuError
        If an FMU cannot be loaded or instantiated.
    """

    def __init__(self, spec: SystemSpec, step_size: float, pool: ComponentPool, exchange: str = "ordered"):
        self.master = Master(spec, step_size, exchange, reuse_extraction=True, pool=pool, loop="c")
        self.pool, self.spec, self.step_size = pool, spec, float(step_size)
        self.loop_seconds = self.loop_cpu_seconds = 0.0
        self._fresh = True
        self.components = self.master._load()
        try:
            self.master.warnings += check_connections(spec, self.components)
            order = self.master._order(self.components)
            self.ports, columns, _ = self.master._ports(self.components, order)
            self.columns = ["time", *columns]
            for port in self.ports:
                port.component.instantiate()
            first = self.master._operations(self.ports, "ordered")
            plan = first if exchange == "ordered" else self.master._operations(self.ports, exchange)
            self.c_loop = self.master._c_loop(self.ports, first, plan, len(columns))
            self.writers = [_Writer(p.component, spec.component(p.component.name).parameters) for p in self.ports]
            self.reinitializers = [p.component.reinitializer() for p in self.ports]
        except BaseException:
            self.close(reusable=False)
            raise

    def column(self, name: str) -> int:
        """Index of the column ``name`` (``time``, ``component.output``) in the rows of :meth:`run`.

        Parameters
        ----------
        name : str
            Column name.
        """
        return self.columns.index(name)

    def steps(self, stop_time: float, start_time: float = 0.0) -> int:
        """Communication steps from ``start_time`` to ``stop_time`` [s] (a run records one row more).

        Parameters
        ----------
        stop_time, start_time : float
            End and start of the run [s].
        """
        steps = round((stop_time - start_time) / self.step_size)
        if not (math.isfinite(stop_time - start_time) and steps > 0):
            raise ValueError(f"stop_time - start_time = {stop_time - start_time!r} s must be > 0")
        return steps

    def run(self, parameters: Mapping[str, Mapping[str, object]], stop_time: float,
            start_time: float = 0.0, rows: np.ndarray | None = None) -> np.ndarray:
        """One run from ``start_time`` to ``stop_time`` [s]: the rows (time, then every output
        [per column]), shape (steps + 1, columns).

        Parameters
        ----------
        parameters : mapping
            Component name -> {parameter name -> value}, the names of ``spec``'s parameters.
        stop_time, start_time : float
            End and start of the run [s].
        rows : numpy.ndarray, optional
            Where to write the rows [per column]: a C-contiguous float64 array of that shape
            (default: a new one). After a failed run its content is undefined.

        Raises
        ------
        FmuError
            A call failed; the system is closed (make a new one).
        """
        h = self.step_size
        steps = self.steps(stop_time, start_time)
        shape = (steps + 1, len(self.columns))
        if rows is None:
            rows = np.empty(shape)
        elif rows.shape != shape or rows.dtype != np.float64 or not rows.flags.c_contiguous:
            raise ValueError(f"rows must be a C-contiguous float64 array of shape {shape}")
        try:
            fresh, self._fresh = self._fresh, False
            for port, writer, reinitialize in zip(self.ports, self.writers, self.reinitializers):
                component = port.component
                component.log.clear()
                component.time = None
                if not fresh:  # the instance as after fmi2Instantiate, the start values restored
                    reinitialize.reset()
                writer.write(parameters[component.name])
                reinitialize.initialize(start_time, stop_time)
            started, cpu = time.perf_counter(), time.thread_time()
            self.c_loop.run(rows, start_time, h, 0, steps, steps)
            self.loop_seconds += time.perf_counter() - started
            self.loop_cpu_seconds += time.thread_time() - cpu
        except BaseException:
            self.close(reusable=False)
            raise
        return rows

    def close(self, reusable: bool = True) -> None:
        """Give the components back to the pool (closed instead if not ``reusable``).

        Parameters
        ----------
        reusable : bool
            Keep the loaded FMUs in the pool for later runs (False after a failure).
        """
        components, self.components = getattr(self, "components", {}), {}
        self.master._unload(components, reusable)
