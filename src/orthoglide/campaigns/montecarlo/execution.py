"""Running a Monte Carlo campaign on Dask: the tasks, the client (a LocalCluster or an existing
scheduler), the FMU bundle scattered to every worker, the progress bar, and
:func:`run_montecarlo`, which ties draws, execution, bookkeeping and summary together."""

from __future__ import annotations

import hashlib
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ...progress import task_bar
from .config import DEFAULT_OUT, ClusterError, MonteCarloConfig, MonteCarloError, check_scheduler_address
from .draws import Sample
from .store import prepare_out, record, task_key
from .summary import write_tables
from .worker import run_task

__all__ = ["MonteCarloOutcome", "run_montecarlo"]


@dataclass
class MonteCarloOutcome:
    """What a campaign produced (tables as written) and how it ran.

    ``executed`` counts the tasks (sample x controller) computed by this call, ``skipped`` those
    found finished in ``samples/`` (``--resume``); ``runs`` the simulations started and
    ``runs_per_second`` their throughput over the compute phase.
    """

    out: Path
    samples: pd.DataFrame
    failures: pd.DataFrame
    summary: pd.DataFrame
    claims: pd.DataFrame
    executed: int
    skipped: int
    runs: int
    wall_time_s: float
    workers: int

    @property
    def runs_per_second(self) -> float:
        return self.runs / self.wall_time_s if self.wall_time_s > 0 else math.nan


def _bundle(config: MonteCarloConfig) -> tuple[dict[str, bytes], str]:
    folder = Path(config.fmu_dir)
    names = config.fmu_files() + (["manifest.json"] if (folder / "manifest.json").exists() else [])
    bundle = {name: (folder / name).read_bytes() for name in names}
    digest = hashlib.sha256()
    for name in sorted(bundle):
        digest.update(name.encode() + b"\0" + hashlib.sha256(bundle[name]).digest())
    return bundle, digest.hexdigest()


def _task(config: MonteCarloConfig, sample: Sample, controller: str) -> dict:
    return {"sample": sample.index, "controller": controller, "parameters": dict(sample.parameters),
            "noise_seed": sample.noise_seed, "trajectory": config.trajectory,
            "max_acceleration": float(config.max_acceleration), "size": float(config.size),
            "noise_variance": float(config.noise_variance), "load_mass": float(config.load_mass),
            "load_time": float(config.load_time), "load_stop_time": float(config.load_stop_time),
            "fmu_dir": config.fmu_dir}


def _open_client(scheduler: str | None, workers: int | None, connect_timeout: float):
    """(client, cluster or None, number of workers)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        address = check_scheduler_address(scheduler)
        try:
            client = Client(address, timeout=connect_timeout)
        except (OSError, TimeoutError) as err:
            raise MonteCarloError(f"--scheduler = {address!r}: cannot connect within {connect_timeout:g} s "
                                  f"({type(err).__name__}: {err})") from None
        return client, None, len(client.scheduler_info().get("workers", {}))
    n = workers or os.cpu_count() or 1
    try:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
    except Exception as err:
        raise ClusterError(f"could not start a LocalCluster of {n} worker process(es): {type(err).__name__}: "
                           f"{err} (a script that starts a campaign needs `if __name__ == \"__main__\":`, "
                           "the worker processes import it)") from err
    try:
        client = Client(cluster)
    except BaseException:
        cluster.close()
        raise
    return client, cluster, n


def _compute(client, config: MonteCarloConfig, tasks: list[dict], samples_dir: Path,
             progress: bool) -> int:
    """Run ``tasks`` on ``client``, recording each as it finishes; the number of simulations started."""
    from distributed import as_completed

    bundle, digest = _bundle(config)
    [bundle_future] = client.scatter([bundle], broadcast=True)
    futures = {}
    for priority, task in enumerate(tasks):
        future = client.submit(run_task, bundle_future, digest, task, pure=False, priority=-priority)
        futures[future] = task
    runs = 0
    bar = task_bar(len(futures), "montecarlo", "task", enabled=progress)
    try:
        for future in as_completed(futures):
            task = futures[future]
            try:
                outcome = future.result()
            except Exception as err:  # the worker died or the task could not run there
                outcome = {"ok": False, "stage": "worker", "runs": 0, "error": f"{type(err).__name__}: {err}"}
            runs += int(outcome.get("runs", 0))
            record(samples_dir, task, outcome)
            bar.update(1)
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        bar.close()
    return runs


def run_montecarlo(config: MonteCarloConfig, out: str | Path = DEFAULT_OUT, *, scheduler: str | None = None,
                   workers: int | None = None, resume: bool = False, progress: bool = True, client=None,
                   connect_timeout: float = 10.0) -> MonteCarloOutcome:
    """Run the campaign ``config`` into ``out`` and write its tables, figure and SUMMARY.md.

    Parameters
    ----------
    config : MonteCarloConfig
        The campaign.
    out : path
        Output folder (created).
    scheduler : str, optional
        Address ``tcp://host:port`` of an existing Dask scheduler; default: a LocalCluster.
    workers : int, optional
        Worker processes of the LocalCluster (default: the machine's cores); ignored with
        ``scheduler`` or ``client``.
    resume : bool
        Keep the tasks already finished in ``out/samples/`` (the settings must match) and compute
        only the others; without it, previous samples in ``out`` are discarded.
    progress : bool
        Show a progress bar (on a terminal).
    client : distributed.Client, optional
        Use this client (its cluster stays open).
    connect_timeout : float
        Seconds to wait for ``scheduler`` [s].

    Raises
    ------
    MonteCarloError
        For an invalid setting, an unwritable ``out`` or an unreachable scheduler.
    """
    config.validate()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise MonteCarloError(f"--workers = {workers!r} must be an integer >= 1")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    out = Path(out)
    samples_dir = prepare_out(config, out, resume)
    tasks, skipped = [], 0
    for i in range(config.samples):
        sample = config.sample(i)
        for c in config.controllers:
            if resume and (samples_dir / f"{task_key(i, c)}.csv").exists():
                skipped += 1
            else:
                tasks.append(_task(config, sample, c))
    runs, wall, n_workers = 0, 0.0, 0
    try:
        if tasks:
            own = client is None
            if own:
                client, cluster, n_workers = _open_client(scheduler, workers, connect_timeout)
            else:
                cluster, n_workers = None, len(client.scheduler_info().get("workers", {}))
            try:
                start = time.perf_counter()
                runs = _compute(client, config, tasks, samples_dir, progress)
                wall = time.perf_counter() - start
            finally:
                if own:
                    client.close()
                    if cluster is not None:
                        cluster.close()
    finally:  # also on Ctrl-C: the finished tasks are in the tables
        samples, failures, summary, claims = write_tables(config, out, samples_dir)
    return MonteCarloOutcome(out, samples, failures, summary, claims, executed=len(tasks), skipped=skipped,
                             runs=runs, wall_time_s=wall, workers=n_workers)
