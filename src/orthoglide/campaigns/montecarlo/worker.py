"""The worker side of a Monte Carlo campaign: one task runs the three simulations of one
(sample, controller) and returns its metrics or its failure; it never raises. A Dask task runs a
batch of them (:func:`run_tasks`); the worker process keeps the FMUs loaded between runs.

The FMU files reach the workers in a Dask worker plugin (:class:`FmuBundle`) that holds their
bytes: the scheduler hands it to every worker, also to one that joins mid-campaign, and its
``setup`` writes the files once into the worker process' local directory. (Scattered data would be
lost with the last worker holding it, and every task waiting on it cancelled.)"""

from __future__ import annotations

import os
import time
import traceback
from pathlib import Path
from typing import Mapping

import pandas as pd
from distributed.diagnostics.plugin import WorkerPlugin

from .fast_tasks import TaskTimes, task_scenarios

__all__ = ["run_task", "run_tasks", "run_packed", "FmuBundle"]


_WORKER_FMU_DIRS: dict[str, str] = {}  # bundle digest -> folder, per worker process
_POOL = None  # the worker process' loaded FMUs (orchestration.ComponentPool), made on first use


def _pool():
    """The loaded FMUs of this worker process: each FMU is loaded once, every run instantiates it afresh."""
    global _POOL
    if _POOL is None:
        from orchestration import ComponentPool

        _POOL = ComponentPool()
    return _POOL


class FmuBundle(WorkerPlugin):
    """Dask worker plugin carrying the campaign's FMU files (name -> bytes) and their digest, and
    tasks to prepare the worker with.

    Registered with ``client.register_plugin(FmuBundle(...), name=...)``; on every worker, present
    or joining later, :meth:`setup` writes the files into its local directory, then prepares the
    systems of ``warm_up`` (one task per campaign setting: its FMUs loaded and instantiated, its
    set-up made, :func:`.fast_tasks.prepare`), so that the worker's first batch does not pay for them."""

    def __init__(self, files: Mapping[str, bytes], digest: str, warm_up: list[Mapping] = ()):
        self.files, self.digest, self.warm_up = dict(files), digest, list(warm_up)

    def setup(self, worker) -> None:
        from .fast_tasks import prepare

        folder = _worker_fmu_dir(self.files, self.digest, Path(worker.local_directory))
        prepare(self.warm_up, folder, _pool())

    def teardown(self, worker) -> None:
        from .fast_tasks import close_all

        _WORKER_FMU_DIRS.pop(self.digest, None)
        close_all()  # the prepared systems of this campaign's FMUs


def _worker_fmu_dir(bundle: Mapping[str, bytes], digest: str, base: Path | None = None) -> str:
    """Write the FMU bundle once per worker process (under ``base``) and return the folder."""
    cached = _WORKER_FMU_DIRS.get(digest)
    if cached is not None and Path(cached).is_dir():
        return cached
    if base is None:
        import tempfile

        base = Path(tempfile.gettempdir())
    folder = base / f"orthoglide-fmus-{digest[:16]}-{os.getpid()}"
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in bundle.items():
        target = folder / name
        if not target.exists() or target.stat().st_size != len(data):
            tmp = folder / f".{name}.tmp"
            tmp.write_bytes(data)
            os.replace(tmp, target)
    _WORKER_FMU_DIRS[digest] = str(folder)
    return str(folder)


def _frame(result) -> pd.DataFrame:
    return pd.DataFrame(result.data, columns=result.columns)


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"process {os.getpid()}"


def _installed_fmu_dir(digest: str) -> str:
    folder = _WORKER_FMU_DIRS.get(digest)
    if folder is None or not Path(folder).is_dir():
        raise RuntimeError(f"the campaign's FMUs ({digest[:16]}) are not on worker {_worker_address()}: "
                           "its FmuBundle plugin did not run")
    return folder


