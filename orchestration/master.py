"""The master algorithm: load the FMUs of a :class:`~orchestration.system.SystemSpec`, check and
order the connections, and step every FMU at one communication step on the grid
``t_k = t0 + k·h``.

Exchange at each communication point (``exchange="ordered"``, the default): first every output
that depends on no input (the plant's, the trajectory's), then, component by component in the
order of the direct-feedthrough graph declared in the modelDescriptions, set its inputs and read
its feedthrough outputs. So the controller's output at t_k uses the plant's output at t_k: no
sample of delay is added. ``exchange="jacobi"`` reproduces a Jacobi host (ecos, libcosim, FMPy's
``simulate_ssp``): read every output, then set every input, which adds one sample of delay on every
feedthrough path. Like those hosts, which propagate values through the initialisation, it
exchanges in dependency order at t0 and in the Jacobi way from the first step on.

The exchange of a communication point is a list of operations (read outputs into the value
cache, set inputs from it: :meth:`Master._operations`). :meth:`Master._run_in_python` runs them
step by step, the reference loop; by default the same operations run in C (:mod:`.c_loop`: the
same FMI calls in the same order, equal to the bit), the Python loop where the C one cannot be
built.

Any FMI status worse than Warning stops the run; every instance is terminated and freed, and the
rows recorded so far are kept in the result together with the error.

Checkpoints (:mod:`.continuation`, docs/checkpoint.md): ``run(save_at=T, on_save=f)`` hands ``f``
every FMU's serialized state at the point T before its exchange and goes on; ``run(restart=c)``
restores those states in fresh instances after their initialisation and continues on the same grid
from T, equal to the uninterrupted run from T on to the bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import continuation
from .c_loop import CHUNK_STEPS, MAX_VALUES, CLoop, c_loop_library
from .checkpoint import Checkpoint, grid_step
from .connections import check_connections
from .component import REAL_TYPES, FmuComponent, FmuError
from .fmu_state import require_state_support
from .interrupts import deferred_interrupt
from .pool import ComponentPool
from .results import Recorder, SimulationResult
from .system import SpecError, SystemSpec

__all__ = ["Master", "simulate", "EXCHANGES", "LOOPS"]

EXCHANGES = ("ordered", "jacobi")
LOOPS = ("auto", "c", "python")
Progress = Callable[[int, int], None]
Saver = Callable[[Checkpoint], None]


@dataclass
class _Port:
    """Value references of one component, with cache indices of the connected sources."""

    component: FmuComponent
    state_vrs: list[int]
    state_slots: list[int]
    feedthrough_vrs: list[int]
    feedthrough_slots: list[int]
    input_vrs: list[int]
    input_sources: list[int]
    late_vrs: list[int]
    late_sources: list[int]


class Master:
    """Co-simulation of ``spec`` with communication step ``step_size`` [s].

    Parameters
    ----------
    spec : SystemSpec
        Components and connections.
    step_size : float
        Communication step h [s] (the controllers' sample time).
    exchange : {"ordered", "jacobi"}
        Data exchange at each communication point (module docstring).
    reuse_extraction : bool
        Unzip each FMU once per process and reuse it over runs (:class:`FmuComponent`).
    pool : ComponentPool, optional
        Take the loaded FMUs from this pool and give them back after the run (a campaign's many
        runs in one process load each FMU once; every run still gets fresh instances).
    loop : {"auto", "c", "python"}
        Who runs the communication steps: ``"python"`` the loop of :meth:`_run_in_python`; ``"c"``
        the same loop compiled (:mod:`.c_loop`, built with the system C compiler; equal to the bit);
        ``"auto"`` (default) C where it can, else Python.
    """

    def __init__(self, spec: SystemSpec, step_size: float, exchange: str = "ordered",
                 reuse_extraction: bool = False, pool: ComponentPool | None = None, loop: str = "auto"):
        if not (isinstance(step_size, (int, float)) and math.isfinite(step_size) and step_size > 0):
            raise ValueError(f"step_size = {step_size!r} s must be a finite number > 0")
        if exchange not in EXCHANGES:
            raise ValueError(f"exchange = {exchange!r}; allowed: {', '.join(EXCHANGES)}")
        if loop not in LOOPS:
            raise ValueError(f"loop = {loop!r}; allowed: {', '.join(LOOPS)}")
        self.loop = loop
        self.spec = spec
        self.step_size = float(step_size)
        self.exchange = exchange
        self.reuse_extraction = reuse_extraction
        self.pool = pool
        self.warnings: list[str] = []

    # -- set-up --------------------------------------------------------------------------------
    def _load(self) -> dict[str, FmuComponent]:
        components = {}
        try:
            for c in self.spec.components:
                components[c.name] = (self.pool.acquire(c.name, c.path) if self.pool is not None
                                      else FmuComponent(c.name, c.path, self.reuse_extraction))
        except BaseException:
            self._unload(components, reusable=False)
            raise
        return components

    def _unload(self, components, reusable: bool) -> None:
        for comp in components.values():
            if self.pool is not None:
                self.pool.give_back(comp, reusable)
            else:
                comp.close()

    def _order(self, components) -> list[str]:
        """Topological order of the feedthrough graph; an algebraic loop is an error."""
        needs: dict[str, set[str]] = {name: set() for name in components}
        for con in self.spec.connections:
            deps = components[con.dst_component].output_dependencies()
            if any(d is None or con.dst_variable in d for d in deps.values()):
                needs[con.dst_component].add(con.src_component)
        order, done = [], set()
        while len(order) < len(needs):
            ready = [n for n in needs if n not in done and needs[n] <= done]
            if not ready:
                loop = sorted(n for n in needs if n not in done)
                raise SpecError(f"algebraic loop through the direct-feedthrough outputs of {loop}: every "
                                "one needs another's output of the same communication point (check the "
                                "ModelStructure/Outputs dependencies of these FMUs)")
            ready.sort(key=[c.name for c in self.spec.components].index)
            order.extend(ready)
            done.update(ready)
        return order

    def _ports(self, components, order) -> tuple[list[_Port], list[str], dict]:
        columns, units, slot = [], {}, {}
        ports = []
        for name in order:
            comp = components[name]
            deps = comp.output_dependencies()
            state, through = [], []
            for out in comp.names_with("output"):
                var = comp.variable(out)
                if var.type not in REAL_TYPES:
                    continue
                slot[(name, out)] = len(columns)
                columns.append(f"{name}.{out}")
                units[f"{name}.{out}"] = var.unit
                (state if deps.get(out) == [] else through).append(out)
            incoming = [c for c in self.spec.connections if c.dst_component == name]
            # inputs that some output depends on are set before those outputs are read; the others
            # (e.g. every input of the plant) once every output of the point is known
            early = [c for c in incoming
                     if any(d is None or c.dst_variable in d for d in deps.values())]
            late = [c for c in incoming if c not in early]
            ports.append(_Port(
                comp,
                comp.value_references(state), [slot[(name, o)] for o in state],
                comp.value_references(through), [slot[(name, o)] for o in through],
                comp.value_references([c.dst_variable for c in early]),
                [(c.src_component, c.src_variable) for c in early],
                comp.value_references([c.dst_variable for c in late]),
                [(c.src_component, c.src_variable) for c in late],
            ))
        for port in ports:
            port.input_sources = [slot[s] for s in port.input_sources]
            port.late_sources = [slot[s] for s in port.late_sources]
        return ports, columns, units

    # -- run -----------------------------------------------------------------------------------
    def run(self, stop_time: float, start_time: float = 0.0, progress: Progress | None = None,
            save_at: float | None = None, on_save: Saver | None = None,
            restart: Checkpoint | None = None, application: dict | None = None) -> SimulationResult:
        """Simulate from ``start_time`` (or ``restart``'s time) to ``stop_time`` [s]; never raises
        for an FMU failure.

        Parameters
        ----------
        stop_time : float
            End of the run [s].
        start_time : float
            Start of the run [s] (t0 of the grid; also for a ``restart``).
        progress : callable or None
            ``progress(step, steps)`` after each step.
        save_at : float or None
            Time T [s] on the grid, in [the first recorded time, ``stop_time``], at which
            ``on_save(checkpoint)`` receives every component's state (before the exchange at T).
        on_save : callable or None
            Receives the :class:`~orchestration.checkpoint.Checkpoint` at ``save_at``.
        restart : Checkpoint or None
            Continue from this checkpoint of the same system, grid and exchange: the rows start at
            its time.
        application : dict or None
            Stored in the checkpoint as is (what the caller needs to rebuild the system).
        """
        h = self.step_size
        span = stop_time - start_time
        steps = round(span / h)
        if not (math.isfinite(span) and span > 0 and abs(steps * h - span) <= 1e-9 * max(1.0, span)):
            raise ValueError(f"stop_time - start_time = {span!r} s must be a positive multiple of the "
                             f"step size {h} s")
        first_step = 0 if restart is None else restart.step
        save_step = None if save_at is None else grid_step("save_at", save_at, start_time, h, first_step, steps)
        if (save_step is None) != (on_save is None):
            raise ValueError("save_at and on_save go together")
        components = self._load()
        result = None
        try:
            self.warnings += check_connections(self.spec, components)
            for c in self.spec.components:  # every value typed before any FMU is instantiated
                components[c.name].check_parameters(c.parameters)
            if save_step is not None:
                require_state_support(components.values(), f"cannot save the state at t = {save_at!r} s")
            order = self._order(components)
            ports, columns, units = self._ports(components, order)
            if restart is not None:
                continuation.check_restart(restart, list(components.values()), start_time, h, self.exchange, steps,
                                           columns)
            recorder = Recorder(columns, steps - first_step + 1)
            result = SimulationResult(recorder.columns, recorder.data, {"time": "s", **units}, order,
                                      self.exchange, h, warnings=self.warnings)
            save = None if save_step is None else (save_step, lambda: on_save(continuation.capture(
                [p.component for p in ports], save_step, start_time, h, self.exchange, columns, units, application or {})))
            try:
                self._initialize(ports, start_time, stop_time)
                if restart is not None:
                    continuation.restore(restart, [p.component for p in ports])
                self._loop(ports, len(columns), recorder, start_time, steps, progress, result, first_step, save)
            except (FmuError, KeyboardInterrupt) as err:
                result.error = err
            result.data = recorder.data
        finally:  # a pooled FMU whose run failed is closed, not reused
            self._unload(components, reusable=result is not None and result.error is None)
        return result

    def _initialize(self, ports, start_time, stop_time) -> None:
        for port, spec in ((p, self.spec.component(p.component.name)) for p in ports):
            port.component.instantiate()
            port.component.set_parameters(spec.parameters)
            port.component.initialize(start_time, stop_time)

    def _loop(self, ports, width, recorder, t0, steps, progress, result, first_step=0, save=None) -> None:
        """Run steps ``first_step``..``steps`` in C or in Python (recorded in ``result.loop``, also if a
        step fails); ``save``: (step, callback) called at that step before its exchange."""
        first = self._operations(ports, "ordered")
        plan = first if self.exchange == "ordered" else self._operations(ports, self.exchange)
        c_loop = self._c_loop(ports, first, plan, width)
        result.loop = "c" if c_loop is not None else "python"
        with deferred_interrupt() as interrupted:  # Ctrl-C stops the loop between steps (.interrupts)
            if c_loop is not None:
                self._run_in_c(c_loop, recorder, t0, steps, progress, interrupted, first_step, save)
            else:
                self._run_in_python(ports, first, plan, width, recorder, t0, steps, progress, interrupted,
                                    first_step, save)
        if progress is not None:
            progress(steps, steps)

    def _run_in_python(self, ports, first_ops, plan_ops, width, recorder, t0, steps, progress, interrupted,
                       first_step=0, save=None) -> None:
        """The loop, read top to bottom: exchange, record, step every FMU (``interrupted``: Ctrl-C came)."""
        h = self.step_size
        cache = [0.0] * width
        plan = [self._action(op, cache) for op in plan_ops]
        first = plan if first_ops is plan_ops else [self._action(op, cache) for op in first_ops]
        steppers = [p.component.stepper() for p in ports]
        report_every = max(1, steps // 100)
        save_step, save_now = save or (None, None)
        for k in range(first_step, steps + 1):
            if k == save_step:
                save_now()
            t = t0 + k * h
            for port in ports:
                port.component.time = t
            for action in (plan if k else first):
                action()
            recorder.record(t, cache)
            if k == steps:
                break
            for step in steppers:
                step(t, h)
            if interrupted:
                raise KeyboardInterrupt
            if progress is not None and (k + 1) % report_every == 0:
                progress(k + 1, steps)

    def _c_loop(self, ports, first, plan, width):
        """The same loop in C (:mod:`.c_loop`) when its library is there."""
        if self.loop == "python":
            return None
        library, reason = c_loop_library()
        small = all(len(op[2]) <= MAX_VALUES for op in (*first, *plan))
        if library is None or not small:
            if self.loop == "c":
                raise ValueError(f"loop = 'c' is not available: {reason or f'an exchange of over {MAX_VALUES} values'}")
            return None
        return CLoop(library, first, plan, [p.component for p in ports], width)

    def _run_in_c(self, c_loop, recorder, t0, steps, progress, interrupted, first_step=0, save=None) -> None:
        """The loop in C, in chunks of steps: progress and Ctrl-C (``interrupted``) between chunks,
        and the save at ``save[0]`` (a chunk ends before it)."""
        h = self.step_size
        chunk = max(1, steps // 100) if progress is not None else CHUNK_STEPS
        save_step, save_now = save or (None, None)
        rows = recorder.buffer()
        k = first_step
        try:
            while k <= steps:
                if k == save_step:
                    save_now()
                last = min(steps, k + chunk - 1)
                if save_step is not None and k < save_step <= last:
                    last = save_step - 1
                c_loop.run(rows, t0, h, k, last, steps, first_step)
                k = last + 1
                if interrupted:
                    raise KeyboardInterrupt
                if progress is not None and k <= steps:
                    progress(k, steps)
        finally:  # the rows recorded so far, also after a failed call
            recorder.rows = c_loop.result.rows
        for component in c_loop.components:
            component.time = t0 + steps * h

    def _operations(self, ports, exchange: str) -> list[tuple]:
        """The exchange of one communication point as operations ``(kind, component, value
        references, cache slots)``, kind "read" (outputs into the cache) or "write" (inputs from it),
        ordered or Jacobi."""
        reads_state = [("read", p.component, p.state_vrs, p.state_slots) for p in ports if p.state_vrs]
        reads_through = {id(p): ("read", p.component, p.feedthrough_vrs, p.feedthrough_slots)
                         for p in ports if p.feedthrough_vrs}
        writes_early = {id(p): ("write", p.component, p.input_vrs, p.input_sources) for p in ports if p.input_vrs}
        writes_late = [("write", p.component, p.late_vrs, p.late_sources) for p in ports if p.late_vrs]
        if exchange == "jacobi":
            return reads_state + list(reads_through.values()) + list(writes_early.values()) + writes_late
        plan = list(reads_state)
        for p in ports:  # topological order: inputs of a feedthrough component, then its outputs
            if id(p) in writes_early:
                plan.append(writes_early[id(p)])
            if id(p) in reads_through:
                plan.append(reads_through[id(p)])
        return plan + writes_late

    @staticmethod
    def _action(operation, cache):
        """One operation as a Python call on the cache (a list of floats)."""
        kind, component, vrs, slots = operation
        if kind == "read":
            read = component.real_reader(vrs)

            def action():
                for slot, value in zip(slots, read()):
                    cache[slot] = value
            return action
        write = component.real_writer(vrs)
        return lambda: write([cache[s] for s in slots])


def simulate(spec: SystemSpec, stop_time: float, step_size: float, start_time: float = 0.0,
             exchange: str = "ordered", progress: Progress | None = None) -> SimulationResult:
    """Convenience wrapper: ``Master(spec, step_size, exchange).run(stop_time, start_time)``.

    Parameters
    ----------
    spec : SystemSpec
        Components and connections.
    stop_time : float
        End of the run [s].
    step_size : float
        Communication step [s].
    start_time : float
        Start of the run [s].
    exchange : str
        ``"ordered"`` or ``"jacobi"``.
    progress : callable or None
        ``progress(step, steps)`` after each step.
    """
    return Master(spec, step_size, exchange).run(stop_time, start_time, progress)
