"""The check of the workers before a campaign (:func:`check_workers`) and the probe it sends them.

The probe travels by value (its code, not a reference to this module), so it also runs on a worker
that lacks this package and reports that, instead of the worker failing to unpickle a task (which,
in Dask, closes the worker)."""

from __future__ import annotations

import builtins
import types
from typing import Mapping

from .config import ClusterError
from .environment import ADVICE, WorkerEnvironmentError, describe_differences

__all__ = ["probe_worker", "detached", "check_workers"]

_NOT_A_MODULE = "__orthoglide_worker_probe__"


def detached(function: types.FunctionType) -> types.FunctionType:
    """A copy of ``function`` (which must use no module-level names) whose module cannot be
    imported: pickle then refuses it by reference and Dask's fallback, cloudpickle, sends its code."""
    return types.FunctionType(function.__code__, {"__builtins__": builtins, "__name__": _NOT_A_MODULE},
                              function.__name__)


def probe_worker() -> dict:
    """On a worker: its :func:`~.environment.describe_environment`, or ``{"error": ...}`` if the
    package cannot be imported there. Uses no name of this module: it runs as :func:`detached`."""
    try:
        from orthoglide.campaigns.montecarlo.environment import describe_environment
    except Exception as err:  # ImportError, or a broken install
        return {"error": f"{type(err).__name__}: {err}"}
    return describe_environment()


def check_workers(client, expected: Mapping[str, str], timeout: float) -> int:
    """Check every worker of ``client`` against ``expected``; return how many there are.

    Waits up to ``timeout`` [s] for a first worker, then runs :func:`describe_environment` on each
    (a task pinned to it) and waits up to ``timeout`` [s] for the answers.

    Raises
    ------
    WorkerEnvironmentError
        Naming each worker that lacks the package, differs from ``expected`` or does not answer.
    ClusterError
        If no worker joins the scheduler within ``timeout``.
    """
    from distributed import wait

    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise ClusterError(f"no worker joined the scheduler within {timeout:g} s: start workers with "
                           f"`dask worker {client.scheduler.address}` (docs/cluster.md)") from None
    info = client.scheduler_info(n_workers=-1)["workers"]
    workers = sorted(info)
    label = {addr: f"worker {info[addr].get('name', addr)} ({addr})" if str(info[addr].get("name", addr)) != addr
             else f"worker {addr}" for addr in workers}
    function = detached(probe_worker)
    probes = {addr: client.submit(function, workers=[addr], allow_other_workers=False, pure=False,
                                  key=f"orthoglide-env-probe-{addr}") for addr in workers}
    try:
        wait(list(probes.values()), timeout=timeout)
    except TimeoutError:
        pass
    problems = []
    for addr, future in probes.items():
        if future.status == "finished" and "error" in future.result():
            problems.append(f"{label[addr]} cannot run the campaign's code: {future.result()['error']}")
        elif future.status == "finished":
            differences = describe_differences(expected, future.result())
            if differences:
                problems.append(f"{label[addr]} differs from the client: {differences}")
        elif future.status == "error":
            err = future.exception()
            problems.append(f"{label[addr]} cannot run the campaign's code: {type(err).__name__}: {err}")
        else:
            problems.append(f"{label[addr]} did not answer within {timeout:g} s (status {future.status})")
    client.cancel([f for f in probes.values() if not f.done()])
    if problems:
        raise WorkerEnvironmentError("; ".join(problems) + "; " + ADVICE)
    return len(workers)
