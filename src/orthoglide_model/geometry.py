"""Inverse and direct geometric models (IGM, DGM) and workspace checks.

Leg i constrains ``||p - q_i e_i|| = L_i`` (paper §4.2); the working branch is ``q_i - p_i > 0``.
Scalar float math on 3-tuples: these functions sit on the simulation hot path.
"""

from __future__ import annotations

import math
from typing import Sequence

from .errors import WorkspaceError
from .parameters import RobotParameters

__all__ = ["igm", "dgm", "check_pose", "check_joints", "leg_radii"]

Vec3 = tuple[float, float, float]


def leg_radii(p: Sequence[float], params: RobotParameters) -> Vec3:
    """ρ_i = q_i - p_i = sqrt(L_i² - p_j² - p_k²) [m] for the three legs (IGM, corrected eq. 15).

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    params : RobotParameters
        The robot (leg lengths).

    Raises
    ------
    WorkspaceError
        If a leg cannot reach the pose (L_i² <= p_j² + p_k²).
    """
    x, y, z = p
    L1, L2, L3 = params.leg_lengths
    r1 = L1 * L1 - y * y - z * z
    r2 = L2 * L2 - x * x - z * z
    r3 = L3 * L3 - x * x - y * y
    if r1 <= 0.0 or r2 <= 0.0 or r3 <= 0.0:
        raise WorkspaceError(f"pose p = ({x:.6g}, {y:.6g}, {z:.6g}) m cannot be reached by legs of length "
                             f"({L1}, {L2}, {L3}) m")
    return (math.sqrt(r1), math.sqrt(r2), math.sqrt(r3))


def igm(p: Sequence[float], params: RobotParameters) -> Vec3:
    """Inverse geometric model: actuator positions q [m] of the platform position p [m].

    ``q_x = p_x + sqrt(L_1² - p_y² - p_z²)`` and cyclically (each root holds only the two other
    coordinates; the seed's eq. 15 is garbled).

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    params : RobotParameters
        The robot (leg lengths).

    Examples
    --------
    >>> from orthoglide_model import RobotParameters
    >>> igm((0.0, 0.0, 0.0), RobotParameters.nominal())
    (0.31058, 0.31058, 0.31058)
    """
    r1, r2, r3 = leg_radii(p, params)
    return (p[0] + r1, p[1] + r2, p[2] + r3)


def dgm(q: Sequence[float], params: RobotParameters) -> Vec3:
    """Direct geometric model (eq. 16, generalised to unequal legs): platform position p [m].

    Each constraint gives ``p_i = α_i + β_i s`` with ``s = ||p||²``, ``α_i = (q_i² - L_i²)/(2 q_i)``,
    ``β_i = 1/(2 q_i)``; substituting in ``s = Σ p_i²`` gives ``a s² + b s + c = 0``. The working
    assembly mode is the smaller root (it gives p = 0 at q = (L, L, L)); it is evaluated in the
    cancellation-free form ``s = 2c / (-b + sqrt(b² - 4ac))``. For equal legs this is the paper's
    ``p_i = q_i/2 + t/q_i`` with ``t = (s - L²)/2``.

    Parameters
    ----------
    q : sequence of 3 float
        Actuator positions [m].
    params : RobotParameters
        The robot (leg lengths).

    Raises
    ------
    WorkspaceError
        If q has no real assembly, or the assembly leaves the working branch q_i - p_i > 0.
    """
    q1, q2, q3 = q
    if q1 <= 0.0 or q2 <= 0.0 or q3 <= 0.0:
        raise WorkspaceError(f"joint vector q = ({q1:.6g}, {q2:.6g}, {q3:.6g}) m must be positive")
    L1, L2, L3 = params.leg_lengths
    b1, b2, b3 = 0.5 / q1, 0.5 / q2, 0.5 / q3
    a1 = (q1 * q1 - L1 * L1) * b1
    a2 = (q2 * q2 - L2 * L2) * b2
    a3 = (q3 * q3 - L3 * L3) * b3
    qa = b1 * b1 + b2 * b2 + b3 * b3
    qb = 2.0 * (a1 * b1 + a2 * b2 + a3 * b3) - 1.0
    qc = a1 * a1 + a2 * a2 + a3 * a3
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0 or qb >= 0.0:
        raise WorkspaceError(f"joint vector q = ({q1:.6g}, {q2:.6g}, {q3:.6g}) m has no real assembly "
                             f"in the working mode (discriminant {disc:.3g})")
    s = 2.0 * qc / (-qb + math.sqrt(disc))
    p = (a1 + b1 * s, a2 + b2 * s, a3 + b3 * s)
    if q1 - p[0] <= 0.0 or q2 - p[1] <= 0.0 or q3 - p[2] <= 0.0:
        raise WorkspaceError(f"joint vector q = ({q1:.6g}, {q2:.6g}, {q3:.6g}) m leaves the working "
                             "branch q_i - p_i > 0")
    return p


def check_pose(p: Sequence[float], params: RobotParameters, name: str = "p") -> None:
    """Raise WorkspaceError if the platform position p [m] is outside the workspace cube.

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    params : RobotParameters
        The robot (its workspace cube).
    name : str
        Name of the position in the message.
    """
    ws = params.workspace
    _check_within(p, name, "xyz", "workspace cube", ws.cube_min, ws.cube_max)


def check_joints(q: Sequence[float], params: RobotParameters, name: str = "q") -> None:
    """Raise WorkspaceError if an actuator position q_i [m] is outside the joint range.

    Parameters
    ----------
    q : sequence of 3 float
        Actuator positions [m].
    params : RobotParameters
        The robot (its joint range).
    name : str
        Name of the positions in the message.
    """
    ws = params.workspace
    _check_within(q, name, (1, 2, 3), "joint range", ws.joint_min, ws.joint_max)


def _check_within(values: Sequence[float], name: str, suffixes, what: str, low: float, high: float) -> None:
    """Raise WorkspaceError at the first value [m] that is not finite or outside [low, high],
    naming it ``<name>_<suffix>``."""
    for suffix, value in zip(suffixes, values):
        if not (math.isfinite(value) and low <= value <= high):
            raise WorkspaceError(f"{name}_{suffix} = {value!r} m is outside the {what} [{low}, {high}] m")
