"""Parameter values converted to the FMI type the FMU declares, checked before any instantiation."""

import math

import pytest

from orchestration import ComponentSpec, FmuComponent, Master, SystemSpec
from orchestration.parameter_types import INT32_MAX, INT32_MIN, ParameterTypeError, convert_parameter


@pytest.mark.parametrize("value, fmi_type, expected", [
    ("0.5", "Real", 0.5), (" 1e-9 ", "Real", 1e-9), (3, "Real", 3.0), (2.5, "Real", 2.5),
    ("3", "Integer", 3), (7, "Integer", 7), (4.0, "Integer", 4), (str(INT32_MIN), "Integer", INT32_MIN),
    (INT32_MAX, "Enumeration", INT32_MAX),
    (True, "Boolean", True), ("FALSE", "Boolean", False), ("true", "Boolean", True),
    ("circle", "String", "circle"), ("", "String", ""),
])
def test_values_of_the_declared_type_are_converted(value, fmi_type, expected):
    got = convert_parameter("c.p", value, fmi_type)
    assert got == expected and type(got) is type(expected)


@pytest.mark.parametrize("value, fmi_type, expected", [
    ("abc", "Real", "a number"), (True, "Real", "a number"), ([1], "Real", "a number"), (None, "Real", "a number"),
    ("1.5", "Integer", "an integer in [-2147483648, 2147483647]"), (1.5, "Integer", "an integer"),
    (INT32_MAX + 1, "Integer", "an integer"), (str(INT32_MIN - 1), "Integer", "an integer"),
    (False, "Integer", "an integer"), (math.inf, "Integer", "an integer"),
    (1, "Boolean", "true or false"), ("yes", "Boolean", "true or false"),
    (3, "String", "a string"), (True, "String", "a string"),
])
def test_mismatches_name_parameter_value_and_type(value, fmi_type, expected):
    with pytest.raises(ParameterTypeError) as err:
        convert_parameter("plant.seed", value, fmi_type)
    message = str(err.value)
    assert message.startswith(f"parameter plant.seed = {value!r} does not fit its FMI type {fmi_type}: expected ")
    assert expected in message
    assert isinstance(err.value, ValueError)  # a usage error for the command line (exit 2)


def test_a_mismatch_stops_the_master_before_any_instantiation(fmu_dir, monkeypatch):
    instantiated = []
    monkeypatch.setattr(FmuComponent, "instantiate", lambda self, logging_on=True: instantiated.append(self.name))
    spec = SystemSpec((ComponentSpec("trajectory", str(fmu_dir / "TrajectoryGenerator.fmu"), {"shape": "circle"}),
                       ComponentSpec("plant", str(fmu_dir / "OrthoglidePlant.fmu"), {"seed": "abc"})), ())
    with pytest.raises(ParameterTypeError, match=r"plant\.seed = 'abc' does not fit its FMI type Integer"):
        Master(spec, 2.5e-3).run(0.01)
    assert instantiated == []


def test_text_values_reach_the_fmu_converted(fmu_dir):
    with FmuComponent("plant", fmu_dir / "OrthoglidePlant.fmu") as plant:
        plant.instantiate()
        plant.set_parameters({"gravity": "0", "seed": "5", "position_noise_variance": "0", "force_2": "0"})
        plant.initialize(0.0)
        vr = plant.value_references(["y"])
        plant.do_step(0.0, 0.1)
        assert plant.get_real(vr) == [0.0]  # no gravity, no force: the platform stays
