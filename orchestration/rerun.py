"""One system's FMUs instantiated once and run again and again with new parameter values: a
campaign runs the same three FMUs thousands of times, and a fresh instance, its parameters set one
FMPy call at a time and its plan rebuilt cost more than the native closed loop itself.

A :class:`RerunnableSystem` takes its components from a :class:`~orchestration.pool.ComponentPool`,
instantiates them once and builds the master's plan and its C loop (:mod:`.c_loop`) once. A run
resets every instance (``fmi2Reset`` / ``fmi3Reset``: back to the state after instantiation, the
modelDescription's start values), sets the run's parameters in one raw FMI call per component and
type, passes Initialization Mode and runs the C loop: the FMI calls of a step and their order are
the master's, so the values are those of :meth:`~orchestration.master.Master.run` to the bit
(tests/orchestration/test_rerun.py). A component given the same parameter values and times as an
earlier run is instead set back to the state it had after that run's initialisation
(:mod:`.kept_states`; the trajectory generator's and the controller's parameters are the same in
most of a campaign's runs). The run's time in the C loop is counted apart
(:attr:`RerunnableSystem.loop_seconds`, and the thread's CPU time there,
:attr:`RerunnableSystem.loop_cpu_seconds`), for the benchmarks' breakdown.

A failed run raises the :class:`~orchestration.errors.FmuError` of the failed call; the system is
then closed (its components are not given back to the pool) and a new one must be made.
"""

from __future__ import annotations

import math
import time
from typing import Mapping

import numpy as np

from .c_loop import c_loop_library
from .connections import check_connections
from .kept_states import KeptStates, can_keep_states, state_key
from .master import Master
from .parameter_writer import ParameterWriter
from .pool import ComponentPool
from .system import SystemSpec

__all__ = ["RerunnableSystem", "RunSetup"]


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
    keep_states : bool
        Keep each component's state after initialisation (if its FMU can get and set its state)
        and set it again, instead of a reset and Initialization Mode, for a later run with the
        same parameter values and times (:mod:`.kept_states`).

    Raises
    ------
    ValueError
        If the master's C loop is not available (no C compiler).
    FmuError
        If an FMU cannot be loaded or instantiated.
    """

    def __init__(self, spec: SystemSpec, step_size: float, pool: ComponentPool, exchange: str = "ordered",
                 keep_states: bool = True):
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
            self.writers = [ParameterWriter(p.component, spec.component(p.component.name).parameters) for p in self.ports]
            self.reinitializers = [p.component.reinitializer() for p in self.ports]
            self.kept = [KeptStates(p.component) if keep_states and can_keep_states(p.component) else None
                         for p in self.ports]
        except BaseException:
            self.close(reusable=False)
            raise

    def index(self, component: str) -> int:
        """Position of the component named ``component`` in the step order.

        Parameters
        ----------
        component : str
            Instance name.
        """
        for i, port in enumerate(self.ports):
            if port.component.name == component:
                return i
        raise KeyError(f"no component {component!r} in the system")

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

    def setup(self, parameters: Mapping[str, Mapping[str, object]], stop_time: float,
              start_time: float = 0.0) -> "RunSetup":
        """A run's parameter values converted to the FMUs' types, for :meth:`run_setup` (as many
        times as wanted, and as the base of runs that change a few values: :meth:`RunSetup.changed`).

        Parameters
        ----------
        parameters : mapping
            Component name -> {parameter name -> value}, the names of ``spec``'s parameters.
        stop_time, start_time : float
            End and start of the run [s].
        """
        steps = self.steps(stop_time, start_time)
        values = [w.convert(parameters[p.component.name]) for p, w in zip(self.ports, self.writers)]
        return RunSetup(self, values, float(start_time), float(stop_time), steps)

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
        return self.run_setup(self.setup(parameters, stop_time, start_time), rows)

    def run_setup(self, setup: "RunSetup", rows: np.ndarray | None = None) -> np.ndarray:
        """:meth:`run` with the values of ``setup`` (from :meth:`setup` of this system).

        Parameters
        ----------
        setup : RunSetup
            The run's converted parameter values and times.
        rows : numpy.ndarray, optional
            Where to write the rows [per column], as in :meth:`run`.

        Raises
        ------
        FmuError
            A call failed; the system is closed (make a new one).
        """
        if setup.system is not self:
            raise ValueError("the run's set-up was made by another system")
        start_time, stop_time, steps = setup.start_time, setup.stop_time, setup.steps
        shape = (steps + 1, len(self.columns))
        if rows is None:
            rows = np.empty(shape)
        elif rows.shape != shape or rows.dtype != np.float64 or not rows.flags.c_contiguous:
            raise ValueError(f"rows must be a C-contiguous float64 array of shape {shape}")
        try:
            fresh, self._fresh = self._fresh, False
            for i, (port, writer, reinitialize, kept) in enumerate(zip(self.ports, self.writers, self.reinitializers,
                                                                       self.kept)):
                component = port.component
                component.log.clear()
                component.time = None
                key = setup.key(i) if kept is not None and kept.in_use else None
                if key is not None and kept.restore(key):  # as initialised by an earlier run
                    component.time = start_time
                    continue
                if not fresh:  # the instance as after fmi2Instantiate, the start values restored
                    reinitialize.reset()
                writer.write(setup.values[i])
                reinitialize.initialize(start_time, stop_time)
                if key is not None:
                    kept.keep(key)
            started, cpu = time.perf_counter(), time.thread_time()
            self.c_loop.run(rows, start_time, self.step_size, 0, steps, steps)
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
        for kept in getattr(self, "kept", ()):
            if kept is not None:
                kept.free()
        self.kept = []
        components, self.components = getattr(self, "components", {}), {}
        self.master._unload(components, reusable)


class RunSetup:
    """One run's parameter values, converted to the FMUs' types once (per component, in the order
    of its writer's names), and its start and stop time [s]; made by :meth:`RerunnableSystem.setup`.
    The state keys (:func:`~orchestration.kept_states.state_key`) are made on first use and kept.

    Parameters
    ----------
    system : RerunnableSystem
        The system whose components the values are for.
    values : list of list
        Per component in step order, its converted parameter values [in their units].
    start_time, stop_time : float
        Start and end of the run [s].
    steps : int
        Communication steps of the run.
    """

    __slots__ = ("system", "values", "start_time", "stop_time", "steps", "_keys")

    def __init__(self, system: RerunnableSystem, values: list, start_time: float, stop_time: float, steps: int):
        self.system, self.values = system, values
        self.start_time, self.stop_time, self.steps = start_time, stop_time, steps
        self._keys: list = [None] * len(values)

    def key(self, index: int) -> bytes:
        """The state key of the ``index``-th component (in step order).

        Parameters
        ----------
        index : int
            Position of the component in the step order.
        """
        key = self._keys[index]
        if key is None:
            key = self._keys[index] = state_key(self.values[index], self.start_time, self.stop_time)
        return key

    def changed(self, component: str, values: Mapping[str, object]) -> "RunSetup":
        """This set-up with ``values`` (parameter name -> value) of ``component`` changed; the
        other components' values and keys are shared, not copied.

        Parameters
        ----------
        component : str
            Instance name of the component.
        values : mapping
            Some of its parameters, by name, with their new values.
        """
        index = self.system.index(component)
        writer = self.system.writers[index]
        converted = list(self.values[index])
        for name, value in values.items():
            converted[writer.position(name)] = writer.converted(name, value)
        other = RunSetup(self.system, list(self.values), self.start_time, self.stop_time, self.steps)
        other.values[index] = converted
        other._keys = list(self._keys)
        other._keys[index] = None
        return other
