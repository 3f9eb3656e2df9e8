"""A system instantiated once and run again with fmi2Reset / fmi3Reset between runs
(orchestration.rerun) against the master on fresh instances: the same rows to the bit, run after
run and with other parameter values, for both flavours and FMI 3.0; a failed run raises the
master's error and closes the system."""

from __future__ import annotations

import numpy as np
import pytest

from orchestration import ComponentPool, FmuError, Master
from orchestration.rerun import RerunnableSystem
from orthoglide.simulation.scenarios import Scenario, build_system

TE = 2.5e-3


def _scenarios(fmu_dir):
    """Runs of one system that set the same parameters to other values (plant, noise, figure)."""
    base = Scenario(controller="gpc", trajectory="triangle", max_acceleration=4.0, stop_time=0.3, seed=5,
                    params={"plant.platform_mass_error": 0.1}, fmu_dir=str(fmu_dir))
    return [base, base.replace(seed=9, params={"plant.platform_mass_error": -0.15}),
            base.replace(noise_variance=0.0, trajectory="hold", load_mass=1.0, load_time=0.1), base]


@pytest.mark.parametrize("folder", ["native_fmu_dir", "native_fmi3_fmu_dir", "fmu_dir"])
def test_reruns_equal_the_master_on_fresh_instances_to_the_bit(request, folder):
    fmu_dir = request.getfixturevalue(folder)
    scenarios = _scenarios(fmu_dir)
    first, _ = build_system(scenarios[0])
    system = RerunnableSystem(first, TE, ComponentPool())
    try:
        for scenario in scenarios:
            spec, stop = build_system(scenario)
            expected = Master(spec, TE).run(stop)
            assert expected.ok, expected.error
            rows = system.run({c.name: c.parameters for c in spec.components}, stop)
            assert system.columns == expected.columns
            assert np.array_equal(rows, expected.data), scenario
        assert system.loop_seconds > 0 and 0 < system.loop_cpu_seconds
    finally:
        system.close()


def test_a_failed_run_raises_the_masters_error_and_closes_the_system(native_fmu_dir):
    good, _ = build_system(_scenarios(native_fmu_dir)[0])
    bad = Scenario(controller="gpc", stop_time=0.3, params={"plant.platform_mass_error": -2.0},
                   fmu_dir=str(native_fmu_dir))
    spec, stop = build_system(bad)
    expected = Master(spec, TE).run(stop)
    pool = ComponentPool()
    system = RerunnableSystem(good, TE, pool)
    system.run({c.name: c.parameters for c in good.components}, stop)
    with pytest.raises(FmuError) as raised:
        system.run({c.name: c.parameters for c in spec.components}, stop)
    assert str(raised.value) == str(expected.error)
    assert not system.components and pool.idle_count() == 0  # closed, not given back
