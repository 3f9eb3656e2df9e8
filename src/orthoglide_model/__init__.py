"""Orthoglide robot model: parameters, geometry, kinematics, dynamics and the plant simulator.

Plain numerical modules (standard library, numpy, scipy) with no FMI in them. They are shared by the
plant FMU (the "true" robot) and by the controllers' computed-torque inner loop (the nominal model),
and bundled into every FMU of one build.

Conventions
-----------
Frame origin where the three orthogonal actuator axes meet; actuator i moves along unit axis e_i
(i = 1, 2, 3 are x, y, z). Gravity acts along -y. All quantities in SI units: m, m/s, m/s², kg, N.
"""

from .errors import ParameterError, WorkspaceError
from .parameters import RobotParameters, Workspace
from .geometry import igm, dgm, check_pose, check_joints
from .kinematics import inverse_jacobian, second_order_term, joint_velocity, platform_velocity
from .dynamics import (
    inverse_dynamics,
    platform_acceleration,
    joint_acceleration,
    mass_matrix,
    mechanical_energy,
    gravity_compensation,
)
from .plant import PlantSimulator

__all__ = [
    "ParameterError",
    "WorkspaceError",
    "RobotParameters",
    "Workspace",
    "igm",
    "dgm",
    "check_pose",
    "check_joints",
    "inverse_jacobian",
    "second_order_term",
    "joint_velocity",
    "platform_velocity",
    "inverse_dynamics",
    "platform_acceleration",
    "joint_acceleration",
    "mass_matrix",
    "mechanical_energy",
    "gravity_compensation",
    "PlantSimulator",
]
