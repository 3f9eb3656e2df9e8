"""The three runs of a Monte Carlo task on instances that stay instantiated, and their metrics in
numpy: the worker's fast path, with the same numbers as :func:`.worker.run_task`'s reference path.

Per worker process and campaign setting (controller, trajectory, load, FMU folder) one
:class:`~orchestration.rerun.RerunnableSystem` holds the three FMUs instantiated; its plan and C
loop are built once. The set-up is done once too: :func:`~orthoglide.simulation.scenarios.build_system`
for the first task gives every parameter of the tracking and of the load-step run, and a task
changes only what differs from one plant to the next (the drawn plant parameters, converted to the
plant's declared types as :func:`~orthoglide.simulation.scenarios.build_system` does, and the
noise seed). The metrics are those of :func:`~orthoglide.analysis.table.run_metrics` and
:func:`~orthoglide.analysis.load_step.load_step_metrics`, computed on the rows with the same numpy
functions over arrays laid out as pandas gives them (columns contiguous), so equal to the bit.

A run resets and initialises the plant (its drawn parameters change every run) and sets the
trajectory generator and the controller back to their state after the first initialisation with the
same parameters (:mod:`orchestration.kept_states`): the same state to the bit, without the
trajectory's feasibility check at every run.

A task whose fast path raises anything is run again on the reference path, which gives the failure
its stage and message as before (the fast path's system is closed and made anew)."""

from __future__ import annotations

import math
import time
from typing import Mapping

import numpy as np

__all__ = ["run_fast", "prepare", "task_scenarios", "TaskTimes", "CHUNK"]

_SYSTEMS: dict[tuple, "_Prepared"] = {}  # per worker process: campaign setting -> prepared system
# Tasks whose rows are held at once, their metrics computed together. A batch's rows written into
# fresh memory cost a page fault per 4 KiB and miss every cache (about 0.17 MB per run): a few
# tasks' rows written again and again stay mapped and in the caches, as the floor's do, and 16
# tasks make the metrics' numpy calls as few as a whole batch nearly does.
CHUNK = 16


class TaskTimes:
    """Seconds a task spent in the C loop (wall time and the thread's CPU time), in the metrics, and
    in all (on the worker's clock)."""

    __slots__ = ("loop", "loop_cpu", "metrics", "total", "total_cpu")

    def __init__(self, loop: float = 0.0, metrics: float = 0.0, total: float = 0.0, loop_cpu: float = 0.0,
                 total_cpu: float = 0.0):
        self.loop, self.metrics, self.total, self.loop_cpu, self.total_cpu = loop, metrics, total, loop_cpu, total_cpu

    def as_dict(self) -> dict:
        return {"loop": self.loop, "loop_cpu": self.loop_cpu, "metrics": self.metrics, "total": self.total,
                "total_cpu": self.total_cpu}


def _setting(task: Mapping, fmu_dir: str) -> tuple:
    return (fmu_dir, task["controller"], task["trajectory"], task["max_acceleration"], task["size"],
            task["noise_variance"], task["load_mass"], task["load_time"], task["load_stop_time"],
            tuple(task["parameters"]))


def task_scenarios(task: Mapping, fmu_dir: str) -> tuple:
    """The tracking scenario (with the sensor noise; the clean run sets its variance to 0) and the
    load-step scenario of ``task``, on the FMUs in ``fmu_dir``: what both the fast path and the
    reference path (:func:`.worker.run_task`) run.

    Parameters
    ----------
    task : mapping
        A task of :func:`.worker.run_task`.
    fmu_dir : str
        Folder of the FMUs.
    """
    from ...simulation.scenarios import Scenario

    params = {f"plant.{name}": value for name, value in task["parameters"].items()}
    tracking = Scenario(controller=task["controller"], trajectory=task["trajectory"],
                        max_acceleration=task["max_acceleration"], size=task["size"],
                        noise_variance=task["noise_variance"], seed=task["noise_seed"],
                        params=params, fmu_dir=fmu_dir)
    load = Scenario(controller=task["controller"], trajectory="hold", noise_variance=0.0,
                    load_mass=task["load_mass"], load_time=task["load_time"],
                    stop_time=task["load_stop_time"], params=params, fmu_dir=fmu_dir)
    return tracking, load


