"""Inverse and direct dynamic models (eq. 1, 19, 20) with actuator friction and gravity.

Mechanical model (physically consistent, energy-conserving):

- per axis a carriage plus the reflected rotor/screw inertia, ``m_a``, translating along e_i; only
  the carriage ``m_c`` has weight: the reflected mass is the rotor's and the screw's rotary inertia
  seen along the axis, and they do not rise with the carriage (docs/design.md §4);
- per leg a slender bar of mass ``m_l`` between the carriage B_i = q_i e_i and the platform C = p,
  kinetic energy ``m_l/6 (v_B² + v_B·v_C + v_C²)``, centre of mass at mid-length;
- the platform (with tool and the optional extra load) of mass ``m_p``;
- gravity ``g`` along -y; viscous + smoothed Coulomb friction ``f_v q̇ + f_c tanh(q̇/v_ε)`` per actuator.

With v = (q̇, ṗ) the kinetic energy is ``½ vᵀ M v`` with the constant matrix
``M = [[m_q I, μ I], [μ I, m_P I]]``, ``m_q = m_a + m_l/3``, ``μ = m_l/6``, ``m_P = m_p + m_l``.
Projecting on the admissible velocities ``v = [K; I] ṗ`` (K = J⁻¹) gives the Cartesian direct
dynamics of eq. 20, ``p̈ = A_p⁻¹ [J⁻ᵀ Γ - h_p]``, with
``A_p = m_q KᵀK + μ (K + Kᵀ) + m_P I`` and ``h_p = Kᵀ(m_q c + F_f - G_q) + μ c - G_p``, c from eq. 19.
In actuator space (eq. 1), ``Γ = A(q) q̈ + h(q, q̇)`` with ``A = m_q I + μ (J + Jᵀ) + m_P JᵀJ``.

Scalar float math on 3-tuples: this is the plant's right-hand side (hot path, docs/design.md §9).
"""

from __future__ import annotations

import math
from typing import Sequence

from .geometry import dgm, igm, leg_radii
from .kinematics import inv3, inverse_jacobian_from_radii, matvec3, second_order_term, tmatvec3
from .parameters import RobotParameters

__all__ = [
    "ForwardDynamics",
    "InverseDynamics",
    "friction_force",
    "platform_acceleration",
    "joint_acceleration",
    "inverse_dynamics",
    "mass_matrix",
    "mechanical_energy",
    "gravity_compensation",
]

Vec3 = tuple[float, float, float]


def friction_force(qd: Sequence[float], params: RobotParameters) -> Vec3:
    """Actuator friction F_f [N] opposing q̇ [m/s]: ``f_v q̇ + f_c tanh(q̇ / v_ε)``.

    The Coulomb term is smoothed by tanh so that the right-hand side stays continuous; its slope at
    rest, f_c/v_ε, sets the stiffness of the plant (docs/design.md §4).

    Parameters
    ----------
    qd : sequence of 3 float
        Actuator velocities q̇ [m/s].
    params : RobotParameters
        The robot (f_v, f_c, v_ε).
    """
    fv, fc, ve = params.viscous_friction, params.coulomb_friction, params.friction_velocity
    return (
        fv * qd[0] + fc * math.tanh(qd[0] / ve),
        fv * qd[1] + fc * math.tanh(qd[1] / ve),
        fv * qd[2] + fc * math.tanh(qd[2] / ve),
    )


def _masses(params: RobotParameters, load_mass: float) -> tuple[float, float, float, float, float]:
    """(m_q, μ, m_P, gravity force on the y actuator [N], gravity force on the platform [N]).

    The inertia along an axis is the carriage plus the reflected rotor/screw mass, m_a; the weight
    on the y actuator is the carriage's alone (``G_q = g (m_c + m_l/2)``): the reflected mass is a
    rotary inertia of parts that do not rise with the carriage.
    """
    ml = params.leg_mass
    ma = params.actuator_mass
    mp = params.platform_mass + load_mass
    g = params.gravity
    return (ma + ml / 3.0, ml / 6.0, mp + ml, g * (params.carriage_mass + 0.5 * ml), g * (mp + 1.5 * ml))


