"""Closed-loop analysis of an RST controller on the sampled double integrator (python-control).

Plant (one decoupled axis after the computed-torque inner loop): ``A y(t) = z⁻¹ B u(t)``
with the exact ZOH model ``A = 1 - 2z⁻¹ + z⁻²``, ``B = Te²/2 (1 + z⁻¹)`` by default, plus an
optional *extra* loop delay of ``delay`` samples (e.g. the sample a Jacobi co-simulation host
adds).  With the RST law ``S Δ u = -R y + T r`` the loop transfers are::

    L    = z^-(1+delay) B R / (Δ A S)                     open loop (broken at u)
    P_c  = Δ A S + z^-(1+delay) B R                       characteristic polynomial
    y/d  = Δ A S / P_c                                    sensitivity (output disturbance)
    y/b  = -z^-(1+delay) B R / P_c                        -complementary sensitivity
    u/b  = -A R / P_c                                     noise (on y) to control [m/s² per m]
    y/r  = z^-(1+delay) B T / P_c
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from .gpc import carima_double_integrator
from .rst import RstController
from .errors import UnstableDesignError

__all__ = ["UnstableDesignError", "LoopAnalysis", "characteristic_polynomial", "closed_loop_poles",
           "is_stable", "check_stable", "open_loop", "closed_loop", "margins", "frequency_response",
           "sensitivity_peak", "complementary_peak", "noise_to_control_nyquist",
           "noise_to_control_peak", "bode_data", "load_step_settling_time", "analyse", "STABILITY_TOLERANCE"]

#: Closed-loop poles with |z| >= 1 - STABILITY_TOLERANCE count as unstable.
STABILITY_TOLERANCE = 1e-9


def _model(rst, A, B):
    if A is None or B is None:
        A0, B0 = carima_double_integrator(rst.Te)
        A = A0 if A is None else A
        B = B0 if B is None else B
    return np.asarray(A, float), np.asarray(B, float)


def _add(a, b):
    n = max(len(a), len(b))
    return np.pad(a, (0, n - len(a))) + np.pad(b, (0, n - len(b)))


def _parts(rst, delay, A, B):
    """(Δ A S, z^-(1+delay) B R, A R) coefficient arrays, ascending z⁻¹."""
    if int(delay) != delay or delay < 0:
        raise ValueError(f"delay must be an integer >= 0 samples, got {delay!r}")
    A, B = _model(rst, A, B)
    das = np.convolve(np.convolve(A, [1.0, -1.0]), rst.S)
    zbr = np.concatenate([np.zeros(1 + int(delay)), np.convolve(B, rst.R)])
    return das, zbr, np.convolve(A, rst.R)


def characteristic_polynomial(rst: RstController, delay: int = 0, A=None, B=None) -> np.ndarray:
    """``P_c = Δ A S + z^-(1+delay) B R`` in ascending powers of z⁻¹.

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    das, zbr, _ = _parts(rst, delay, A, B)
    return np.trim_zeros(_add(das, zbr), "b")


def closed_loop_poles(rst: RstController, delay: int = 0, A=None, B=None) -> np.ndarray:
    """Closed-loop poles in the z plane (roots of ``z^n P_c(z⁻¹)``), sorted by decreasing |z|.

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    poles = np.roots(characteristic_polynomial(rst, delay, A, B))
    return poles[np.argsort(-np.abs(poles))]


def is_stable(rst: RstController, delay: int = 0, A=None, B=None) -> bool:
    """True if every closed-loop pole satisfies ``|z| < 1 - STABILITY_TOLERANCE``.

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    poles = closed_loop_poles(rst, delay, A, B)
    return bool(np.all(np.abs(poles) < 1.0 - STABILITY_TOLERANCE))


def check_stable(rst: RstController, delay: int = 0, A=None, B=None) -> RstController:
    """Return ``rst`` or raise :class:`UnstableDesignError` naming the largest pole.

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    poles = closed_loop_poles(rst, delay, A, B)
    if not np.all(np.abs(poles) < 1.0 - STABILITY_TOLERANCE):
        p = poles[0]
        raise UnstableDesignError(
            f"{rst.name} design is unstable with {delay} extra sample(s) of loop delay: closed-loop pole "
            f"{p.real:.6g}{p.imag:+.6g}j has |z| = {abs(p):.6g}, expected < 1")
    return rst


def _tf(num, den, Te):
    n = max(len(num), len(den))
    return control.TransferFunction(np.pad(num, (0, n - len(num))), np.pad(den, (0, n - len(den))), Te)


def open_loop(rst: RstController, delay: int = 0, A=None, B=None) -> control.TransferFunction:
    """Open loop ``L = z^-(1+delay) B R / (Δ A S)`` as a discrete python-control system (dt = Te).

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    das, zbr, _ = _parts(rst, delay, A, B)
    return _tf(zbr, das, rst.Te)


