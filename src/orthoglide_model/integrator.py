"""Fixed-step classical Runge-Kutta (RK4) on the platform state (p, ṗ).

Order 4, force held constant over the communication step (zero-order hold). The number of
sub-steps of a communication step of length h is ``ceil(h / max_substep)`` so that any step size is
accepted; sub-step times are computed from the sub-step index, never accumulated.
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

__all__ = ["rk4_step", "substep_count"]

Vec3 = tuple[float, float, float]
Acceleration = Callable[[Vec3, Vec3], Vec3]


def substep_count(step_size: float, max_substep: float) -> int:
    """Number of RK4 sub-steps for a communication step of ``step_size`` [s].

    Parameters
    ----------
    step_size : float
        Communication step [s].
    max_substep : float
        Largest sub-step [s].
    """
    # the relative slack keeps h = n * max_substep from rounding up to n + 1
    return max(1, math.ceil(step_size / max_substep * (1.0 - 1e-12)))


def rk4_step(p: Sequence[float], v: Sequence[float], h: float, accel: Acceleration) -> tuple[Vec3, Vec3]:
    """One RK4 step of ``ṗ = v, v̇ = accel(p, v)`` of length h [s].

    Parameters
    ----------
    p : sequence of 3 float
        Position at the start of the step [m].
    v : sequence of 3 float
        Velocity at the start of the step [m/s].
    h : float
        Step length [s].
    accel : callable
        ``accel(p, v)``, the acceleration [m/s²].
    """
    hh = 0.5 * h
    a1 = accel(p, v)
    p2 = (p[0] + hh * v[0], p[1] + hh * v[1], p[2] + hh * v[2])
    v2 = (v[0] + hh * a1[0], v[1] + hh * a1[1], v[2] + hh * a1[2])
    a2 = accel(p2, v2)
    p3 = (p[0] + hh * v2[0], p[1] + hh * v2[1], p[2] + hh * v2[2])
    v3 = (v[0] + hh * a2[0], v[1] + hh * a2[1], v[2] + hh * a2[2])
    a3 = accel(p3, v3)
    p4 = (p[0] + h * v3[0], p[1] + h * v3[1], p[2] + h * v3[2])
    v4 = (v[0] + h * a3[0], v[1] + h * a3[1], v[2] + h * a3[2])
    a4 = accel(p4, v4)
    s = h / 6.0
    return (
        (p[0] + s * (v[0] + 2.0 * (v2[0] + v3[0]) + v4[0]),
         p[1] + s * (v[1] + 2.0 * (v2[1] + v3[1]) + v4[1]),
         p[2] + s * (v[2] + 2.0 * (v2[2] + v3[2]) + v4[2])),
        (v[0] + s * (a1[0] + 2.0 * (a2[0] + a3[0]) + a4[0]),
         v[1] + s * (a1[1] + 2.0 * (a2[1] + a3[1]) + a4[1]),
         v[2] + s * (a1[2] + 2.0 * (a2[2] + a3[2]) + a4[2])),
    )
