"""The robot model's parameters as FMU variables, one table for the plant (the nominal values of
the true robot, to which it applies errors) and the controllers (their nominal inner-loop model).
"""

from __future__ import annotations

from orthoglide_model import RobotParameters
from orthoglide_model.parameters import declared_parameters

from .variables import Var

__all__ = ["declared", "model_parameter_vars", "robot_parameters", "MODEL_PARAMETERS"]


def _fmu_name(field_name: str) -> str:
    """The FMU variable of a RobotParameters field: one ``leg_length`` for the three legs."""
    return "leg_length" if field_name.startswith("leg_length_") else field_name


# name, nominal value, Declared (unit, description with the paper's symbol, range), in field order
_TABLE = tuple({_fmu_name(name): (_fmu_name(name), nominal, declared)
                for name, nominal, declared in declared_parameters()}.values())
MODEL_PARAMETERS = tuple(row[0] for row in _TABLE)


def declared(name: str):
    """The :class:`~orthoglide_model.parameters.Declared` unit, text and range of the FMU variable ``name``."""
    return next(d for fmu_name, _, d in _TABLE if fmu_name == name)


def model_parameter_vars(prefix: str) -> tuple[Var, ...]:
    """The Var table; ``prefix`` opens each description (e.g. "Nominal", "Inner-loop model:")."""
    return tuple(Var(name, "parameter", f"{prefix} {d.text} [{d.unit}]", d.unit, nominal, min=d.low, max=d.high)
                 for name, nominal, d in _TABLE)


def robot_parameters(slave) -> RobotParameters:
    """The RobotParameters of a slave's model-parameter attributes (validated by RobotParameters)."""
    values = {name: getattr(slave, name) for name in MODEL_PARAMETERS if name != "leg_length"}
    L = slave.leg_length
    return RobotParameters(leg_length_1=L, leg_length_2=L, leg_length_3=L, **values)
