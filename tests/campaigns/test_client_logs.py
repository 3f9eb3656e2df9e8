"""What the campaign's client lets Dask log: a failed batched write (the scheduler killed mid-send)
is left to the watchdog, which reports the lost scheduler and how to resume; every other record of
distributed's batched stream still passes."""

from __future__ import annotations

import logging

from orthoglide.campaigns.montecarlo.client import batched_write_failures_reported_by_the_watchdog


def _logged(caplog, message: str) -> list[str]:
    caplog.clear()
    try:
        raise OSError("stream closed")
    except OSError:
        logging.getLogger("distributed.batched").exception(message)
    return [r.getMessage() for r in caplog.records]


def test_a_failed_batched_write_is_dropped_only_inside_the_campaign(caplog):
    caplog.set_level(logging.INFO, logger="distributed.batched")
    with batched_write_failures_reported_by_the_watchdog():
        assert _logged(caplog, "Error in batched write") == []
        assert _logged(caplog, "Batched Comm Closed") == ["Batched Comm Closed"]
    assert _logged(caplog, "Error in batched write") == ["Error in batched write"]  # the filter is gone
