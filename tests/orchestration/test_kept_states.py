"""States kept after initialisation (orchestration.kept_states) in a RerunnableSystem: a run whose
component has the parameters and times of an earlier run starts from that run's state after
initialisation instead of a reset and Initialization Mode, with the same rows to the bit, in every
build; the keys tell every value apart; a component whose parameters change every run stops being
keyed; closing the system gives the states back."""

from __future__ import annotations

import numpy as np
import pytest

from orchestration import ComponentPool
from orchestration.kept_states import KEPT_PER_INSTANCE, UNUSED_RUNS, state_key
from orchestration.rerun import RerunnableSystem
from orthoglide.simulation.scenarios import Scenario, build_system

TE = 2.5e-3


def test_the_key_tells_every_value_and_time_apart():
    key = state_key([0.1, 3, True, "x"], 0.0, 1.0)
    assert key == state_key([0.1, 3, True, "x"], 0.0, 1.0)
    others = [state_key([0.1, 3.0, True, "x"], 0.0, 1.0), state_key([0.1, 3, 1, "x"], 0.0, 1.0),
              state_key([0.1, 3, True, "y"], 0.0, 1.0), state_key([0.1, 3, True, "x"], 0.0, 1.5),
              state_key([0.1, 3, True, "x"], 0.5, 1.0), state_key([0.1 + 2**-56, 3, True, "x"], 0.0, 1.0)]
    assert len({key, *others}) == 1 + len(others)
    assert state_key([0.0], 0.0, 1.0) != state_key([-0.0], 0.0, 1.0)


def _scenarios(fmu_dir):
    """The trajectory's and controller's parameters repeat from run to run, the plant's change."""
    base = Scenario(controller="rgpc", trajectory="triangle", max_acceleration=4.0, stop_time=0.3, seed=5,
                    params={"plant.platform_mass_error": 0.1}, fmu_dir=str(fmu_dir))
    return [base, base.replace(seed=9, params={"plant.platform_mass_error": -0.15}),
            base.replace(noise_variance=0.0, trajectory="hold", load_mass=1.0, load_time=0.1),
            base.replace(seed=11), base]


def _rows(fmu_dir, keep_states):
    scenarios = _scenarios(fmu_dir)
    system = RerunnableSystem(build_system(scenarios[0])[0], TE, ComponentPool(), keep_states=keep_states)
    try:
        runs = []
        for scenario in scenarios:
            spec, stop = build_system(scenario)
            runs.append(system.run({c.name: c.parameters for c in spec.components}, stop).copy())
        hits = {p.component.name: (k.hits if k is not None else None) for p, k in zip(system.ports, system.kept)}
        return runs, hits
    finally:
        system.close()
        assert system.kept == []


@pytest.mark.parametrize("folder", ["native_fmu_dir", "native_fmi3_fmu_dir", "fmu_dir"])
def test_a_kept_state_gives_the_rows_of_a_fresh_initialisation(request, folder):
    fmu_dir = request.getfixturevalue(folder)
    kept, hits = _rows(fmu_dir, keep_states=True)
    fresh, no_hits = _rows(fmu_dir, keep_states=False)
    assert set(no_hits.values()) == {None}
    # the trajectory: the triangle of runs 1, 2, 4 and 5 from the state of run 1 (the hold of run 3
    # is another set-up); the controller likewise in runs 2, 4, 5 (run 3 sets the same values); the
    # plant only in run 5, which repeats run 1
    assert hits == {"trajectory": 3, "controller": 4, "plant": 1}
    for i, (a, b) in enumerate(zip(kept, fresh)):
        assert np.array_equal(a, b), i


def test_a_component_whose_parameters_change_every_run_is_no_longer_keyed(native_fmu_dir):
    base = Scenario(controller="ctc", trajectory="triangle", stop_time=0.01, fmu_dir=str(native_fmu_dir))
    system = RerunnableSystem(build_system(base)[0], TE, ComponentPool())
    try:
        for seed in range(KEPT_PER_INSTANCE + UNUSED_RUNS + 2):
            spec, stop = build_system(base.replace(seed=seed))
            system.run({c.name: c.parameters for c in spec.components}, stop)
        kept = {p.component.name: k for p, k in zip(system.ports, system.kept)}
        assert not kept["plant"].in_use and len(kept["plant"]) == KEPT_PER_INSTANCE and kept["plant"].hits == 0
        assert kept["trajectory"].in_use and len(kept["trajectory"]) == 1
    finally:
        system.close()