def _solve_sym3(a, b, c, d, e, f, r1, r2, r3) -> Vec3:
    """Solve [[a,b,c],[b,d,e],[c,e,f]] x = r by cofactors."""
    c11 = d * f - e * e
    c12 = c * e - b * f
    c13 = b * e - c * d
    c22 = a * f - c * c
    c23 = b * c - a * e
    c33 = a * d - b * b
    s = 1.0 / (a * c11 + b * c12 + c * c13)
    return (
        (c11 * r1 + c12 * r2 + c13 * r3) * s,
        (c12 * r1 + c22 * r2 + c23 * r3) * s,
        (c13 * r1 + c23 * r2 + c33 * r3) * s,
    )


class ForwardDynamics:
    """Direct dynamic model (eq. 20) of one robot and load, constants precomputed (plant hot path).

    ``ForwardDynamics(params, load_mass)(p, pd, force)`` is :func:`platform_acceleration`; the
    plant builds one per load state and calls it at every RK4 stage, so the whole right-hand side
    is written out in scalar arithmetic here (K = J⁻¹ with unit diagonal, ``K_ij = -p_j/ρ_i``).

    Parameters
    ----------
    params : RobotParameters
        The robot.
    load_mass : float
        Mass added to the platform [kg].
    """

    __slots__ = ("L1s", "L2s", "L3s", "mq", "mu", "mP", "wq", "wp", "fv", "fc", "ve", "a_diag", "lengths")

    def __init__(self, params: RobotParameters, load_mass: float = 0.0):
        self.lengths = params.leg_lengths
        self.L1s, self.L2s, self.L3s = (L * L for L in params.leg_lengths)
        self.mq, self.mu, self.mP, self.wq, self.wp = _masses(params, load_mass)
        self.fv, self.fc, self.ve = params.viscous_friction, params.coulomb_friction, params.friction_velocity
        self.a_diag = 2.0 * self.mu + self.mP

    def __call__(self, p: Sequence[float], pd: Sequence[float], force: Sequence[float]) -> Vec3:
        x, y, z = p
        xx, yy, zz = x * x, y * y, z * z
        s1, s2, s3 = self.L1s - yy - zz, self.L2s - xx - zz, self.L3s - xx - yy
        if s1 <= 0.0 or s2 <= 0.0 or s3 <= 0.0:
            leg_radii(p, _Lengths(self.lengths))  # raises the WorkspaceError with its message
        r1, r2, r3 = math.sqrt(s1), math.sqrt(s2), math.sqrt(s3)
        k12, k13 = -y / r1, -z / r1
        k21, k23 = -x / r2, -z / r2
        k31, k32 = -x / r3, -y / r3
        vx, vy, vz = pd
        qd1 = vx + k12 * vy + k13 * vz
        qd2 = k21 * vx + vy + k23 * vz
        qd3 = k31 * vx + k32 * vy + vz
        vxx, vyy, vzz = vx * vx, vy * vy, vz * vz
        d1, d2, d3 = qd1 - vx, qd2 - vy, qd3 - vz
        c1 = -(vyy + vzz + d1 * d1) / r1  # eq. 19
        c2 = -(vxx + vzz + d2 * d2) / r2
        c3 = -(vxx + vyy + d3 * d3) / r3
        mq, mu, fv, fc, ve = self.mq, self.mu, self.fv, self.fc, self.ve
        tanh = math.tanh
        f1 = force[0] - fv * qd1 - fc * tanh(qd1 / ve) - mq * c1
        f2 = force[1] - fv * qd2 - fc * tanh(qd2 / ve) - self.wq - mq * c2
        f3 = force[2] - fv * qd3 - fc * tanh(qd3 / ve) - mq * c3
        b1 = f1 + k21 * f2 + k31 * f3 - mu * c1  # Kᵀ f - μ c + G_p
        b2 = k12 * f1 + f2 + k32 * f3 - mu * c2 - self.wp
        b3 = k13 * f1 + k23 * f2 + f3 - mu * c3
        ad = self.a_diag  # A_p = m_q KᵀK + μ (K + Kᵀ) + m_P I
        a11 = mq * (1.0 + k21 * k21 + k31 * k31) + ad
        a22 = mq * (k12 * k12 + 1.0 + k32 * k32) + ad
        a33 = mq * (k13 * k13 + k23 * k23 + 1.0) + ad
        a12 = mq * (k12 + k21 + k31 * k32) + mu * (k12 + k21)
        a13 = mq * (k13 + k21 * k23 + k31) + mu * (k13 + k31)
        a23 = mq * (k12 * k13 + k23 + k32) + mu * (k23 + k32)
        return _solve_sym3(a11, a12, a13, a22, a23, a33, b1, b2, b3)


