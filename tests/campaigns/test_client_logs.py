"""What the campaign's client lets Dask log: records of its internals are dropped while the client
runs (those of the batched stream to the scheduler, whose failure the watchdog reports as the lost
scheduler; a never-retrieved AllExit of distributed's gather); every other record passes, and the
filter ends with the client."""

from __future__ import annotations

import logging

from distributed.client import AllExit

from orthoglide.campaigns.montecarlo.client import dask_internals_quiet


def _logged(caplog, logger: str, message: str, error: Exception) -> list[str]:
    caplog.clear()
    try:
        raise error
    except Exception:
        logging.getLogger(logger).exception(message)
    return [r.getMessage() for r in caplog.records]


def test_only_dask_internals_are_dropped_while_the_client_runs(caplog):
    caplog.set_level(logging.INFO)
    never_retrieved = "Task exception was never retrieved"
    with dask_internals_quiet():
        assert _logged(caplog, "distributed.batched", "Error in batched write", OSError("stream closed")) == []
        assert _logged(caplog, "asyncio", never_retrieved, AllExit()) == []
        assert _logged(caplog, "distributed.batched", "Batched Comm Closed", OSError()) == []
        assert _logged(caplog, "distributed.client", "a client's own record", OSError()) == ["a client's own record"]
        assert _logged(caplog, "asyncio", never_retrieved, ValueError("ours")) == [never_retrieved]
    assert _logged(caplog, "distributed.batched", "Error in batched write", OSError()) == ["Error in batched write"]
    assert _logged(caplog, "asyncio", never_retrieved, AllExit()) == [never_retrieved]
