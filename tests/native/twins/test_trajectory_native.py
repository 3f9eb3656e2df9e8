"""The native TrajectoryGenerator against its pythonfmu twin: interface, outputs sample by sample,
and the refusal of bad parameters and calls with the same messages."""

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from fmu_loop import run_trajectory
from native_helpers import assert_same_interface, errors, relative_difference
from native_helpers import twins as twin_fmus
from orchestration import FmuComponent, FmuError

TE = 2.5e-3
NAME = "TrajectoryGenerator"


@pytest.fixture(scope="module")
def twins(fmu_dir, native_fmu_dir):
    """(pythonfmu FMU, native FMU)."""
    return twin_fmus(NAME, fmu_dir, native_fmu_dir)


def test_native_validates(twins):
    assert validate_fmu(str(twins[1])) == []


def test_same_interface(twins):
    assert all(inputs == [] for _, inputs in assert_same_interface(*twins))  # no inputs: depends on none


@pytest.mark.parametrize("parameters", [
    {},
    {"shape": "triangle", "max_acceleration": 5.0, "plane": "zx", "center_x": 0.01, "center_z": -0.02},
    {"shape": "circle", "max_acceleration": 3.0, "plane": "yz", "center_y": -0.01, "start_delay": 0.03},
    {"shape": "circle", "max_acceleration": 1.0, "size": 0.03, "preview_steps": 11, "start_delay": 0.0275},
    {"shape": "hold", "center_x": 0.02, "center_y": -0.03, "center_z": 0.01},
    {"shape": "triangle", "leg_length": 0.3105, "sample_time": 1e-3, "start_delay": 0.01},
])
def test_outputs_equal_the_python_flavour_sample_by_sample(twins, parameters):
    steps = 750  # beyond the end of the slowest figure here (1.875 s at 1 m/s2 ... 0.72 s): rest, motion, rest
    python, native = (run_trajectory(fmu, steps, parameters) for fmu in twins)
    assert relative_difference(native, python) <= 1e-12
    if parameters.get("shape") != "hold":  # the reference moved: the comparison covers the motion
        assert np.ptp(python[:, 3:6], axis=0).max() > 0.01


def test_start_time_shifts_nothing(twins):
    a = run_trajectory(twins[1], 50, {"max_acceleration": 5.0})
    b = run_trajectory(twins[1], 50, {"max_acceleration": 5.0}, start_time=1.25)
    assert np.array_equal(a, b)


@pytest.mark.parametrize("parameters", [
    {"shape": "square"},
    {"plane": "xz"},
    {"start_delay": 0.02},
    {"size": 0.2},
    {"shape": "circle", "center_x": 0.06},
    {"max_acceleration": 5.0, "force_limit": 150.0},
    {"max_acceleration": 0.0},
    {"leg_length": 0.15},
    {"preview_steps": 101},
    {"sample_time": float("nan")},
])
def test_bad_parameters_are_refused_with_the_python_message(twins, parameters):
    messages = []
    for fmu in twins:
        with FmuComponent("trajectory", fmu) as traj:
            traj.instantiate()
            traj.set_parameters(parameters)
            with pytest.raises(FmuError):
                traj.initialize(0.0)
            with pytest.raises(FmuError, match="fmi2DoStep"):
                traj.do_step(0.0, TE)
            messages.append(errors(traj.log)[0])
    assert messages[0] == messages[1]
    assert messages[1].startswith("[ERROR] ") and len(messages[1]) > 40


def test_wrong_step_size_is_refused_with_the_python_message(twins):
    messages = []
    for fmu in twins:
        with FmuComponent("trajectory", fmu) as traj:
            traj.instantiate()
            traj.initialize(0.0)
            traj.do_step(0.0, TE)
            with pytest.raises(FmuError):
                traj.do_step(TE, 1e-3)
            messages.append(errors(traj.log)[-1])
    assert messages[0] == messages[1]
    assert "communication step 0.001 s differs from sample_time = 0.0025 s" in messages[1]


def test_skipped_communication_point_is_refused(twins):
    with FmuComponent("trajectory", twins[1]) as traj:
        traj.instantiate()
        traj.initialize(0.0)
        with pytest.raises(FmuError):
            traj.do_step(2 * TE, TE)
        assert errors(traj.log)
