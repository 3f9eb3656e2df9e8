"""The client side of a Monte Carlo campaign on Dask: the client (a LocalCluster whose workers start
with the installed packages on their path, or an existing scheduler), the watchdog that turns a
lost scheduler or an empty cluster into an error instead of a hang, the fetching of a batch's
results under that watchdog, and the clean-up at the end."""

from __future__ import annotations

import contextlib
import gc
import math
import os
import sys
import threading
import time

from .config import ClusterError, MonteCarloError, SchedulerLost, check_scheduler_address
from .environment import ADVICE, WorkerEnvironmentError, installed_path
from .interrupts import held
from .tls import TlsFiles, connection_error, security

__all__ = ["POLL_S", "open_client", "Watchdog", "batch_outcomes", "forget_plugin", "quiet_client_logs", "close_client",
           "dask_internals_quiet"]

POLL_S = 1.0  # how often the client checks its scheduler and workers while waiting [s]
_UNREGISTER_S = 5.0  # how long the end of a campaign waits for the workers to drop its FMUs [s]


# The LocalCluster (its scheduler runs in the client's process): the scheduler sends every submitted
# batch to a worker at once (by default it holds back all but about one per worker thread, and a
# worker that finishes one waits a round trip to the scheduler for the next); and no scheduler,
# worker or nanny does what only a dashboard would show: the workers' statistical profiler (it
# samples the running task every 10 ms), the event loops' 20 ms tick and the 0.5 s system monitor;
# and the nannies (in the client's process) read their worker's memory every second, not every 0.1 s.
# Measured on an idle 2-worker cluster: the client's process 5.8 % of a core, each worker 4 %; with
# these 2.0 % and 0.8 %.
# Every client, also of a remote cluster: Dask keeps the last `low-level-log-length` messages each
# batched connection sent (1000 by default), for debugging. The client's to the scheduler are the
# submitted batches, about 75 KB each: 1000 of them held the client's memory growing by about 0.5 KB
# per task for the first 250 000 tasks of a campaign (measured: 118 MB at 3 000 tasks, 145 MB at
# 57 000). 32 keep what a developer reads, and the same bound holds the in-process scheduler's logs.
_CLIENT = {"distributed.admin.low-level-log-length": 32}
_LOCAL_CLUSTER = {"distributed.scheduler.worker-saturation": "inf", "distributed.worker.profile.enabled": False,
                  "distributed.admin.tick.interval": "1s", "distributed.admin.system-monitor.interval": "5s",
                  "distributed.worker.memory.monitor-interval": "1s", **_CLIENT}


def open_client(scheduler: str | None, workers: int | None, connect_timeout: float, tls: TlsFiles | None = None):
    """(client, cluster or None); ``tls``: the client's checked files for a ``tls://`` scheduler."""
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        address = check_scheduler_address(scheduler)
        try:
            with dask.config.set(_CLIENT):
                client = Client(address, timeout=connect_timeout, security=security(tls) if tls else None)
        except (OSError, TimeoutError, TypeError) as err:  # TypeError: Dask's, a tls:// address without TLS files
            raise MonteCarloError(connection_error(address, err, connect_timeout, tls)) from None
        return client, None
    n = workers or os.cpu_count() or 1
    try:
        with _installed_path_only(), dask.config.set(_LOCAL_CLUSTER):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   host="127.0.0.1")
    except Exception as err:
        raise ClusterError(f"could not start a LocalCluster of {n} worker process(es): {type(err).__name__}: "
                           f"{err} (a script that starts a campaign needs `if __name__ == \"__main__\":`, "
                           "the worker processes import it)") from err
    try:
        with dask.config.set(_LOCAL_CLUSTER):
            client = Client(cluster)
    except BaseException:
        cluster.close()
        raise
    return client, cluster


@contextlib.contextmanager
def _installed_path_only():
    """While the LocalCluster spawns its workers (they get this process' ``sys.path``), leave out the
    ``resources/`` folders of pythonfmu FMUs this process ran: a worker imports the installed packages,
    not an FMU's bundled copies (which the environment check would also see as another build)."""
    saved = list(sys.path)
    sys.path[:] = installed_path()
    try:
        yield
    finally:
        sys.path[:] = saved + [entry for entry in sys.path if entry not in saved]


def _threads(client) -> int:
    """Worker threads on the scheduler now (0 if none, or if the scheduler cannot be asked)."""
    try:
        info = client.scheduler_info(n_workers=-1)
    except Exception:
        return 0
    return sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values())


