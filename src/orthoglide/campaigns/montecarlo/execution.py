"""Running a Monte Carlo campaign on Dask: the tasks and their batches, the workers' environment
check, the FMUs installed on every worker (a worker plugin), a bounded number of batches in flight
with each result written to disk as it arrives, and :func:`run_montecarlo`, which ties draws,
execution, bookkeeping and summary together. The client itself, its watchdog and its clean-up are
in :mod:`.client`.

A worker that dies mid-task is Dask's business: the scheduler gives the task to another worker
(up to ``distributed.scheduler.allowed-failures`` times, then the task fails with ``KilledWorker``
and is recorded as a failure). The client alone writes the results (:mod:`.store`): a worker that
dies mid-task has written nothing, and its task's result arrives once, from the worker that
finished it."""

from __future__ import annotations

import hashlib
import math
import pickle
import time
import uuid
from concurrent.futures import CancelledError
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from .config import DEFAULT_OUT, ClusterError, MonteCarloConfig, MonteCarloError, SchedulerLost, check_scheduler_address
from .draws import Sample
from .environment import ADVICE, WorkerEnvironmentError, describe_environment
from .preflight import check_workers
from .progress import CampaignProgress
from .breakdown import Breakdown
from .store import Store, prepare_out, task_key
from .summary import write_tables
from .tls import TlsFiles, resolve_tls
from .worker import FmuBundle, run_packed
from .client import (POLL_S, Watchdog, batch_outcomes, close_client, dask_internals_quiet,
                     forget_plugin, open_client, quiet_client_logs)
from .interrupts import held

__all__ = ["MonteCarloOutcome", "run_montecarlo"]

_RUNS_PER_TASK = 3  # tracking with noise, without noise, load step
_IN_FLIGHT_PER_THREAD = 3  # batches submitted per worker thread: enough to keep it busy, few to hold
_MIN_IN_FLIGHT = 4
_MAX_BATCH = 250  # (sample, controller) tasks per Dask task at most
_MIN_BATCH = 4  # and at least, but for the last ones
_BATCHES_PER_THREAD = 2  # the next batch takes this share of the tasks left per worker thread


@dataclass
class MonteCarloOutcome:
    """What a campaign produced (tables as written) and how it ran.

    ``executed`` counts the tasks (sample x controller) computed by this call, ``skipped`` those
    found finished in ``campaign.sqlite`` (``--resume``); ``runs`` the simulations started and
    ``runs_per_second`` their throughput over the compute phase. ``claims`` holds each claim's
    frequency with its 95 % Wilson interval (``claims.csv``); ``breakdown`` where the compute
    phase's time went per run (:class:`~.breakdown.Breakdown`).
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
    breakdown: Breakdown | None = None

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


def _plan(config: MonteCarloConfig, store: Store, resume: bool):
    """(tasks to run, lazily; tasks skipped; tasks to run; samples already complete; their order).

    The generator yields ``(task, tasks of its sample to run)``; nothing is materialised."""
    finished = store.finished_keys() if resume else set()

    def pending(i: int) -> list[str]:
        return [c for c in config.controllers if task_key(i, c) not in finished]

    counts = [len(pending(i)) for i in range(config.samples)]  # N small ints
    to_run = sum(counts)
    skipped = config.samples * len(config.controllers) - to_run
    complete = sum(1 for n in counts if n == 0)

    def tasks():
        for i, n in enumerate(counts):
            if n:
                sample = config.sample(i)
                for c in pending(i):
                    yield _task(config, sample, c), n
    return tasks(), skipped, to_run, complete


def _batch_size(left: int, threads: int) -> int:
    """(sample, controller) tasks in the next Dask task, ``left`` tasks being still to submit.

    One Dask task costs the client, the scheduler and the worker several native simulations' time,
    and on a loaded machine a worker waits tens of milliseconds between two of them (measured with
    ``bench/montecarlo_floor.py``), so many tasks go together; but the next batch takes only
    1 / (``_BATCHES_PER_THREAD`` x threads) of the tasks left (guided self-scheduling): the batches
    shrink towards the end of a campaign, and no worker waits long on another there."""
    return max(min(left, _MIN_BATCH), min(_MAX_BATCH, left // (_BATCHES_PER_THREAD * max(1, threads))))


def _install(client, config: MonteCarloConfig) -> tuple[str, str]:
    """Install the campaign's FMUs on every worker, present or joining later (the :class:`FmuBundle`
    plugin, which also prepares each controller's system there); returns (digest, plugin name)."""
    bundle, digest = _bundle(config)
    plugin = f"orthoglide-fmus-{digest[:16]}"
    warm_up = [_task(config, config.sample(0), c) for c in config.controllers]
    try:
        client.register_plugin(FmuBundle(bundle, digest, warm_up), name=plugin)
    except Exception as err:  # a worker could not write the files (disk full, permissions)
        raise ClusterError(f"could not install the FMUs on the workers: {type(err).__name__}: {err}") from None
    return digest, plugin