def closed_loop(rst: RstController, which: str, delay: int = 0, A=None, B=None) -> control.TransferFunction:
    """Closed-loop transfer ``which`` in {"y/d", "y/b", "u/b", "y/r"} (dt = Te, T_lead ignored for y/r).

    Parameters
    ----------
    rst : RstController
        The controller.
    which : str
        ``"y/d"``, ``"y/b"``, ``"u/b"`` or ``"y/r"``.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    das, zbr, ar = _parts(rst, delay, A, B)
    pc = _add(das, zbr)
    if which == "y/r":
        _, B_ = _model(rst, A, B)
        num = np.concatenate([np.zeros(1 + int(delay)), np.convolve(B_, rst.T)])
        return _tf(num, pc, rst.Te)
    nums = {"y/d": das, "y/b": -zbr, "u/b": -ar}
    if which not in nums:
        raise ValueError(f"which must be one of ['y/d', 'y/b', 'u/b', 'y/r'], got {which!r}")
    return _tf(nums[which], pc, rst.Te)


def frequency_response(rst: RstController, which: str, omega: np.ndarray, delay: int = 0,
                       A=None, B=None) -> np.ndarray:
    """Complex response of :func:`closed_loop` at pulsations ``omega`` [rad/s] (< π/Te).

    Parameters
    ----------
    rst : RstController
        The controller.
    which : str
        ``"y/d"``, ``"y/b"``, ``"u/b"`` or ``"y/r"``.
    omega : array_like
        Pulsations [rad/s], below π/Te.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    return np.asarray(closed_loop(rst, which, delay, A, B)(np.exp(1j * np.asarray(omega) * rst.Te)))


def _grid(rst, n=2000):
    return np.linspace(0.0, np.pi / rst.Te, n)


def sensitivity_peak(rst: RstController, delay: int = 0, A=None, B=None) -> float:
    """``max_ω |y/d|`` (modulus margin = 1 / this) [-].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    return float(np.max(np.abs(frequency_response(rst, "y/d", _grid(rst), delay, A, B))))


def complementary_peak(rst: RstController, delay: int = 0, A=None, B=None) -> float:
    """``max_ω |y/b|``: peak of the complementary sensitivity [-].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    return float(np.max(np.abs(frequency_response(rst, "y/b", _grid(rst), delay, A, B))))


def noise_to_control_nyquist(rst: RstController, delay: int = 0, A=None, B=None) -> float:
    """``|u/b|`` at the Nyquist pulsation π/Te [m/s² per m].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    return float(abs(frequency_response(rst, "u/b", [np.pi / rst.Te], delay, A, B)[0]))


def noise_to_control_peak(rst: RstController, delay: int = 0, A=None, B=None) -> float:
    """``max_ω |u/b|`` [m/s² per m].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    return float(np.max(np.abs(frequency_response(rst, "u/b", _grid(rst), delay, A, B))))


def margins(rst: RstController, delay: int = 0, A=None, B=None) -> dict:
    """Gain margin [-] and [dB], phase margin [deg], crossover pulsations [rad/s] of L.

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    """
    gm, pm, _, wpc, wgc, _ = control.stability_margins(open_loop(rst, delay, A, B))
    gm_db = float(20 * np.log10(gm)) if np.isfinite(gm) and gm > 0 else float("inf")
    return {"gain_margin": float(gm), "gain_margin_db": gm_db, "phase_margin_deg": float(pm),
            "phase_crossover_rad_s": float(wpc), "gain_crossover_rad_s": float(wgc)}


def bode_data(rst: RstController, delay: int = 0, A=None, B=None, omega=None):
    """Bode data of the open loop: (omega [rad/s], magnitude [-], phase [rad]).

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    omega : array_like or None
        Pulsations [rad/s]; None: 400 log-spaced up to π/Te.
    """
    if omega is None:
        omega = np.logspace(-1, np.log10(np.pi / rst.Te), 400)
    resp = open_loop(rst, delay, A, B).frequency_response(omega)
    return np.asarray(omega), np.abs(resp.complex).ravel(), np.unwrap(np.angle(resp.complex).ravel())


