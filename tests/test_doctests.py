"""The examples in the docstrings run and give what they show."""

import doctest
import importlib

import pytest

MODULES = [
    "orthoglide_model.parameters", "orthoglide_model.geometry", "orthoglide_model.kinematics",
    "orthoglide_model.dynamics", "orthoglide_model.trajectories", "orthoglide_model.timing", "orthoglide_model.plant",
    "orthoglide_control.rst", "orthoglide_control.ctc", "orthoglide_control.gpc",
    "orthoglide_control.computed_torque", "orthoglide_control.frequency", "orthoglide.analysis.metrics",
    "orthoglide.analysis.force_metrics", "orthoglide.analysis.load_step",
    "orchestration.parameter_types", "orthoglide_errors",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
