"""First- and second-order kinematics (eq. 17-19).

The inverse kinematic Jacobian K = J⁻¹ maps platform to actuator velocities, ``q̇ = K ṗ``. Row i is
``u_iᵀ / (u_i · e_i)`` with ``u_i = p - q_i e_i``: ``K_ii = 1`` and ``K_ij = -p_j / ρ_i`` for j ≠ i, with
``ρ_i = q_i - p_i`` (identity at the isotropic point). Second order: ``q̈ = K p̈ + c`` with
``c_i = -[Σ_{j≠i} ṗ_j² + (q̇_i - ṗ_i)²] / ρ_i``.
"""

from __future__ import annotations

from typing import Sequence

from .geometry import leg_radii
from .parameters import RobotParameters

__all__ = [
    "inverse_jacobian",
    "inverse_jacobian_from_radii",
    "second_order_term",
    "joint_velocity",
    "platform_velocity",
    "inv3",
]

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


def inverse_jacobian_from_radii(p: Sequence[float], rho: Sequence[float]) -> Mat3:
    """K = J⁻¹ [1] (rows) from the platform position p [m] and the leg radii ρ_i = q_i - p_i [m].

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    rho : sequence of 3 float
        Leg radii ρ_i = q_i - p_i [m] (:func:`~orthoglide_model.geometry.leg_radii`).
    """
    x, y, z = p
    r1, r2, r3 = rho
    return (
        (1.0, -y / r1, -z / r1),
        (-x / r2, 1.0, -z / r2),
        (-x / r3, -y / r3, 1.0),
    )


def inverse_jacobian(p: Sequence[float], params: RobotParameters) -> Mat3:
    """Inverse kinematic Jacobian K = J⁻¹ [1] at the platform position p [m] (eq. 17-18).

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    params : RobotParameters
        The robot (leg lengths).

    Examples
    --------
    >>> from orthoglide_model import RobotParameters
    >>> inverse_jacobian((0.0, 0.0, 0.0), RobotParameters.nominal())  # isotropic point
    ((1.0, -0.0, -0.0), (-0.0, 1.0, -0.0), (-0.0, -0.0, 1.0))
    """
    return inverse_jacobian_from_radii(p, leg_radii(p, params))


def matvec3(K: Mat3, v: Sequence[float]) -> Vec3:
    """K v for a 3×3 matrix given by rows."""
    a, b, c = v
    return (
        K[0][0] * a + K[0][1] * b + K[0][2] * c,
        K[1][0] * a + K[1][1] * b + K[1][2] * c,
        K[2][0] * a + K[2][1] * b + K[2][2] * c,
    )


def tmatvec3(K: Mat3, v: Sequence[float]) -> Vec3:
    """Kᵀ v for a 3×3 matrix given by rows."""
    a, b, c = v
    return (
        K[0][0] * a + K[1][0] * b + K[2][0] * c,
        K[0][1] * a + K[1][1] * b + K[2][1] * c,
        K[0][2] * a + K[1][2] * b + K[2][2] * c,
    )


def inv3(K: Mat3) -> Mat3:
    """Inverse of a 3×3 matrix by cofactors (rows); raises ZeroDivisionError if singular.

    Parameters
    ----------
    K : 3x3 tuple of float
        The matrix (an inverse Jacobian K [1]).
    """
    (a, b, c), (d, e, f), (g, h, i) = K
    A = e * i - f * h
    B = f * g - d * i
    C = d * h - e * g
    det = a * A + b * B + c * C
    s = 1.0 / det
    return (
        (A * s, (c * h - b * i) * s, (b * f - c * e) * s),
        (B * s, (a * i - c * g) * s, (c * d - a * f) * s),
        (C * s, (b * g - a * h) * s, (a * e - b * d) * s),
    )


def joint_velocity(K: Mat3, pd: Sequence[float]) -> Vec3:
    """q̇ = K ṗ [m/s] (eq. 17).

    Parameters
    ----------
    K : 3x3 tuple of float
        Inverse Jacobian [1].
    pd : sequence of 3 float
        Platform velocity [m/s].
    """
    return matvec3(K, pd)


def platform_velocity(K: Mat3, qd: Sequence[float]) -> Vec3:
    """ṗ = K⁻¹ q̇ [m/s].

    Parameters
    ----------
    K : 3x3 tuple of float
        Inverse Jacobian [1].
    qd : sequence of 3 float
        Actuator velocities [m/s].
    """
    return matvec3(inv3(K), qd)


def second_order_term(rho: Sequence[float], pd: Sequence[float], qd: Sequence[float]) -> Vec3:
    """c [m/s²] of ``q̈ = K p̈ + c`` (eq. 19) from ρ [m], ṗ [m/s] and q̇ [m/s].

    Parameters
    ----------
    rho : sequence of 3 float
        Leg radii ρ_i [m].
    pd : sequence of 3 float
        Platform velocity [m/s].
    qd : sequence of 3 float
        Actuator velocities [m/s].
    """
    x, y, z = pd
    xx, yy, zz = x * x, y * y, z * z
    d1 = qd[0] - x
    d2 = qd[1] - y
    d3 = qd[2] - z
    return (
        -(yy + zz + d1 * d1) / rho[0],
        -(xx + zz + d2 * d2) / rho[1],
        -(xx + yy + d3 * d3) / rho[2],
    )
