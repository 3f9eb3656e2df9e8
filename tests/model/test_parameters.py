"""Parameter sets: validation messages and perturbed "true" sets."""

import math

import pytest

from orthoglide_model import ParameterError, RobotParameters


def test_nominal_values_and_units():
    P = RobotParameters.nominal()
    assert P.leg_lengths == (0.31058,) * 3
    assert P.actuator_mass == 8.0  # carriage 2 kg + reflected rotor 6 kg


def test_perturbed_applies_relative_then_absolute_errors():
    P = RobotParameters.nominal().perturbed(relative={"platform_mass": 0.1, "viscous_friction": -0.2},
                                            absolute={"leg_length_2": -3e-4, "platform_mass": 0.5})
    assert P.platform_mass == pytest.approx(3.0 * 1.1 + 0.5)
    assert P.viscous_friction == pytest.approx(32.0)
    assert P.leg_length_2 == pytest.approx(0.31058 - 3e-4)
    assert P.leg_length_1 == 0.31058


@pytest.mark.parametrize("field, value, pattern", [
    ("platform_mass", -1.0, r"platform_mass = -1.0 must be > 0"),
    ("leg_mass", -0.1, r"leg_mass = -0.1 must be >= 0"),
    ("gravity", math.nan, r"gravity = nan must be a finite number"),
    ("leg_length_3", 0.15, r"leg_length_3 = 0.15 m is too short for the workspace: it must exceed 0.179"),
])
def test_invalid_values_are_named(field, value, pattern):
    with pytest.raises(ParameterError, match=pattern):
        RobotParameters.nominal().replace(**{field: value})


def test_unknown_error_name_lists_the_allowed_ones():
    with pytest.raises(ParameterError, match="unknown parameter 'mass'.*platform_mass"):
        RobotParameters.nominal().perturbed(relative={"mass": 0.1})
