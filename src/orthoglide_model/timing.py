"""Timing laws of the reference trajectories (:mod:`.trajectories`): the rest-to-rest quintic
``s(τ) = 10τ³ - 15τ⁴ + 6τ⁵`` and the peak acceleration of a unit figure traversed in unit time,
from which a figure's duration follows (accelerations scale as 1/T²). Plain float math."""

from __future__ import annotations

import math
from typing import Callable

__all__ = ["quintic", "unit_peak_acceleration", "TRIANGLE_PEAK", "CIRCLE_PEAK", "TWO_PI"]

TWO_PI = 2.0 * math.pi


def quintic(tau: float) -> tuple[float, float, float]:
    """Rest-to-rest profile ``s = 10τ³ - 15τ⁴ + 6τ⁵`` and its derivatives (s, s', s'') on τ ∈ [0, 1].

    Parameters
    ----------
    tau : float
        Normalised time τ ∈ [0, 1] [1].

    Examples
    --------
    >>> quintic(0.0), quintic(1.0)
    ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0))
    """
    t2 = tau * tau
    return (t2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau)),
            t2 * (30.0 + tau * (-60.0 + 30.0 * tau)),
            tau * (60.0 + tau * (-180.0 + 120.0 * tau)))


def _triangle_unit(tau: float) -> float:
    """|acceleration| [m/s²] of one edge of unit length traversed in unit time."""
    return abs(quintic(tau)[2])


def _circle_unit(tau: float) -> float:
    """|acceleration| [m/s²] on a circle of unit radius traversed in unit time (tangential + centripetal)."""
    _, sd, sdd = quintic(tau)
    w = TWO_PI * sd
    return math.hypot(TWO_PI * sdd, w * w)


def unit_peak_acceleration(magnitude: Callable[[float], float], samples: int = 20001) -> float:
    """Maximum of ``magnitude(τ)`` over τ ∈ [0, 1]: dense grid, then golden-section refinement.

    Parameters
    ----------
    magnitude : callable
        Acceleration magnitude of a unit-size figure traversed in unit time [m/s²].
    samples : int
        Grid points (the refinement brackets the best one by its neighbours).
    """
    h = 1.0 / (samples - 1)
    best = max(range(samples), key=lambda i: magnitude(i * h))
    lo, hi = max(0.0, (best - 1) * h), min(1.0, (best + 1) * h)
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(100):
        a = hi - ratio * (hi - lo)
        b = lo + ratio * (hi - lo)
        if magnitude(a) >= magnitude(b):
            hi = b
        else:
            lo = a
        if hi - lo < 1e-15:
            break
    return max(magnitude(0.5 * (lo + hi)), magnitude(best * h))


TRIANGLE_PEAK = unit_peak_acceleration(_triangle_unit)  # 10/√3 ≈ 5.7735, k of T_edge = sqrt(k size / a)
CIRCLE_PEAK = unit_peak_acceleration(_circle_unit)  # (15π/4)² ≈ 138.79, k of T = sqrt(k R / a)
