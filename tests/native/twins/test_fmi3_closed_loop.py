"""Closed loops of the paper campaign's scenarios through our master with the FMI 3.0 native FMUs
(FMPy's FMU3Slave) against the same loops with the FMI 2.0 native FMUs: every recorded sample
equal, bit for bit, in both exchanges."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from orchestration import FmuComponent
from orthoglide.campaigns.paper import paper_jobs
from orthoglide.simulation.runner import run_scenario

SUBSET = ("triangle_ctc_a5_noisy", "circle_gpc_a3_noisy", "load_rgpc_noisy", "tradeoff2_triangle_noisy")


@pytest.fixture(scope="module")
def scenarios(fmu_dir, tmp_path_factory):
    jobs, _ = paper_jobs(str(fmu_dir), tmp_path_factory.mktemp("designs"))
    return {job.key: job.scenario for job in jobs}


@pytest.mark.parametrize("exchange", ["ordered", "jacobi"])
@pytest.mark.parametrize("key", SUBSET)
def test_fmi3_loop_equals_the_fmi2_loop(scenarios, native_fmu_dir, native_fmi3_fmu_dir, key, exchange):
    scenario = scenarios[key]
    if exchange == "jacobi":  # the one-sample-delay designs, as `orthoglide run --exchange jacobi`
        scenario = scenario.replace(exchange="jacobi")
    fmi2 = run_scenario(dataclasses.replace(scenario, fmu_dir=str(native_fmu_dir)))
    fmi3 = run_scenario(dataclasses.replace(scenario, fmu_dir=str(native_fmi3_fmu_dir)))
    assert fmi2.ok and fmi3.ok, (fmi2.error, fmi3.error)
    assert fmi3.columns == fmi2.columns and fmi3.order == fmi2.order
    assert fmi3.data.shape == fmi2.data.shape and len(fmi3.data) > 100
    assert np.array_equal(fmi3.data, fmi2.data)  # bitwise: same C code, same doubles
    assert max(np.ptp(fmi3.column(f"plant.q_{i}")) for i in (1, 2, 3)) > 1e-4  # [m] the loop moved


def test_master_loads_fmi3_by_version(native_fmi3_fmu_dir):
    component = FmuComponent("plant", native_fmi3_fmu_dir / "OrthoglidePlant.fmu")
    try:
        assert component.fmi_major == 3
        component.instantiate()
        component.set_parameters({"load_mass": 2.0, "seed": 7, "platform_mass": 1.5})
        component.initialize(0.0, 0.1)
        q = component.value_references(["q_1", "q_2", "q_3"])
        before = component.get_real(q)
        step = component.stepper()
        for k in range(4):
            step(k * 2.5e-3, 2.5e-3)
        assert component.get_real(q) != before  # it fell under gravity [m]
        with pytest.raises(ValueError, match="load_mass = 'heavy' does not fit its FMI type Float64"):
            component.set_value("load_mass", "heavy")
    finally:
        component.close()


def test_master_reports_an_fmi3_refusal_with_the_fmu_message(native_fmi3_fmu_dir):
    from orchestration import FmuError

    component = FmuComponent("plant", native_fmi3_fmu_dir / "OrthoglidePlant.fmu")
    try:
        component.instantiate()
        component.set_parameters({"platform_mass": -1.0})
        with pytest.raises(FmuError, match="fmi3ExitInitializationMode") as info:
            component.initialize(0.0, 0.1)
        assert "platform_mass = -1.0 kg is outside the allowed range [0.0, 100.0] kg" in str(info.value)
    finally:
        component.close()
