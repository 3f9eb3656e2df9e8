"""Fixtures of the third-party host tests: short scenarios, exported SSPs, our master's Jacobi
reference CSVs, and probes for the FMU behaviour the native hosts rely on."""

from __future__ import annotations

import pytest

from host_scenarios import CONTROLLERS, short_scenario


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
