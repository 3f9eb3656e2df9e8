"""The built TrajectoryGenerator FMU through FMPy (orchestration.FmuComponent)."""

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmu_loop import TRAJECTORY_OUTPUTS, run_trajectory
from orchestration import FmuComponent, FmuError
from orthoglide_model import RobotParameters, igm
from orthoglide_model.trajectories import make_trajectory

TE = 2.5e-3
P = 10
NOMINAL = RobotParameters.nominal()
PREVIEW = ["q_ref_preview_1", "q_ref_preview_2", "q_ref_preview_3"]
CURRENT = ["q_ref_1", "q_ref_2", "q_ref_3"]
PLATFORM = ["x_ref", "y_ref", "z_ref"]
OUTPUTS = PREVIEW + CURRENT + PLATFORM
assert tuple(OUTPUTS) == TRAJECTORY_OUTPUTS  # the order run_trajectory reads them in


@pytest.fixture(scope="module")
def trajectory_fmu(fmu_dir):
    return fmu_dir / "TrajectoryGenerator.fmu"


def test_validates_without_problems(trajectory_fmu):
    assert validate_fmu(str(trajectory_fmu)) == []


def test_model_description(trajectory_fmu):
    md = read_model_description(str(trajectory_fmu))
    assert md.coSimulation.modelIdentifier == "TrajectoryGenerator"
    variables = {v.name: v for v in md.modelVariables}
    assert [n for n, v in variables.items() if v.causality == "input"] == []
    assert [n for n, v in variables.items() if v.causality == "output"] == OUTPUTS
    assert all(o.dependencies == [] for o in md.outputs)
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name
            if v.causality == "parameter":
                assert v.min is not None and v.max is not None, v.name
    assert variables["shape"].type == "String" and variables["shape"].start == "triangle"
    assert variables["preview_steps"].start == "10" and float(variables["force_limit"].start) == 400.0


@pytest.mark.parametrize("parameters", [
    {},
    {"shape": "circle", "max_acceleration": 5.0, "plane": "yz", "center_y": -0.01, "start_delay": 0.025},
])
def test_sequence_equals_the_plain_module(trajectory_fmu, parameters):
    full = {"shape": "triangle", "max_acceleration": 1.0, "size": 0.05, "center_x": 0.0, "center_y": 0.0,
            "center_z": 0.0, "plane": "xy", "start_delay": 0.05, **parameters}
    traj = make_trajectory(full["shape"], full["max_acceleration"], full["size"],
                           (full["center_x"], full["center_y"], full["center_z"]), full["plane"],
                           full["start_delay"])
    steps = int(np.ceil(traj.end_time / TE)) + 5
    out = run_trajectory(trajectory_fmu, steps, parameters)
    expected_p = np.array([traj.position(k * TE) for k in range(steps + 1)])
    expected_q = np.array([igm(traj.position(k * TE), NOMINAL) for k in range(steps + 1)])
    expected_preview = np.array([igm(traj.position((k + P) * TE), NOMINAL) for k in range(steps + 1)])
    assert np.array_equal(out[:, 6:9], expected_p)
    assert np.array_equal(out[:, 3:6], expected_q)
    assert np.array_equal(out[:, 0:3], expected_preview)
    # rest at the start for start_delay, then motion; the figure is closed
    assert np.array_equal(out[0, 6:9], out[-1, 6:9])
    assert np.ptp(out[:, 6:9], axis=0).max() > 0.04


def test_preview_is_the_current_reference_shifted(trajectory_fmu):
    preview_steps = 7
    out = run_trajectory(trajectory_fmu, 700, {"preview_steps": preview_steps, "max_acceleration": 5.0})
    assert np.array_equal(out[:-preview_steps, 0:3], out[preview_steps:, 3:6])
    assert np.ptp(out[:, 3:6], axis=0).max() > 0.02  # the reference moved


def test_q_ref_is_the_igm_of_the_platform_reference(trajectory_fmu):
    L = 0.3105
    out = run_trajectory(trajectory_fmu, 200, {"shape": "circle", "max_acceleration": 5.0, "leg_length": L})
    model = RobotParameters(leg_length_1=L, leg_length_2=L, leg_length_3=L)
    for row in out[::10]:
        assert np.allclose(row[3:6], igm(tuple(row[6:9]), model), rtol=0, atol=1e-15)


def test_time_counts_from_the_start_time(trajectory_fmu):
    a = run_trajectory(trajectory_fmu, 100, {"max_acceleration": 5.0})
    b = run_trajectory(trajectory_fmu, 100, {"max_acceleration": 5.0}, start_time=1.25)
    assert np.array_equal(a, b)


def test_hold(trajectory_fmu):
    out = run_trajectory(trajectory_fmu, 20, {"shape": "hold", "center_x": 0.01, "center_y": -0.02, "center_z": 0.03})
    assert np.all(out[:, 6:9] == [0.01, -0.02, 0.03])
    assert np.all(out[:, 0:3] == out[:, 3:6])


@pytest.mark.parametrize("parameters, pattern", [
    ({"shape": "square"}, r"shape = 'square' is not allowed; allowed: triangle, circle, hold"),
    ({"plane": "xz"}, r"plane = 'xz' is not allowed; allowed: xy, yz, zx"),
    ({"start_delay": 0.02}, r"start_delay = 0.02 s is too short: it must be >= preview_steps \* sample_time "
                            r"= 10 \* 0.0025 s = 0.025 s"),
    ({"size": 0.2}, r"leaves the workspace .*p_y = .* m is outside the workspace cube"),
    ({"max_acceleration": 5.0, "force_limit": 150.0}, r"max_acceleration = 5 m/s2 .* needs an actuator "
                                                      r"force of 157\.\d N .* beyond force_limit = 150 N"),
    ({"max_acceleration": 0.0}, r"max_acceleration = 0.0 m/s2 is outside the allowed range"),
])
def test_bad_parameters_are_refused_with_a_message(trajectory_fmu, parameters, pattern):
    with FmuComponent("trajectory", trajectory_fmu) as traj:
        traj.instantiate()
        traj.set_parameters(parameters)
        with pytest.raises(FmuError, match=pattern):
            traj.initialize(0.0)
        with pytest.raises(FmuError, match="fmi2DoStep"):
            traj.do_step(0.0, TE)


def test_wrong_step_size_is_refused(trajectory_fmu):
    with FmuComponent("trajectory", trajectory_fmu) as traj:
        traj.instantiate()
        traj.initialize(0.0)
        traj.do_step(0.0, TE)
        with pytest.raises(FmuError, match=r"communication step 0.001 s differs from sample_time = 0.0025 s"):
            traj.do_step(TE, 1e-3)


def test_skipped_communication_point_is_refused(trajectory_fmu):
    with FmuComponent("trajectory", trajectory_fmu) as traj:
        traj.instantiate()
        traj.initialize(0.0)
        with pytest.raises(FmuError, match=r"current time 0.005 s differs from the expected communication "
                                           r"point t0 \+ k Te = 0 s"):
            traj.do_step(2 * TE, TE)
