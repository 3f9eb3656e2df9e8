"""The plain plant simulator: integrator accuracy, load step, noise, workspace guard."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from orthoglide_model import ParameterError, PlantSimulator, RobotParameters, WorkspaceError, platform_acceleration
from orthoglide_model.integrator import substep_count

P = RobotParameters.nominal()
FORCE = (30.0, 100.0, -25.0)  # y: 27 N above the 72.6 N weight, so the platform rises within the cube


def test_substep_count_accepts_any_step():
    assert substep_count(2.5e-3, 1.25e-3) == 2
    assert substep_count(1e-3, 1.25e-3) == 1
    assert substep_count(0.01, 1.25e-3) == 8


def test_rk4_matches_solve_ivp():
    plant = PlantSimulator(P, position_noise_variance=0.0)
    n, h = 80, 2.5e-3
    for k in range(n):
        plant.step(k * h, h, FORCE)
    sol = solve_ivp(lambda t, s: [*s[3:], *platform_acceleration(s[:3], s[3:], FORCE, P)], (0.0, n * h),
                    [0.0] * 6, rtol=1e-11, atol=1e-13)
    assert plant.p == pytest.approx(sol.y[:3, -1], abs=1e-8)
    assert plant.pd == pytest.approx(sol.y[3:, -1], abs=1e-6)


def test_load_step_changes_the_motion_only_after_load_time():
    def run(load):
        plant = PlantSimulator(P, position_noise_variance=0.0, load_mass=load, load_time=0.05)
        g = plant.params.gravity
        ys = []
        for k in range(40):
            plant.step(k * 2.5e-3, 2.5e-3, (0.0, 72.594, 0.0))  # g·7.4 kg
            ys.append(plant.p[1])
        return np.array(ys), g

    free, _ = run(0.0)
    loaded, _ = run(1.0)
    assert np.abs(free).max() < 1e-9  # gravity-compensated
    assert np.array_equal(loaded[:20], free[:20])
    assert loaded[-1] < -1e-4


def test_noise_is_seeded_and_has_the_requested_variance():
    def samples(seed):
        plant = PlantSimulator(P, seed=seed, position_noise_variance=1e-9)
        return np.array([plant.measure() or plant.q_meas for _ in range(4000)]) - P.leg_length_1

    a, b, c = samples(1), samples(1), samples(2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert a.var() == pytest.approx(1e-9, rel=0.05)


def test_leaving_the_workspace_is_an_error_and_keeps_the_state():
    plant = PlantSimulator(P, position_noise_variance=0.0)
    with pytest.raises(WorkspaceError, match="left the workspace"):
        for k in range(400):
            plant.step(k * 2.5e-3, 2.5e-3, (0.0, 0.0, 0.0))  # falls along y
    assert P.workspace.cube_min <= plant.p[1]


@pytest.mark.parametrize("kwargs, pattern", [
    ({"position_noise_variance": -1e-9}, "position_noise_variance = -1e-09 must be"),
    ({"seed": -1}, "seed = -1 must be an integer >= 0"),
    ({"initial_position": (0.1, 0.0, 0.0)}, "initial_position_x = 0.1 m is outside the workspace cube"),
    ({"max_substep": 0.0}, "max_substep = 0.0 s must be > 0"),
])
def test_bad_arguments_are_named(kwargs, pattern):
    with pytest.raises((ParameterError, WorkspaceError), match=pattern):
        PlantSimulator(P, **kwargs)


def test_non_finite_force_is_rejected():
    plant = PlantSimulator(P)
    with pytest.raises(ParameterError, match="force"):
        plant.step(0.0, 2.5e-3, (math.nan, 0.0, 0.0))
