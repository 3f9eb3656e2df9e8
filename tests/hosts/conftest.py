"""Fixtures of the third-party host tests: short scenarios, exported SSPs, our master's Jacobi
reference CSVs, and probes for the FMU behaviour the native hosts rely on."""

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


@pytest.fixture(scope="session")
def host_cases(fmu_dir, tmp_path_factory):
    """controller -> (SSP for a Jacobi host, `orthoglide run --exchange jacobi` CSV)."""
    from orthoglide.simulation.runner import run_scenario
    from orthoglide.interop.ssp import export_ssp

    folder = tmp_path_factory.mktemp("host_cases")
    cases = {}
    for controller in CONTROLLERS:
        scenario = short_scenario(controller, fmu_dir)
        ssp = export_ssp(scenario, folder / f"{controller}.ssp", host="ecos")
        reference = folder / f"{controller}_jacobi.csv"
        run_scenario(scenario.replace(exchange="jacobi"), reference)
        cases[controller] = (ssp, reference)
    return cases