class _Prepared:
    """The system, the parameters of its tracking and load-step runs, and the metrics' columns."""

    def __init__(self, task: Mapping, fmu_dir: str, pool):
        from orchestration.rerun import RerunnableSystem
        from orthoglide_control.sampling import SAMPLE_TIME

        from ...simulation.scenarios import build_system, reference_trajectory

        tracking, load = task_scenarios(task, fmu_dir)
        spec, self.tracking_stop = build_system(tracking)
        load_spec, self.load_stop = build_system(load)
        tracking_values = {c.name: dict(c.parameters) for c in spec.components}
        load_values = {c.name: dict(c.parameters) for c in load_spec.components}
        if any(set(tracking_values[n]) != set(load_values[n]) for n in tracking_values):
            raise ValueError("the tracking and load-step runs set different parameters")
        traj = reference_trajectory(tracking)
        self.t_start, self.t_end = traj.start_delay, traj.end_time
        self.load_time = task["load_time"]
        self.system = RerunnableSystem(spec, SAMPLE_TIME, pool)
        self.tracking_setup = self.system.setup(tracking_values, self.tracking_stop)
        self.load_setup = self.system.setup(load_values, self.load_stop)
        column = self.system.column
        self.q_ref = [column(f"trajectory.q_ref_{i}") for i in (1, 2, 3)]
        self.q = [column(f"plant.q_{i}") for i in (1, 2, 3)]
        self.forces = [column(f"controller.force_{i}") for i in (1, 2, 3)]
        self.picked = self.q_ref + self.q + self.forces
        self._buffers = None

    def setups(self, task: Mapping) -> tuple:
        """The set-ups of the three runs of ``task`` (noisy tracking, clean tracking, load step):
        the first task's, with this task's drawn plant parameters and noise seed."""
        from .draws import NOISE_SEED_LIMIT

        seed = task["noise_seed"]
        if not (isinstance(seed, int) and not isinstance(seed, bool) and 0 <= seed <= NOISE_SEED_LIMIT):
            raise ValueError(f"noise seed {seed!r} out of range")  # the reference path says it
        drawn = task["parameters"]
        noisy = self.tracking_setup.changed("plant", {**drawn, "seed": seed})
        clean = noisy.changed("plant", {"position_noise_variance": 0.0})
        return noisy, clean, self.load_setup.changed("plant", drawn)

    def loops(self, task: Mapping, rows: tuple) -> None:
        """The three runs of ``task`` into ``rows`` (noisy tracking, clean tracking, load step)."""
        for setup, block in zip(self.setups(task), rows):
            self.system.run_setup(setup, rows=block)

    def buffers(self, n: int) -> tuple:
        """Rows for the three runs of ``n`` tasks (:data:`CHUNK` at most, in a campaign): (n, steps
        + 1, columns) each, views of the same arrays every time (written again, not allocated again)."""
        if self._buffers is None or len(self._buffers[0]) < n:
            width = len(self.system.columns)
            self._buffers = tuple(np.empty((max(n, CHUNK), self.system.steps(stop) + 1, width))
                                  for stop in (self.tracking_stop, self.tracking_stop, self.load_stop))
        return tuple(b[:n] for b in self._buffers)

    def metrics(self, noisy: np.ndarray, clean: np.ndarray, hold: np.ndarray) -> list[dict]:
        """The metrics of tasks whose runs are ``noisy``, ``clean`` and ``hold`` (each (tasks, rows,
        columns)), all at once: the arithmetic of :func:`~orthoglide.analysis.table.run_metrics`
        and :func:`~orthoglide.analysis.load_step.load_step_metrics` task by task, element for
        element and every sum over the same elements in the same order (module docstring)."""
        from ...analysis.load_step import SETTLING_ABS_FLOOR_M, SETTLING_REL_BAND

        t = noisy[0, :, 0]
        window = np.flatnonzero((t >= self.t_start) & (t <= self.t_end))
        picked = noisy[:, window[0]:window[-1] + 1][:, :, self.picked]  # the window is one span of rows
        m, n = picked.shape[1], len(picked)
        e = picked[:, :, 0:3] - picked[:, :, 3:6]
        norms = _norms(e)  # metrics.error_norm, row by row
        rmse = norms.sum(axis=1) / (3 * m)  # metrics.rmse_eq22: each C-contiguous row summed as one array
        max_error = norms.max(axis=1)
        forces = picked[:, :, 6:9]
        clean_forces = clean[:, window[0]:window[-1] + 1][:, :, self.forces]
        # force_noise_rms: the mean over an (m, 3) array with its columns contiguous, in memory order
        diff = np.ascontiguousarray((forces - clean_forces).transpose(0, 2, 1)).reshape(n, 3 * m)
        noise = np.sqrt(np.mean(diff**2, axis=1))
        peak_force = np.abs(forces).reshape(n, -1).max(axis=1)
        th = hold[0, :, 0]
        after = np.flatnonzero(th >= self.load_time - 1e-9)
        t_after = th[after[0]:]  # the rows after the load: the last ones
        held = hold[:, after[0]:][:, :, self.picked[:6]]
        signal = _norms(held[:, :, 0:3] - held[:, :, 3:6])
        peaks = signal.max(axis=1)
        limits = np.maximum(SETTLING_REL_BAND * peaks, SETTLING_ABS_FLOOR_M)
        outside = signal > limits[:, None]
        last = outside.shape[1] - 1 - np.argmax(outside[:, ::-1], axis=1)  # the last sample outside the band
        rows = []
        for i in range(n):
            if not outside[i, last[i]]:
                settling = 0.0
            elif last[i] == len(t_after) - 1:
                settling = math.inf
            else:
                settling = float(t_after[last[i] + 1] - self.load_time)
            rows.append({"rmse_m": float(rmse[i]), "max_error_m": float(max_error[i]), "force_noise_rms_N": float(noise[i]),
                         "force_peak_N": float(peak_force[i]), "load_peak_error_m": float(peaks[i]),
                         "load_settling_time_s": settling})
        return rows