class _Lengths:
    """Leg lengths in the shape :func:`leg_radii` reads (for its error message)."""

    def __init__(self, lengths):
        self.leg_lengths = lengths


def platform_acceleration(
    p: Sequence[float],
    pd: Sequence[float],
    force: Sequence[float],
    params: RobotParameters,
    load_mass: float = 0.0,
) -> Vec3:
    """Direct dynamic model (eq. 20): platform acceleration p̈ [m/s²].

    Parameters
    ----------
    p, pd : sequence of 3 float
        Platform position [m] and velocity [m/s].
    force : sequence of 3 float
        Actuator forces Γ [N].
    params : RobotParameters
        The robot (the plant uses its "true" parameters).
    load_mass : float
        Extra mass carried by the platform [kg].
    """
    return ForwardDynamics(params, load_mass)(p, pd, force)


def joint_acceleration(
    p: Sequence[float],
    pd: Sequence[float],
    force: Sequence[float],
    params: RobotParameters,
    load_mass: float = 0.0,
) -> Vec3:
    """Actuator accelerations q̈ = K p̈ + c [m/s²] (eq. 19) of the direct dynamics.

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    pd : sequence of 3 float
        Platform velocity [m/s].
    force : sequence of 3 float
        Actuator forces Γ [N].
    params : RobotParameters
        The robot.
    load_mass : float
        Mass added to the platform [kg].
    """
    rho = leg_radii(p, params)
    K = inverse_jacobian_from_radii(p, rho)
    qd = matvec3(K, pd)
    c = second_order_term(rho, pd, qd)
    pdd = platform_acceleration(p, pd, force, params, load_mass)
    Kp = matvec3(K, pdd)
    return (Kp[0] + c[0], Kp[1] + c[1], Kp[2] + c[2])


class InverseDynamics:
    """Inverse dynamic model (eq. 1) of one robot and load, constants precomputed (controller hot path).

    ``InverseDynamics(params, load_mass)(q, qd, qdd)`` is :func:`inverse_dynamics`, evaluated as
    ``Γ = m_q q̈ + F_f - G_q + μ Jᵀ q̈ + μ p̈ + Jᵀ(m_P p̈ - G_p)`` with ``p̈ = J (q̈ - c)``, which is
    ``Jᵀ(A_p p̈ + h_p)`` written without forming A_p.

    Parameters
    ----------
    params : RobotParameters
        The robot (a controller's nominal model).
    load_mass : float
        Mass added to the platform [kg].
    """

    __slots__ = ("params", "mq", "mu", "mP", "wq", "wp")

    def __init__(self, params: RobotParameters, load_mass: float = 0.0):
        self.params = params
        self.mq, self.mu, self.mP, self.wq, self.wp = _masses(params, load_mass)

    def __call__(self, q: Sequence[float], qd: Sequence[float], qdd: Sequence[float],
                 friction_velocity: Sequence[float] | None = None) -> Vec3:
        params = self.params
        p = dgm(q, params)
        rho = (q[0] - p[0], q[1] - p[1], q[2] - p[2])
        J = inv3(inverse_jacobian_from_radii(p, rho))
        pd = matvec3(J, qd)
        c = second_order_term(rho, pd, qd)
        pdd = matvec3(J, (qdd[0] - c[0], qdd[1] - c[1], qdd[2] - c[2]))
        mq, mu, mP, wq, wp = self.mq, self.mu, self.mP, self.wq, self.wp
        ff = friction_force(qd if friction_velocity is None else friction_velocity, params)
        Jv = tmatvec3(J, (mu * qdd[0] + mP * pdd[0], mu * qdd[1] + mP * pdd[1] + wp, mu * qdd[2] + mP * pdd[2]))
        return (
            mq * qdd[0] + ff[0] + mu * pdd[0] + Jv[0],
            mq * qdd[1] + ff[1] + wq + mu * pdd[1] + Jv[1],
            mq * qdd[2] + ff[2] + mu * pdd[2] + Jv[2],
        )


