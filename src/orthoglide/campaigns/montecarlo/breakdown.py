"""Where a campaign's time goes, per simulation run: the master's C loop, the metrics, the set-up
and instantiation (everything else a worker does for a task: parameters, fmi2Reset and
initialisation or the restored states, the reference path of a failed task), Dask and the
transport (the workers' time outside their tasks: scheduling, serialisation, waiting for the
client), and the store (the client's transactions). The compute phase starts once the FMUs are
installed on the workers and each has prepared its systems (:class:`~.worker.FmuBundle`), as the
floor of ``bench/montecarlo_floor.py`` counts only its loops.

The first three are measured by the workers on their clocks and sent with each outcome
(``outcome["seconds"]``), the store by the client; Dask/transport is the rest of the workers'
time over the compute phase (workers x its wall time). Every figure is in milliseconds of one core
per run."""

from __future__ import annotations

import time
from typing import Callable, Mapping

__all__ = ["Breakdown"]


class Breakdown:
    """Accumulates the seconds of a campaign's compute phase; :meth:`per_run` gives them per run [ms]."""

    def __init__(self):
        self.loop = self.loop_cpu = self.metrics = self.task_s = self.task_cpu = self.store_s = 0.0
        self.workers_s = self.client_cpu_s = 0.0
        self.runs = 0

    def task(self, outcome: Mapping) -> None:
        """Count the worker's seconds of one task's ``outcome``."""
        seconds = outcome.get("seconds") or {}
        self.loop += seconds.get("loop", 0.0)
        self.loop_cpu += seconds.get("loop_cpu", 0.0)
        self.metrics += seconds.get("metrics", 0.0)
        self.task_s += seconds.get("total", 0.0)
        self.task_cpu += seconds.get("total_cpu", 0.0)

    def store(self, append: Callable[[list], None], results: list) -> None:
        """``append(results)``, its time counted as the store's."""
        started = time.perf_counter()
        append(results)
        self.store_s += time.perf_counter() - started

    def finish(self, wall_s: float, workers: int, runs: int, client_cpu_s: float = 0.0) -> None:
        """The compute phase took ``wall_s`` [s] on ``workers`` worker threads and ran ``runs``
        simulations; the client's process (with a LocalCluster's scheduler) used ``client_cpu_s`` [s] of CPU."""
        self.workers_s, self.runs, self.client_cpu_s = wall_s * workers, runs, client_cpu_s

    def per_run(self) -> dict[str, float]:
        """Milliseconds of one core per run: loop, metrics, set-up and instantiation, Dask/transport, store."""
        if not self.runs:
            return {}
        task_s = self.task_s
        parts = {"loop": self.loop, "loop_cpu": self.loop_cpu, "metrics": self.metrics,
                 "setup": task_s - self.loop - self.metrics, "dask": max(0.0, self.workers_s - task_s),
                 "store": self.store_s, "client_cpu": self.client_cpu_s, "task_cpu": self.task_cpu}
        return {name: seconds / self.runs * 1e3 for name, seconds in parts.items()}

    def describe(self) -> str:
        """One line: the per-run figures [ms]."""
        ms = self.per_run()
        if not ms:
            return ""
        return (f"per run: loop {ms['loop']:.3f} ms, metrics {ms['metrics']:.3f} ms, set-up and instantiation "
                f"{ms['setup']:.3f} ms, Dask/transport {ms['dask']:.3f} ms (worker cores), store {ms['store']:.3f} ms "
                f"(client); CPU time: the loop {ms['loop_cpu']:.3f} ms, the whole task {ms['task_cpu']:.3f} ms, "
                f"the client process {ms['client_cpu']:.3f} ms")
