"""Stop signals during a campaign: SIGINT and SIGTERM become :class:`CampaignInterrupted`, raised at
once, or held while the client waits inside a Dask call and raised as soon as that call returns.

Why hold: a blocking Dask call runs ``distributed.utils.sync``, and an exception raised into it by
a signal handler schedules a cancel callback that can run before the call's future exists. That
callback then fails with a NameError which the event loop logs as a traceback (seen with
distributed 2026.11.0 when a test sent SIGTERM to a client waiting in ``future.result``). Holding
the signal for at most one poll of the client (``client.POLL_S``, 1 s) never reaches that path.
"""

from __future__ import annotations

import contextlib
import signal

from .config import CampaignInterrupted

__all__ = ["raise_or_hold", "held"]


class _Held:
    depth = 0  # nesting of held() blocks in the main thread, where signal handlers run
    pending: CampaignInterrupted | None = None


def raise_or_hold(number: int) -> None:
    """Signal handler's work: raise CampaignInterrupted for signal ``number``, or keep it for the
    end of the current :func:`held` block."""
    interrupted = CampaignInterrupted(number, signal.Signals(number).name)
    if _Held.depth:
        _Held.pending = _Held.pending or interrupted
        return
    raise interrupted


@contextlib.contextmanager
def held():
    """Hold stop signals inside the block (a wait on Dask); a held one is raised when the block ends,
    however it ends."""
    _Held.depth += 1
    try:
        yield
    finally:
        _Held.depth -= 1
        if not _Held.depth and _Held.pending is not None:
            # also when the block raised (a poll's TimeoutError is the usual way out): the stop wins
            interrupted, _Held.pending = _Held.pending, None
            raise interrupted