def _compute(client, digest: str, tasks, progress: CampaignProgress, store: Store,
             cluster_timeout: float, to_run: int, breakdown: Breakdown) -> int:
    """Run ``tasks`` on ``client`` with a bounded number in flight, recording each as it finishes.

    The tasks go to the workers in batches (:func:`_batch_size`); at most ``_IN_FLIGHT_PER_THREAD``
    batches per worker thread (at least ``_MIN_IN_FLIGHT``) are submitted at a time: the client holds
    only those, the results go to ``store`` as they arrive (the batches finished together in one
    transaction). Returns the number of simulations started."""
    from distributed import wait

    expected = describe_environment()
    watchdog = Watchdog(client, cluster_timeout)
    in_flight: dict = {}
    exhausted, runs, order, last_sample, submitted = False, 0, 0, None, 0
    try:
        while True:
            threads = watchdog.check()
            limit = max(_MIN_IN_FLIGHT, _IN_FLIGHT_PER_THREAD * threads)
            while not exhausted and len(in_flight) < limit:
                batch, batch_size = [], _batch_size(to_run - submitted, threads)
                while len(batch) < batch_size:
                    item = next(tasks, None)
                    if item is None:
                        exhausted = True
                        break
                    task, tasks_of_sample = item
                    if task["sample"] != last_sample:  # a sample's tasks come one after the other
                        last_sample = task["sample"]
                        progress.expect(last_sample, tasks_of_sample)
                    batch.append(task)
                if not batch:
                    break
                first = task_key(batch[0]["sample"], batch[0]["controller"])
                future = client.submit(run_packed, digest, pickle.dumps(batch, protocol=pickle.HIGHEST_PROTOCOL),
                                       expected, pure=False,
                                       key=f"montecarlo-{first}-x{len(batch)}-{digest[:8]}-{uuid.uuid4().hex[:8]}",
                                       priority=-order)
                order += 1
                submitted += len(batch)
                in_flight[future] = batch
            if not in_flight:
                return runs
            try:
                with held():  # a stop signal is raised once the wait returns (interrupts.py says why)
                    done, _ = wait(list(in_flight), timeout=POLL_S, return_when="FIRST_COMPLETED")
            except TimeoutError:
                continue
            except CancelledError:  # the client cancels its futures when it loses the scheduler
                watchdog.check()
                raise SchedulerLost("the scheduler cancelled the campaign's tasks (did it restart?)") from None
            runs += _record(done, in_flight, watchdog, store, progress, breakdown)
    finally:
        if client.status == "running" and in_flight:
            client.cancel(list(in_flight))
        progress.close()


def _record(done, in_flight: dict, watchdog: Watchdog, store: Store, progress: CampaignProgress,
            breakdown: Breakdown) -> int:
    """Write the outcomes of the finished batches ``done`` (taken out of ``in_flight``) in one
    transaction, then count them; returns their runs. A worker of another build stops the campaign
    (its batch is not recorded)."""
    results, finished = [], []
    for future in done:
        batch = in_flight.pop(future)
        for task, outcome in zip(batch, batch_outcomes(future, watchdog, len(batch))):
            if outcome.get("stage") == "environment":
                breakdown.store(store.append, results)
                raise WorkerEnvironmentError(outcome["error"] + "; " + ADVICE)
            results.append((task, outcome))
            finished.append((task["sample"], int(outcome.get("runs", 0))))
            breakdown.task(outcome)
    breakdown.store(store.append, results)
    for sample, runs in finished:
        progress.task_done(sample, runs, _RUNS_PER_TASK)
    return sum(runs for _, runs in finished)


