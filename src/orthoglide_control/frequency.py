"""Closed-loop frequency-domain figures of merit of the RST loops (paper §5.2, python-control).

The paper tunes GPC "to obtain the same input/output behaviour with the same bandwidth and damping
ratio as for CTC … assessed by comparing the Bode diagram of the controlled loop" (§5.2). This
module gives the quantities behind that comparison for one decoupled axis (the sampled double
integrator of :mod:`.analysis`):

- :func:`reference_transfer`: r→y, ``z^T_lead z^-(1+delay) B T / P_c``, with the anticipation of T
  (GPC previews the reference T_lead samples ahead, so its r→y is not causal as a transfer);
- :func:`bandwidth`: −3 dB bandwidth [rad/s] of a discrete system (python-control's own
  ``bandwidth`` evaluates discrete systems at z = jω, not at z = e^{jωTe}, so it cannot be used);
- :func:`resonance_peak_db`: peak of |H| over [0, π/Te] relative to the DC gain [dB];
- :func:`dominant_damping`: damping ratio [-] and natural pulsation [rad/s] of the slowest
  closed-loop pole (largest |z|), from ``control.damp`` (``s = ln(z)/Te``);
- :func:`weighting`: W(z⁻¹) of eq. 21 as a python-control system.

Every frequency response is python-control's (``TransferFunction.frequency_response`` or the
system evaluated at ``z = e^{jωTe}``).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from .analysis import closed_loop
from .rst import RstController

__all__ = ["LoopFigures", "reference_transfer", "noise_to_control", "weighted_complementary",
           "weighting", "frequency_grid", "bandwidth", "resonance_peak_db", "dominant_damping",
           "loop_figures"]


def _z_power(n: int, Te: float) -> control.TransferFunction:
    """z^n (n >= 0) as a discrete system: an n-sample advance."""
    return control.tf([1.0] + [0.0] * int(n), [1.0], Te)


def reference_transfer(rst: RstController, delay: int = 0, preview: bool = True) -> control.TransferFunction:
    """Closed-loop r→y of one axis [m/m] as a discrete python-control system (dt = Te).

    Parameters
    ----------
    rst : RstController
    delay : int
        Extra loop delay [samples] (0: the plain sampled loop).
    preview : bool
        Include the anticipation ``z^T_lead`` of T (the reference is known T_lead samples ahead, as
        in the controller FMUs). Without it, r is taken as the signal that enters T.
    """
    H = closed_loop(rst, "y/r", delay)
    return H * _z_power(rst.T_lead, rst.Te) if preview and rst.T_lead else H


def noise_to_control(rst: RstController, delay: int = 0) -> control.TransferFunction:
    """Measurement noise b (on y) → outer-loop control u: ``-A R / P_c`` [m/s² per m].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    """
    return closed_loop(rst, "u/b", delay)


def weighting(Te: float, W=((1.0, -0.6), (0.4,))) -> control.TransferFunction:
    """W(z⁻¹) of eq. 21, default ``(1 - 0.6 z⁻¹) / 0.4`` [-], as a discrete system (dt = Te).

    ``W`` = (numerator, denominator) in ascending powers of z⁻¹.

    Parameters
    ----------
    Te : float
        Sample period [s].
    W : (num, den)
        Weighting W(z⁻¹), ascending powers of z⁻¹ [1].
    """
    num, den = (np.asarray(p, float) for p in W)
    n = max(len(num), len(den))
    return control.tf(np.pad(num, (0, n - len(num))), np.pad(den, (0, n - len(den))), Te)


def weighted_complementary(rst: RstController, delay: int = 0, W=((1.0, -0.6), (0.4,))) -> control.TransferFunction:
    """``P W`` of eq. 10-11 (P = y/b = -z^-(1+delay) B R / P_c), the quantity RGPC minimises [-].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    W : (num, den)
        Weighting W(z⁻¹), ascending powers of z⁻¹ [1].
    """
    return closed_loop(rst, "y/b", delay) * weighting(rst.Te, W)


def frequency_grid(Te: float, n: int = 2000, lowest: float = 0.1) -> np.ndarray:
    """Log-spaced pulsations [rad/s] from ``lowest`` to the Nyquist pulsation π/Te (included).

    Parameters
    ----------
    Te : float
        Sample period [s].
    n : int
        Number of pulsations.
    lowest : float
        Lowest pulsation [rad/s].
    """
    return np.logspace(np.log10(lowest), np.log10(np.pi / Te), int(n))


def _check_discrete(sys) -> float:
    if not sys.isdtime(strict=True):
        raise ValueError(f"need a discrete-time system with a sample period, got dt = {sys.dt!r}")
    if not sys.issiso():
        raise ValueError("need a single-input single-output system")
    return float(sys.dt)


def _magnitude(sys, omega) -> np.ndarray:
    return np.asarray(sys.frequency_response(np.atleast_1d(omega)).magnitude, float).ravel()


def bandwidth(sys, dbdrop: float = -3.0) -> float:
    """First pulsation [rad/s] where |H(e^{jωTe})| drops ``dbdrop`` dB below the DC gain.

    Returns ``inf`` if the gain never drops that far up to the Nyquist pulsation π/Te.

    Parameters
    ----------
    sys : control.TransferFunction
        A discrete closed loop.
    dbdrop : float
        Drop below the DC gain that defines the bandwidth [dB].

    Examples
    --------
    A first-order lag ``(1-a)/(1-a z⁻¹)``, a = 0.9, Te = 0.01 s: |H|² = 10^(-0.3) (−3 dB) at
    ``cos ωTe = (1 + a² - 10^0.3 (1-a)²)/(2a)``.

    >>> import control, math
    >>> H = control.tf([0.1], [1.0, -0.9], 0.01)
    >>> round(bandwidth(H), 6), round(math.acos((1 + 0.81 - 10 ** 0.3 * 0.01) / 1.8) / 0.01, 6)
    (10.520778, 10.520778)
    """
    Te = _check_discrete(sys)
    if not (np.isfinite(dbdrop) and dbdrop < 0):
        raise ValueError(f"dbdrop must be a negative number of dB, got {dbdrop!r}")
    level = abs(float(np.real(sys.dcgain()))) * 10 ** (dbdrop / 20.0)
    omega = frequency_grid(Te, lowest=1e-3 / Te * 1e-2)
    below = np.nonzero(_magnitude(sys, omega) < level)[0]
    if below.size == 0:
        return float("inf")
    i = below[0]
    if i == 0:
        raise ValueError("the gain is already below the -3 dB level at the lowest pulsation of the grid")
    return float(brentq(lambda w: _magnitude(sys, w)[0] - level, omega[i - 1], omega[i], xtol=1e-12))


def resonance_peak_db(sys) -> tuple[float, float]:
    """``(20 log10(max_ω |H| / |H(1)|) [dB], pulsation of the peak [rad/s])`` over [0, π/Te].

    ``(0.0, 0.0)`` when |H| never exceeds its DC gain (by more than 1e-9 of it).

    Parameters
    ----------
    sys : control.TransferFunction
        A discrete closed loop.
    """
    Te = _check_discrete(sys)
    dc = abs(float(np.real(sys.dcgain())))
    omega = np.concatenate([[0.0], frequency_grid(Te, n=4000, lowest=1e-2)])
    mag = _magnitude(sys, omega)
    i = int(np.argmax(mag))
    w_peak, m_peak = omega[i], mag[i]
    if 0 < i < len(omega) - 1:  # refine between the neighbours of the grid maximum
        res = minimize_scalar(lambda w: -_magnitude(sys, w)[0], bounds=(omega[i - 1], omega[i + 1]),
                              method="bounded", options={"xatol": 1e-9})
        if -res.fun > m_peak:
            w_peak, m_peak = float(res.x), -float(res.fun)
    if m_peak <= dc * (1.0 + 1e-9):  # no peak: |H| stays at or below its DC gain (rounding aside)
        return 0.0, 0.0
    return float(20.0 * np.log10(m_peak / dc)), float(w_peak)


def dominant_damping(sys) -> tuple[float, float, complex]:
    """Damping ratio ζ [-], natural pulsation ω_n [rad/s] and z-plane location of the slowest pole.

    The slowest pole is the one of largest |z| (``control.damp`` maps z to ``s = ln(z)/Te``,
    ``ζ = -Re(s)/|s|``, ``ω_n = |s|``).

    Parameters
    ----------
    sys : control.TransferFunction
        A discrete closed loop.

    Examples
    --------
    Poles placed at ``exp(s Te)`` with ``s = ω_n(-ζ ± j√(1-ζ²))``, ζ = 0.5, ω_n = 40 rad/s:

    >>> import cmath, control, numpy as np
    >>> s = 40 * complex(-0.5, (1 - 0.25) ** 0.5)
    >>> z = cmath.exp(s * 2.5e-3)
    >>> den = np.real(np.poly([z, z.conjugate(), 0.2]))
    >>> zeta, wn, _ = dominant_damping(control.tf([float(np.sum(den))], den, 2.5e-3))
    >>> round(zeta, 9), round(wn, 6)
    (0.5, 40.0)
    """
    _check_discrete(sys)
    with np.errstate(divide="ignore", invalid="ignore"):  # poles at z = 0 have no s-plane image
        wn, zeta, poles = control.damp(sys, doprint=False)
    k = int(np.argmax(np.abs(poles)))
    return float(zeta[k]), float(wn[k]), complex(poles[k])


@dataclass(frozen=True)
class LoopFigures:
    """Closed-loop r→y figures of one controller (see :func:`loop_figures`).

    Attributes
    ----------
    controller : str
    bandwidth_rad_s : float
        −3 dB bandwidth [rad/s].
    resonance_peak_db : float
        Peak of |y/r| above its DC gain [dB].
    resonance_rad_s : float
        Pulsation of that peak [rad/s] (0 if there is none).
    damping_ratio : float
        ζ of the dominant (slowest) closed-loop pole [-].
    natural_pulsation_rad_s : float
        ω_n of that pole [rad/s].
    complementary_bandwidth_rad_s : float
        −3 dB bandwidth of the feedback loop alone, the complementary sensitivity
        ``z^-(1+delay) B R / P_c`` (= −y/b) [rad/s]; equal to the r→y one when T = R (CTC).
    """

    controller: str
    bandwidth_rad_s: float
    resonance_peak_db: float
    resonance_rad_s: float
    damping_ratio: float
    natural_pulsation_rad_s: float
    complementary_bandwidth_rad_s: float

    def to_dict(self) -> dict:
        """The figures as a dict (field order), for a CSV row."""
        return dict(self.__dict__)


def loop_figures(rst: RstController, delay: int = 0) -> LoopFigures:
    """Bandwidth, resonance peak and dominant damping of the r→y loop of ``rst``.

    The damping is that of the slowest pole of the characteristic polynomial; the RGPC's fixed
    Youla poles (D) cancel in r→y and are faster anyway.

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    """
    H = reference_transfer(rst, delay)
    peak_db, w_peak = resonance_peak_db(H)
    zeta, wn, _ = dominant_damping(closed_loop(rst, "y/d", delay))
    complementary = -1.0 * closed_loop(rst, "y/b", delay)
    return LoopFigures(controller=rst.name, bandwidth_rad_s=bandwidth(H), resonance_peak_db=peak_db,
                       resonance_rad_s=w_peak, damping_ratio=zeta, natural_pulsation_rad_s=wn,
                       complementary_bandwidth_rad_s=bandwidth(complementary))
