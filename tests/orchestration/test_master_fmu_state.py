"""FMU state through the master's components (orchestration.fmu_state: FMPy's getFMUstate,
serializeFMUstate, deSerializeFMUstate, setFMUstate, freeFMUstate and their FMI 3.0 names), with
all three builds: a state restores in a fresh instance and rolls an instance back, the inputs
included; and the master's own checkpoints through both of its loops."""

from __future__ import annotations

import numpy as np
import pytest

from orchestration import FmuComponent, Master
from orchestration.fmu_state import restore_state, save_state, state_support
from orthoglide.simulation.scenarios import Scenario, build_system

TE = 2.5e-3
INPUTS = [f"{p}_{i}" for p in ("q_ref_preview", "q_meas", "qd_meas") for i in (1, 2, 3)]


def _controller(spec, name="controller"):
    component = FmuComponent(name, spec.component("controller").path)
    component.instantiate()
    component.set_parameters(spec.component("controller").parameters)
    component.initialize(0.0, 1.0)
    return component


def _drive(component, start, steps, rng):
    """``steps`` steps from step ``start`` with moving inputs (set, read the forces, step)."""
    inputs, forces = component.value_references(INPUTS), component.value_references(["force_1", "force_2", "force_3"])
    rest = np.array(component.get_real(inputs))
    out = []
    for k in range(start, start + steps):
        component.set_real(inputs, list(rest + rng.normal(0.0, 1e-4, len(inputs))))
        out.append(component.get_real(forces))
        component.time = k * TE  # noSetFMUStatePriorToCurrentPoint false: the test rolls back
        component._call("do_step", component._slave.doStep, k * TE, TE, False)
    return np.array(out)


def test_a_state_restores_in_a_fresh_instance_and_rolls_back_with_its_inputs(flavour_dir):
    spec, _ = build_system(Scenario(controller="gpc", fmu_dir=str(flavour_dir)))
    first = _controller(spec)
    try:
        assert state_support(first) == []
        _drive(first, 0, 30, np.random.default_rng(1))
        forces = first.value_references(["force_1", "force_2", "force_3"])
        before = first.get_real(forces)  # the law on the inputs set last, before the step
        blob = save_state(first)
        ahead = _drive(first, 30, 30, np.random.default_rng(2))
        restore_state(first, blob)  # rolled back: the same forces, the same future
        assert first.get_real(forces) == before
        assert np.array_equal(_drive(first, 30, 30, np.random.default_rng(2)), ahead)
        fresh = _controller(spec, "fresh")
        try:
            restore_state(fresh, blob)
            assert fresh.get_real(forces) == before  # the inputs are in the state
            assert np.array_equal(_drive(fresh, 30, 30, np.random.default_rng(2)), ahead)
        finally:
            fresh.close()
    finally:
        first.close()


@pytest.mark.parametrize("loop", ["python", "c"])
@pytest.mark.parametrize("exchange", ["ordered", "jacobi"])
def test_the_masters_loops_continue_a_checkpoint_to_the_bit(native_fmu_dir, loop, exchange):
    spec, stop = build_system(Scenario(controller="ctc", trajectory="circle", max_acceleration=3.0, seed=2,
                                       stop_time=0.2, exchange=exchange, fmu_dir=str(native_fmu_dir)))
    saved, seen = [], []
    full = Master(spec, TE, exchange=exchange, loop=loop).run(stop, save_at=0.1, on_save=saved.append,
                                                              progress=lambda k, n: seen.append(k))
    assert full.ok and full.loop == loop and len(saved) == 1 and saved[0].step == 40
    assert seen[-1] == 80 and seen == sorted(seen)
    again = Master(spec, TE, exchange=exchange, loop=loop).run(stop, restart=saved[0])
    assert again.ok and again.data.shape == (41, full.data.shape[1])
    assert np.array_equal(again.data, full.data[40:])
    at_start = []
    assert Master(spec, TE, exchange=exchange, loop=loop).run(stop, save_at=0.0, on_save=at_start.append).ok
    assert at_start[0].step == 0
    assert np.array_equal(Master(spec, TE, exchange=exchange, loop=loop).run(stop, restart=at_start[0]).data,
                          full.data)