def run_montecarlo(config: MonteCarloConfig, out: str | Path = DEFAULT_OUT, *, scheduler: str | None = None,
                   workers: int | None = None, resume: bool = False, progress: bool = True, client=None,
                   connect_timeout: float = 10.0, cluster_timeout: float = 60.0,
                   tls: TlsFiles | None = None) -> MonteCarloOutcome:
    """Run the campaign ``config`` into ``out`` and write its tables, figure and SUMMARY.md.

    Parameters
    ----------
    config : MonteCarloConfig
        The campaign.
    out : path
        Output folder (created).
    scheduler : str, optional
        Address ``tcp://host:port`` (or ``tls://host:port``) of an existing Dask scheduler; default:
        a LocalCluster.
    workers : int, optional
        Worker processes of the LocalCluster (default: the machine's cores); ignored with
        ``scheduler`` or ``client``.
    resume : bool
        Keep the tasks already recorded in ``out/campaign.sqlite`` (the settings must match) and
        compute only the others; without it, previous samples in ``out`` are discarded.
    progress : bool
        Show the progress (samples done, runs per second, time left) on stderr.
    client : distributed.Client, optional
        Use this client (its cluster stays open).
    connect_timeout : float
        Seconds to wait for ``scheduler`` [s].
    cluster_timeout : float
        Seconds to wait for a first worker, for the workers' environment check, and mid-campaign
        for a worker when none is left [s].
    tls : TlsFiles, optional
        The client's CA file, certificate and key for a ``tls://`` scheduler (default: those of
        Dask's configuration, ``distributed.comm.tls.*``); checked before anything else runs.

    Raises
    ------
    MonteCarloError
        For an invalid setting, an unwritable ``out``, a bad TLS file (unreadable, expired, a key
        that is not the certificate's), an unreachable scheduler or one that refuses the client.
    WorkerEnvironmentError
        A worker lacks the package or runs another build of it (the message names the worker).
    SchedulerLost, ClusterError
        The scheduler went away, or no worker was left; the finished tasks are on disk and in the
        tables (``--resume`` completes them).
    """
    config.validate()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise MonteCarloError(f"--workers = {workers!r} must be an integer >= 1")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    tls = resolve_tls(scheduler, tls) if client is None else None
    out = Path(out)
    store = prepare_out(config, out, resume)
    try:
        tasks, skipped, to_run, complete = _plan(config, store, resume)
    except BaseException:
        store.close()
        raise
    runs, wall, n_workers, breakdown, client_cpu = 0, 0.0, 0, Breakdown(), 0.0
    try:
        if to_run:
            with dask_internals_quiet():  # from the client's start to its close
                own = client is None
                cluster = None
                if own:
                    client, cluster = open_client(scheduler, workers, connect_timeout, tls)
                try:
                    n_workers = check_workers(client, describe_environment(), cluster_timeout)
                    digest, plugin = _install(client, config)
                    try:
                        shown = CampaignProgress(config.samples, complete, _RUNS_PER_TASK * to_run, enabled=progress)
                        start, cpu = time.perf_counter(), time.process_time()
                        runs = _compute(client, digest, tasks, shown, store, cluster_timeout, to_run, breakdown)
                        wall, client_cpu = time.perf_counter() - start, time.process_time() - cpu
                    finally:
                        if client.status == "running":
                            forget_plugin(client, plugin)
                except SchedulerLost:
                    quiet_client_logs()  # its reconnect attempts end in tracebacks that say no more
                    raise
                finally:
                    if own:
                        close_client(client, cluster)
    finally:  # also on an error or a signal: the finished tasks are in the tables
        try:
            samples, failures, summary, claims, _ = write_tables(config, out, store)
        finally:
            store.close()
    breakdown.finish(wall, n_workers, runs, client_cpu)
    return MonteCarloOutcome(out, samples, failures, summary, claims, executed=to_run, skipped=skipped,
                             runs=runs, wall_time_s=wall, workers=n_workers, breakdown=breakdown)
