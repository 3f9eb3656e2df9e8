"""Stop signals during a campaign (orthoglide.campaigns.montecarlo.interrupts): raised at once
outside a wait on Dask, held inside one and raised when it ends, however it ends."""

from __future__ import annotations

import os
import signal

import pytest

from orthoglide.campaigns.montecarlo.config import CampaignInterrupted
from orthoglide.campaigns.montecarlo.interrupts import held, raise_or_hold
from orthoglide.cli.campaign import _signals_interrupt


def test_outside_a_wait_the_signal_is_raised_at_once():
    with pytest.raises(CampaignInterrupted) as caught:
        raise_or_hold(signal.SIGTERM)
    assert (caught.value.signal, caught.value.name) == (signal.SIGTERM, "SIGTERM")


def test_inside_a_wait_it_is_raised_when_the_wait_returns():
    reached = []
    with pytest.raises(CampaignInterrupted) as caught:
        with held():
            raise_or_hold(signal.SIGINT)
            reached.append("after the signal")
    assert reached == ["after the signal"] and caught.value.signal == signal.SIGINT


def test_a_poll_timeout_does_not_swallow_a_held_signal():
    with pytest.raises(CampaignInterrupted):
        with held():
            raise_or_hold(signal.SIGTERM)
            raise TimeoutError("the poll of the wait ran out")


def test_nested_waits_raise_once_at_the_outer_end_and_keep_the_first_signal():
    with pytest.raises(CampaignInterrupted) as caught:
        with held():
            with held():
                raise_or_hold(signal.SIGTERM)
            raise_or_hold(signal.SIGINT)
    assert caught.value.signal == signal.SIGTERM
    with held():  # nothing is left pending for the next wait
        pass


def test_a_real_sigterm_is_held_by_the_campaign_handler():
    reached, before = [], signal.getsignal(signal.SIGTERM)
    with _signals_interrupt(), pytest.raises(CampaignInterrupted) as caught:
        with held():
            os.kill(os.getpid(), signal.SIGTERM)  # the handler runs in this thread, here or just after
            reached.append("the wait went on")
    assert reached == ["the wait went on"] and caught.value.signal == signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) is before  # the campaign's handler is gone again