def inverse_dynamics(
    q: Sequence[float],
    qd: Sequence[float],
    qdd: Sequence[float],
    params: RobotParameters,
    load_mass: float = 0.0,
    friction_velocity: Sequence[float] | None = None,
) -> Vec3:
    """Inverse dynamic model (eq. 1): actuator forces Γ = A(q) q̈ + h(q, q̇) [N].

    Parameters
    ----------
    q, qd, qdd : sequence of 3 float
        Actuator positions [m], velocities [m/s] and accelerations [m/s²].
    params : RobotParameters
        The model (the controllers use the nominal set with an identified friction estimate).
    load_mass : float
        Extra platform mass [kg].
    friction_velocity : sequence of 3 float, optional
        Velocity [m/s] fed to the friction model; defaults to ``qd``.
    """
    return InverseDynamics(params, load_mass)(q, qd, qdd, friction_velocity)


def mass_matrix(q: Sequence[float], params: RobotParameters, load_mass: float = 0.0):
    """Actuator-space inertia matrix A(q) = m_q I + μ (J + Jᵀ) + m_P JᵀJ [kg] (rows).

    Parameters
    ----------
    q : sequence of 3 float
        Actuator positions [m].
    params : RobotParameters
        The robot.
    load_mass : float
        Mass added to the platform [kg].
    """
    p = dgm(q, params)
    rho = (q[0] - p[0], q[1] - p[1], q[2] - p[2])
    J = inv3(inverse_jacobian_from_radii(p, rho))
    mq, mu, mP, _, _ = _masses(params, load_mass)
    return tuple(
        tuple(
            (mq if i == j else 0.0) + mu * (J[i][j] + J[j][i]) + mP * sum(J[k][i] * J[k][j] for k in range(3))
            for j in range(3)
        )
        for i in range(3)
    )


def mechanical_energy(p: Sequence[float], pd: Sequence[float], params: RobotParameters,
                      load_mass: float = 0.0) -> float:
    """Kinetic plus potential energy [J] (potential zero at q_2 = 0, p_y = 0).

    The potential energy counts the carriages, the legs and the platform; the reflected rotor/screw
    mass has none (it does not rise with the carriage).

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    pd : sequence of 3 float
        Platform velocity [m/s].
    params : RobotParameters
        The robot.
    load_mass : float
        Mass added to the platform [kg].
    """
    rho = leg_radii(p, params)
    K = inverse_jacobian_from_radii(p, rho)
    qd = matvec3(K, pd)
    q = igm(p, params)
    mq, mu, mP, wq, wp = _masses(params, load_mass)
    kinetic = 0.5 * (mq * sum(v * v for v in qd) + 2.0 * mu * sum(a * b for a, b in zip(qd, pd))
                     + mP * sum(v * v for v in pd))
    return kinetic + wq * q[1] + wp * p[1]


def gravity_compensation(p: Sequence[float], params: RobotParameters, load_mass: float = 0.0) -> Vec3:
    """Actuator forces [N] that hold the platform at rest at position p [m].

    Parameters
    ----------
    p : sequence of 3 float
        Platform position [m].
    params : RobotParameters
        The robot.
    load_mass : float
        Mass added to the platform [kg].

    Examples
    --------
    At the isotropic point J = I: the y actuator carries the whole weight, 9.81 m/s² times its
    carriage (2 kg), its own leg (1.2 kg), half of each other leg (0.6 + 0.6 kg) and the platform
    (3 kg): 7.4 kg. The reflected rotor/screw mass (6 kg) is inertia only, it has no weight.

    >>> from orthoglide_model import RobotParameters
    >>> [round(f, 3) for f in gravity_compensation((0.0, 0.0, 0.0), RobotParameters.nominal())]
    [0.0, 72.594, 0.0]
    """
    return inverse_dynamics(igm(p, params), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), params, load_mass)