class Watchdog:
    """Turns a campaign that cannot progress into an error instead of a hang: the scheduler gone
    (the client lost its connection), or no worker on the scheduler for ``timeout`` seconds."""

    def __init__(self, client, timeout: float):
        self.client, self.timeout = client, timeout
        self._idle_since: float | None = None
        self._threads, self._asked = 0, -math.inf

    def check(self) -> int:
        """Raise if the campaign cannot go on; else the number of worker threads (asked of the
        scheduler at most every ``POLL_S`` seconds: each question is a round trip)."""
        if self.client.status not in ("running", "newly-created"):
            raise SchedulerLost(f"lost the connection to the scheduler {self.client.scheduler.address} "
                                f"(client {self.client.status})")
        now = time.perf_counter()
        if now - self._asked < POLL_S:
            return self._threads
        self._threads, self._asked = _threads(self.client), now
        if self._threads:
            self._idle_since = None
        elif self._idle_since is None:
            self._idle_since = now
        elif now - self._idle_since > self.timeout:
            raise ClusterError(f"no worker on the scheduler {self.client.scheduler.address} for "
                               f"{self.timeout:g} s: start workers (`dask worker ADDRESS`) and resume")
        return self._threads


def batch_outcomes(future, watchdog: Watchdog, count: int) -> list[dict]:
    """The batch's ``count`` results, or as many failures if it could not run (its worker died too often)."""
    if future.status == "cancelled":  # the client cancels only when it loses the scheduler
        watchdog.check()
        raise SchedulerLost("a task was cancelled by the scheduler (did it restart?)")
    try:
        return _result(future, watchdog)
    except ClusterError:  # the watchdog's: no worker left, or the scheduler gone
        raise
    except ImportError as err:  # run_tasks could not be unpickled: the worker lacks the package
        raise WorkerEnvironmentError(f"a worker cannot import the campaign's code ({type(err).__name__}: {err}); "
                                     + ADVICE) from None
    except Exception as err:  # e.g. KilledWorker: its workers died while running it
        return [{"ok": False, "stage": "worker", "runs": 0, "error": f"{type(err).__name__}: {err}"}] * count


def _result(future, watchdog: Watchdog):
    """``future.result()``, asking the watchdog every ``POLL_S``: when the worker holding a finished
    task's result dies before the client has it, the scheduler computes the task again, and there
    may be no worker left to do it (measured: the client waited on that result for ever)."""
    while True:
        with held():  # a stop signal raised inside Dask's sync makes distributed log a traceback
            try:
                return future.result(timeout=POLL_S)
            except TimeoutError:
                watchdog.check()


def forget_plugin(client, plugin: str) -> None:
    """Unregister the FMU plugin, waiting at most ``_UNREGISTER_S``: the scheduler asks every worker,
    and a worker that is dying as the campaign ends can hold its answer up. A failure or a late
    answer loses nothing (the files stay in the workers' local directories)."""
    def unregister() -> None:
        try:
            client.unregister_worker_plugin(plugin)
        except Exception:
            pass

    thread = threading.Thread(target=unregister, name="orthoglide-unregister-plugin", daemon=True)
    thread.start()
    thread.join(_UNREGISTER_S)


class _DaskInternals:
    """Drops records of Dask's internals that say nothing to the user, seen in the cluster tests:

    - every record of distributed's batched stream to the scheduler ("Error in batched write",
      "Batched Comm Closed", each with a traceback of Dask's internals): the stream fails when the
      scheduler goes, which the watchdog reports as the lost scheduler, with how to resume;
    - asyncio's "Task exception was never retrieved" of an ``AllExit``: distributed's gather stops
      its waits on the first failed future with that exception and never collects the others'.
    """

    @staticmethod
    def filter(record) -> bool:
        if record.name == "distributed.batched":
            return False
        error = record.exc_info[1] if record.exc_info else None
        return type(error).__name__ != "AllExit" or type(error).__module__ != "distributed.client"


@contextlib.contextmanager
def dask_internals_quiet():
    """Within the block, :class:`_DaskInternals` filters the loggers of distributed's batched stream
    and of asyncio; every other record passes."""
    import logging

    loggers = [logging.getLogger(name) for name in ("distributed.batched", "asyncio")]
    for logger in loggers:
        logger.addFilter(_DaskInternals)
    try:
        yield
    finally:
        gc.collect()  # asyncio reports a never-retrieved exception when its task is collected: now
        for logger in loggers:
            logger.removeFilter(_DaskInternals)


def quiet_client_logs() -> None:
    import logging

    for name in ("distributed.client", "distributed.utils", "distributed.core"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def close_client(client, cluster) -> None:
    """Close the client (quickly if its scheduler is gone) and our LocalCluster."""
    try:
        client.close(timeout=5 if client.status == "running" else 1)
    except Exception:  # a client without scheduler may fail to close cleanly; nothing is left to save
        pass
    if cluster is not None:
        cluster.close()
