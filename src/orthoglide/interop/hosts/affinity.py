"""Keep a host process on one CPU: the one its launcher runs on.

Why: both hosts step the FMUs of a system on a thread pool (ecos with oneTBB's
``std::execution::par``, libcosim's ``fixed_step_algorithm`` with ``hardware_concurrency() - 1``
threads). Our FMUs step in microseconds, so the hand-off of every step to other cores and back
costs more than the work it spreads; pythonfmu FMUs hold Python's GIL anyway. On one CPU oneTBB
sizes its pool from the affinity mask (one thread: the loops run inline) and libcosim's workers
take their turns without waiting on another core's wake-up. Measured in docs/hosts/ecos.md and
docs/hosts/libcosim.md. A system of FMUs that each need milliseconds per step would gain from the
pool: there, run the host without this.

Linux only (``os.sched_setaffinity``); elsewhere the functions do nothing.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
from typing import Iterator

__all__ = ["current_cpu", "one_cpu", "pin_this_process"]


def current_cpu() -> int | None:
    """The CPU the calling thread runs on now (glibc ``sched_getcpu``), if it is one this process
    may use; else the lowest allowed CPU; None where affinity is not supported."""
    if not hasattr(os, "sched_getaffinity"):
        return None
    allowed = os.sched_getaffinity(0)
    try:
        cpu = ctypes.CDLL(None, use_errno=True).sched_getcpu()
    except (OSError, AttributeError):
        cpu = -1
    return cpu if cpu in allowed else min(allowed)


def pin_this_process() -> int | None:
    """Restrict the calling thread (and the threads and processes it starts from now on) to
    :func:`current_cpu`; return that CPU (None: not supported, nothing changed)."""
    cpu = current_cpu()
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})
    return cpu


@contextlib.contextmanager
def one_cpu() -> Iterator[int | None]:
    """Within the block, the calling thread and every process it starts run on one CPU (the
    current one); the thread's previous affinity is restored on exit. A child keeps the mask it
    inherited at its start, as ``taskset -c CPU command`` would give it."""
    if not hasattr(os, "sched_getaffinity"):
        yield None
        return
    before = os.sched_getaffinity(0)
    try:
        yield pin_this_process()
    finally:
        os.sched_setaffinity(0, before)
