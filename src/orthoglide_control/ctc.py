"""Computed-torque outer loop (PID with filtered derivative) in RST form, paper eq. 3-5.

Pole placement (eq. 4) ``(s + ω_r)(s² + 2ξω_r s + ω_r²)`` on the double integrator gives
``k = (1+2ξ)ω_r²``, ``k T_D = (1+2ξ)ω_r``, ``k/T_I = ω_r³``.  The PID
``k [1 + 1/(T_I s) + T_D s/(1 + T_D s/N)]`` is discretised with the Tustin transform
``s = 2/Te (1-z⁻¹)/(1+z⁻¹)`` (the paper says "Euler", but its definitions ``T_Id = 2T_I``,
``T_Dd`` and ``ν`` are Tustin's; forward Euler would give ν = -2.75, an unstable filter).
The RST form (corrected eq. 5) is ``S' = 1 - ν z⁻¹``, ``R'`` = the printed numerator and
``T' = R'`` with ``T_lead = 0``: the RST form of eq. 5 acts on the error ``r - y`` only, so the
acceleration feed-forward ``q̈^d`` of eq. 3 is *not* part of this controller.
"""

from __future__ import annotations

import math

from .rst import RstController
from .sampling import SAMPLE_TIME

__all__ = ["ctc_gains", "ctc_rst"]


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")
    return value


def ctc_gains(xi: float = 1.0, omega_r: float = 50.0) -> tuple[float, float, float]:
    """PID gains of eq. 4: ``(k, k T_D, k/T_I)``.

    Parameters
    ----------
    xi : float
        Damping ratio ξ [-], > 0.
    omega_r : float
        Closed-loop pulsation ω_r [rad/s], > 0.

    Returns
    -------
    k : float
        Proportional gain [1/s²].
    kTD : float
        Derivative gain k T_D [1/s].
    k_over_TI : float
        Integral gain k/T_I [1/s³].

    Examples
    --------
    >>> ctc_gains(1.0, 50.0)
    (7500.0, 150.0, 125000.0)
    """
    xi, omega_r = _positive("xi", xi), _positive("omega_r", omega_r)
    try:
        gains = ((1 + 2 * xi) * omega_r ** 2, (1 + 2 * xi) * omega_r, omega_r ** 3)
    except OverflowError:
        gains = (math.inf,)
    if not all(math.isfinite(g) for g in gains):
        raise ValueError(f"xi = {xi!r}, omega_r = {omega_r!r} rad/s give PID gains beyond the float range")
    return gains


def ctc_rst(xi: float = 1.0, omega_r: float = 50.0, N: float = 30.0, Te: float = SAMPLE_TIME) -> RstController:
    """CTC outer loop in RST form (corrected eq. 5, Tustin).

    Parameters
    ----------
    xi : float
        Damping ratio ξ [-].
    omega_r : float
        Pulsation ω_r [rad/s].
    N : float
        Derivative filter constant N [-] (filter time constant T_D/N).
    Te : float
        Sample period [s].

    Returns
    -------
    RstController
        ``R = T`` with 3 coefficients, ``S = (1, -ν)``, ``T_lead = 0``.
    """
    N, Te = _positive("N", N), _positive("Te", Te)
    k, kTD, k_TI = ctc_gains(xi, omega_r)
    TD, TI = kTD / k, k / k_TI
    a = N * Te / (2 * TD)
    TId = 2 * TI                       # T_Id = 2 T_I
    TDd = N * Te / (1 + a)             # T_Dd = N Te / (1 + N Te / 2T_D)
    nu = (1 - a) / (1 + a)             # ν = (1 - N Te/2T_D) / (1 + N Te/2T_D)
    R = (k * (1 + Te / TId + TDd / Te),
         k * (-1 - nu - Te / TId * (-1 + nu) - 2 * TDd / Te),
         k * (nu - Te / TId * nu + TDd / Te))
    design = {"controller": "ctc", "xi": float(xi), "omega_r": float(omega_r), "N": N,
              "k": k, "kTD": kTD, "k_over_TI": k_TI, "nu": nu,
              "discretisation": "tustin", "feedforward": "none (T = R, eq. 5)"}
    return RstController(R=R, S=(1.0, -nu), T=R, T_lead=0, Te=Te, design=design)
