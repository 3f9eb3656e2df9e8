"""Plain helpers of the third-party host tests (a module of its own: `from conftest import` would
pick whichever conftest.py pytest imported first when several test folders run together)."""

from __future__ import annotations

from pathlib import Path

import pytest

from orthoglide.simulation.scenarios import Scenario

#: triangle at 2 m/s², 40 samples of 2.5 ms (>= 10 steps: ecos crashes below; the figure starts
#: after the 50 ms rest), paper noise and
#: uncertainty, seed 0: short enough for the whole host matrix to run in about a minute
SHORT = dict(trajectory="triangle", max_acceleration=2.0, stop_time=0.1, seed=0)
CONTROLLERS = ("ctc", "gpc", "rgpc")


def short_scenario(controller: str, fmu_dir: Path, **changes) -> Scenario:
    return Scenario(controller=controller, fmu_dir=str(fmu_dir), **{**SHORT, **changes})


def require_host(host: str) -> None:
    """Skip only when the host's package truly cannot be used here, and say why."""
    from orthoglide.interop.hosts import host_available

    ok, reason = host_available(host)
    if not ok:
        pytest.skip(f"{host} unavailable: {reason}")
