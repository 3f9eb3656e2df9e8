"""The robot model's parameters as FMU variables, one table for the plant (the nominal values of
the true robot, to which it applies errors) and the controllers (their nominal inner-loop model).
"""

from __future__ import annotations

from orthoglide_model import RobotParameters

from .variables import Var

__all__ = ["model_parameter_vars", "robot_parameters", "MODEL_PARAMETERS"]

_NOMINAL = RobotParameters.nominal()

# name, description (with the paper's symbol), unit, (min, max)
_TABLE = (
    ("leg_length", "leg length L, same for the three parallelograms", "m", (0.0, 2.0)),
    ("platform_mass", "platform + tool mass m_p", "kg", (0.0, 100.0)),
    ("carriage_mass", "carriage mass per axis", "kg", (0.0, 100.0)),
    ("rotor_mass", "rotor + screw inertia reflected to the axis, per axis", "kg", (0.0, 100.0)),
    ("leg_mass", "mass of one leg m_l", "kg", (0.0, 100.0)),
    ("viscous_friction", "viscous actuator friction f_v", "N.s/m", (0.0, 1e4)),
    ("coulomb_friction", "Coulomb actuator friction f_c", "N", (0.0, 1e3)),
    ("friction_velocity", "smoothing velocity v_eps of f_c tanh(qd/v_eps)", "m/s", (1e-6, 1.0)),
    ("gravity", "gravitational acceleration g, along -y", "m/s2", (0.0, 20.0)),
)
MODEL_PARAMETERS = tuple(row[0] for row in _TABLE)


def _start(name: str) -> float:
    return _NOMINAL.leg_length_1 if name == "leg_length" else getattr(_NOMINAL, name)


def model_parameter_vars(prefix: str) -> tuple[Var, ...]:
    """The Var table; ``prefix`` opens each description (e.g. "Nominal", "Inner-loop model:")."""
    return tuple(Var(name, "parameter", f"{prefix} {text} [{unit}]", unit, _start(name), min=low, max=high)
                 for name, text, unit, (low, high) in _TABLE)


def robot_parameters(slave) -> RobotParameters:
    """The RobotParameters of a slave's model-parameter attributes (validated by RobotParameters)."""
    values = {name: getattr(slave, name) for name in MODEL_PARAMETERS if name != "leg_length"}
    L = slave.leg_length
    return RobotParameters(leg_length_1=L, leg_length_2=L, leg_length_3=L, **values)