def run_task(bundle: Mapping[str, bytes] | None, digest: str | None, task: Mapping,
             expected_environment: Mapping[str, str] | None = None) -> dict:
    """Worker: the three simulations of one (sample, controller); never raises.

    The FMUs: ``bundle`` (name -> bytes, written once per process), or, with ``bundle`` None and a
    ``digest``, those the :class:`FmuBundle` plugin of that digest installed, or, without either,
    the folder ``task["fmu_dir"]`` (in-process use).

    ``task`` holds ``sample``, ``controller``, ``parameters`` (plant parameter values),
    ``noise_seed`` and the campaign settings of :class:`MonteCarloConfig`. Returns
    ``{"ok": True, "row": {...}, "runs": 3}`` or ``{"ok": False, "stage": ..., "error": ..., "runs": k}``;
    stage ``environment`` when this worker's packages differ from ``expected_environment`` (the
    client's :func:`~.environment.describe_environment`): then nothing runs.
    """
    from ...analysis.load_step import load_step_metrics
    from ...analysis.table import run_metrics
    from ...simulation.runner import run_scenario
    from ...simulation.scenarios import reference_trajectory
    from .environment import environment_mismatch

    stage, runs = "environment", 0
    try:
        differences = environment_mismatch(expected_environment)
        if differences:
            return {"ok": False, "stage": stage, "runs": 0,
                    "error": f"worker {_worker_address()} differs from the client: {differences}"}
        stage = "set-up"
        if bundle is not None:
            fmu_dir = _worker_fmu_dir(bundle, digest)
        else:
            fmu_dir = _installed_fmu_dir(digest) if digest is not None else task["fmu_dir"]
        tracking, load = task_scenarios(task, fmu_dir)
        results = {}
        for stage, scenario in (("tracking with noise", tracking),
                                ("tracking without noise", tracking.replace(noise_variance=0.0)),
                                ("load step", load)):
            runs += 1
            results[stage] = _frame(run_scenario(scenario, pool=_pool()))
        stage = "metrics"
        traj = reference_trajectory(tracking)
        row = run_metrics(results["tracking with noise"], trajectory=task["trajectory"],
                          controller=task["controller"], max_acceleration_mps2=task["max_acceleration"],
                          clean_df=results["tracking without noise"], t_start=traj.start_delay,
                          t_end=traj.end_time)
        peak, settling = load_step_metrics(results["load step"], task["load_time"])
    except Exception as err:  # one failed run must not lose the others
        return {"ok": False, "stage": stage, "runs": runs,
                "error": f"{type(err).__name__}: {err}".strip(),
                "traceback": traceback.format_exc(limit=4)}
    return {"ok": True, "runs": runs,
            "row": {"rmse_m": row.rmse_m, "max_error_m": row.max_error_m,
                    "force_noise_rms_N": row.force_noise_rms_N, "force_peak_N": row.force_peak_N,
                    "load_peak_error_m": peak, "load_settling_time_s": settling}}


def run_tasks(bundle: Mapping[str, bytes] | None, digest: str | None, tasks: list[Mapping],
              expected_environment: Mapping[str, str] | None = None) -> list[dict]:
    """Worker: the outcomes of a batch of (sample, controller) tasks, in order; never raises.
    One Dask task for several saves its per-task cost (client, scheduler, transfer).

    Each task runs on the fast path (:mod:`.fast_tasks`: instances kept between runs, the set-up
    done once per process, the metrics in numpy; the same numbers), a task whose fast path fails
    on :func:`run_task`'s reference path (which names the failure's stage). Every outcome carries
    its ``seconds`` (``loop``, ``metrics``, ``total`` on the worker) for the campaign's breakdown."""
    from .environment import environment_mismatch
    from .fast_tasks import run_fast

    try:
        differences = environment_mismatch(expected_environment)
        if bundle is not None:
            fmu_dir = _worker_fmu_dir(bundle, digest)
        else:
            fmu_dir = _installed_fmu_dir(digest) if digest is not None else None
    except Exception:
        differences, fmu_dir = "?", None
    fast = run_fast(tasks, fmu_dir, _pool()) if not differences else [(None, None)] * len(tasks)
    outcomes = []
    for task, (outcome, times) in zip(tasks, fast):
        if outcome is None:  # the reference path: the failure's stage and message, or the environment's
            started = time.perf_counter()
            outcome = run_task(bundle, digest, task, expected_environment)
            times = TaskTimes(total=time.perf_counter() - started + (times.total if times else 0.0))
        outcome["seconds"] = times.as_dict()
        outcomes.append(outcome)
    return outcomes


def run_packed(digest: str | None, packed: bytes, expected_environment: Mapping[str, str] | None = None) -> list[dict]:
    """Worker: :func:`run_tasks` of a batch the client sent pickled (``packed``): Dask does not walk
    through bytes, whereas it parses every element of a list of task dicts when the task is
    submitted (measured: most of the client's CPU time per batch)."""
    import pickle

    return run_tasks(None, digest, pickle.loads(packed), expected_environment)