def load_step_settling_time(rst: RstController, delay: int = 0, A=None, B=None, tol: float = 0.05,
                            horizon: float = 2.0) -> float:
    """Settling time [s] of y after a step disturbance on the control input w (a load step).

    Response of ``y/w_d = z^-(1+delay) B S Δ / P_c`` to a unit step; returns the first time
    after which ``|y| <= tol · max |y|`` for the rest of ``horizon`` [s].

    Parameters
    ----------
    rst : RstController
        The controller.
    delay : int
        Extra loop delay of the host [samples].
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    tol : float
        Settling band, a fraction of the peak [1].
    horizon : float
        Length of the simulated response [s].
    """
    from scipy.signal import lfilter
    das, zbr, _ = _parts(rst, delay, A, B)
    _, B_ = _model(rst, A, B)
    num = np.concatenate([np.zeros(1 + int(delay)), np.convolve(np.convolve(B_, rst.S), [1.0, -1.0])])
    y = lfilter(num, _add(das, zbr), np.ones(int(round(horizon / rst.Te))))
    outside = np.nonzero(np.abs(y) > tol * np.max(np.abs(y)))[0]
    return float((outside[-1] + 1) * rst.Te) if outside.size else 0.0


@dataclass(frozen=True)
class LoopAnalysis:
    """Summary of one RST loop.

    Attributes
    ----------
    poles : ndarray
        Closed-loop poles (z plane) [1], decreasing |z|.
    max_pole_modulus : float
        max |z| [-]; stable iff < 1.
    stable : bool
    margins : dict
        See :func:`margins` (gain [-], dB, phase [deg], crossovers [rad/s]).
    sensitivity_peak, complementary_peak : float
        max |y/d|, max |y/b| [-].
    noise_to_control_nyquist, noise_to_control_peak : float
        |u/b| at π/Te and its maximum [m/s² per m].
    load_step_settling_time : float
        5 % settling time of y after a step on w [s].
    delay : int
        Extra loop delay [samples].
    bode : tuple
        Open-loop Bode data of :func:`bode_data`, (omega [rad/s], magnitude [-], phase [rad]).
    """

    poles: np.ndarray
    max_pole_modulus: float
    stable: bool
    margins: dict
    sensitivity_peak: float
    complementary_peak: float
    noise_to_control_nyquist: float
    noise_to_control_peak: float
    load_step_settling_time: float
    delay: int = 0
    bode: tuple = field(default=(), repr=False)

    def to_dict(self) -> dict:
        """JSON-friendly dict (poles as [re, im] pairs)."""
        return {"closed_loop_poles": [[float(p.real), float(p.imag)] for p in self.poles],
                "max_pole_modulus": self.max_pole_modulus, "stable": self.stable,
                "margins": self.margins, "sensitivity_peak": self.sensitivity_peak,
                "complementary_peak": self.complementary_peak,
                "noise_to_control_nyquist": self.noise_to_control_nyquist,
                "noise_to_control_peak": self.noise_to_control_peak,
                "load_step_settling_time": self.load_step_settling_time, "delay": self.delay}


def analyse(rst: RstController, A=None, B=None, delay: int = 0) -> LoopAnalysis:
    """Analyse ``rst`` on the plant (A, B) (default: ZOH double integrator) with ``delay`` extra samples.

    Parameters
    ----------
    rst : RstController
        The controller.
    A, B : array_like or None
        Plant polynomials, A [1] and B [s²] in ascending z⁻¹; None: the ZOH double integrator at ``rst.Te``.
    delay : int
        Extra loop delay of the host [samples].
    """
    poles = closed_loop_poles(rst, delay, A, B)
    stable = bool(np.all(np.abs(poles) < 1.0 - STABILITY_TOLERANCE))
    return LoopAnalysis(poles=poles, max_pole_modulus=float(np.max(np.abs(poles))), stable=stable,
                        margins=margins(rst, delay, A, B),
                        sensitivity_peak=sensitivity_peak(rst, delay, A, B),
                        complementary_peak=complementary_peak(rst, delay, A, B),
                        noise_to_control_nyquist=noise_to_control_nyquist(rst, delay, A, B),
                        noise_to_control_peak=noise_to_control_peak(rst, delay, A, B),
                        load_step_settling_time=load_step_settling_time(rst, delay, A, B),
                        delay=int(delay), bode=bode_data(rst, delay, A, B))
