"""Ctrl-C during a run, taken where the master can stop cleanly.

Python runs a SIGINT handler at whatever bytecode the main thread is executing. pythonfmu FMUs run
their Python code in this interpreter, and with the master's loop in C almost all the Python code
a run executes is theirs: a ``KeyboardInterrupt`` raised there is caught by pythonfmu's loader and
comes back as an FMI error of that FMU (measured: a pythonfmu run interrupted in the C loop ended
with an ``FmuError``, not a ``KeyboardInterrupt``). :func:`deferred_interrupt` makes SIGINT only
set a flag, which the master's loop checks between steps (Python loop) or chunks (C loop).
"""

from __future__ import annotations

import contextlib
import signal
import threading
from typing import Iterator

__all__ = ["deferred_interrupt"]


@contextlib.contextmanager
def deferred_interrupt() -> Iterator[list[int]]:
    """Within the block, SIGINT appends to the yielded list instead of raising; the caller checks
    it and raises ``KeyboardInterrupt`` where it can stop cleanly.

    Only in the main thread and with Python's own SIGINT handler in place (the one that raises
    ``KeyboardInterrupt``); a program that installed its own handler keeps it, and the list stays
    empty.

    Examples
    --------
    >>> with deferred_interrupt() as interrupted:
    ...     bool(interrupted)
    False
    """
    caught: list[int] = []
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield caught
        return
    previous = signal.signal(signal.SIGINT, lambda number, frame: caught.append(number))
    try:
        yield caught
    finally:
        signal.signal(signal.SIGINT, previous)