def _norms(e: np.ndarray) -> np.ndarray:
    """The Euclidean norm of each error vector of ``e`` (..., 3), C-contiguous: ``sqrt((e1² + e2²)
    + e3²)``, the order in which numpy.linalg.norm adds them over an axis of three."""
    squares = e * e
    return np.ascontiguousarray(np.sqrt((squares[..., 0] + squares[..., 1]) + squares[..., 2]))


def run_fast(tasks: list[Mapping], fmu_dir: str | None, pool) -> list[tuple[dict | None, TaskTimes]]:
    """The outcome and times of each of ``tasks`` on this process' prepared systems (made on first
    use); an outcome is None where the fast path failed (the caller runs the reference path).

    The runs of up to :data:`CHUNK` tasks of one setting go into one block of rows and their
    metrics are computed over the block (their time is shared out evenly among those tasks).

    Parameters
    ----------
    tasks : list of mapping
        Tasks of :func:`.worker.run_task`.
    fmu_dir : str or None
        Folder of the FMUs (None: each task's ``fmu_dir``).
    pool : orchestration.ComponentPool
        The worker process' loaded FMUs.
    """
    results: list = [(None, TaskTimes()) for _ in tasks]
    groups: dict[tuple, list[int]] = {}
    for i, task in enumerate(tasks):
        groups.setdefault(_setting(task, fmu_dir or task["fmu_dir"]), []).append(i)
    for key, indices in groups.items():
        _run_group(key, [tasks[i] for i in indices], indices, results, pool)
    return results


def prepare(tasks: list[Mapping], fmu_dir: str, pool) -> int:
    """Prepare this process' systems for the settings of ``tasks`` (their FMUs in ``fmu_dir``)
    ahead of their runs; returns how many are ready. Never raises: a setting that cannot be
    prepared is left to its tasks, whose reference path reports why.

    Parameters
    ----------
    tasks : list of mapping
        Tasks of :func:`.worker.run_task` (one per setting is enough).
    fmu_dir : str
        Folder of the FMUs.
    pool : orchestration.ComponentPool
        The worker process' loaded FMUs.
    """
    ready = 0
    for task in tasks:
        key = _setting(task, fmu_dir)
        try:
            _prepared(key, task, pool)
            ready += 1
        except Exception:  # noqa: BLE001 - the tasks' own runs report it
            _drop(key)
    return ready


def _prepared(key: tuple, task: Mapping, pool) -> "_Prepared":
    prepared = _SYSTEMS.get(key)
    if prepared is None:
        prepared = _SYSTEMS[key] = _Prepared(task, key[0], pool)
    return prepared


def _drop(key: tuple) -> None:
    dropped = _SYSTEMS.pop(key, None)
    if dropped is not None:
        dropped.system.close(reusable=False)


def _run_group(key: tuple, tasks: list[Mapping], indices: list[int], results: list, pool) -> None:
    for start in range(0, len(tasks), CHUNK):
        _run_chunk(key, tasks[start:start + CHUNK], indices[start:start + CHUNK], results, pool)


def _run_chunk(key: tuple, tasks: list[Mapping], indices: list[int], results: list, pool) -> None:
    buffers, done, source = None, [], None
    for j, task in enumerate(tasks):
        times = results[indices[j]][1]
        started, cpu_started = time.perf_counter(), time.thread_time()
        try:
            prepared = _prepared(key, task, pool)
            if buffers is None:
                buffers = prepared.buffers(len(tasks))
            before, cpu = prepared.system.loop_seconds, prepared.system.loop_cpu_seconds
            prepared.loops(task, tuple(b[j] for b in buffers))
            times.loop = prepared.system.loop_seconds - before
            times.loop_cpu = prepared.system.loop_cpu_seconds - cpu
            done.append(j)
            source = prepared  # its columns and windows, also if a later task closes its system
        except Exception:
            _drop(key)
        times.total, times.total_cpu = time.perf_counter() - started, time.thread_time() - cpu_started
    if not done:
        return
    started, cpu_started = time.perf_counter(), time.thread_time()
    try:
        picked = buffers if len(done) == len(tasks) else tuple(b[done] for b in buffers)
        rows = source.metrics(*picked)
    except Exception:  # the reference path computes and reports them
        return
    share, cpu_share = (time.perf_counter() - started) / len(done), (time.thread_time() - cpu_started) / len(done)
    for j, row in zip(done, rows):
        times = results[indices[j]][1]
        times.metrics, times.total, times.total_cpu = share, times.total + share, times.total_cpu + cpu_share
        results[indices[j]] = ({"ok": True, "runs": 3, "row": row}, times)


def close_all() -> None:
    """Close every prepared system of this process (their FMUs go back to the pool)."""
    while _SYSTEMS:
        _, prepared = _SYSTEMS.popitem()
        prepared.system.close()
