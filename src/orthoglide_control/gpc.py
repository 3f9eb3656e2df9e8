"""Generalized predictive control (Clarke et al. 1987) in RST form, paper eq. 6-8.

CARIMA model ``A(z⁻¹) y(t) = z⁻ᵈ B(z⁻¹) u(t-1) + ξ(t)/Δ`` of the sampled double
integrator; the cost (eq. 7) ``J = Σ_{j=N1}^{N2} [r(t+j) - ŷ(t+j)]² + λ Σ_{j=1}^{Nu} Δu(t+j-1)²``
is minimised in receding horizon.  With the Diophantine identities
``1 = E_j ΔA + z⁻ʲ F_j`` and ``B E_j = G_j + z⁻ʲ H_j`` the first optimal increment is
``Δu(t) = Σ_j k_j [r(t+j) - H_j Δu(t-1) - F_j y(t)]`` where ``k`` is the first row of
``(GᵀG + λI)⁻¹ Gᵀ``; hence (eq. 8) ``S' = 1 + z⁻¹ Σ k_j H_j``, ``R' = Σ k_j F_j``,
``T(z) = Σ_{j=N1}^{N2} k_j z^j`` (``T_lead = N2``: the law needs the reference N2 samples ahead).
"""

from __future__ import annotations

import math

import numpy as np

from .rst import RstController
from .sampling import SAMPLE_TIME

__all__ = ["carima_double_integrator", "diophantine_ef", "diophantine_gh",
           "gpc_gain", "gpc_rst"]


def carima_double_integrator(Te: float = SAMPLE_TIME, delay: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH sampling of ``q̈ = w``: ``A = 1 - 2z⁻¹ + z⁻²``, ``B = Te²/2 (1 + z⁻¹)``.

    Parameters
    ----------
    Te : float
        Sample period [s], > 0.
    delay : int
        Extra input-output delay d [samples], >= 0, written as ``d`` leading zeros of B
        (``A y(t) = z⁻ᵈ B u(t-1)``).

    Returns
    -------
    A, B : ndarray
        Coefficients in ascending powers of z⁻¹ (B in m per m/s²).

    Examples
    --------
    >>> A, B = carima_double_integrator(0.1, delay=1)
    >>> A.tolist(), B.tolist()
    ([1.0, -2.0, 1.0], [0.0, 0.005000000000000001, 0.005000000000000001])
    """
    Te = float(Te)
    if not (math.isfinite(Te) and Te > 0):
        raise ValueError(f"Te must be a finite sample period > 0 s, got {Te!r}")
    if isinstance(delay, bool) or int(delay) != delay or delay < 0:
        raise ValueError(f"delay must be an integer >= 0 samples, got {delay!r}")
    A = np.array([1.0, -2.0, 1.0])
    B = np.concatenate([np.zeros(int(delay)), Te ** 2 / 2 * np.array([1.0, 1.0])])
    return A, B


def diophantine_ef(A_delta: np.ndarray, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Solve ``1 = E_j Ã + z⁻ʲ F_j`` for ``Ã = ΔA`` (monic), ``deg E_j = j-1``.

    Parameters
    ----------
    A_delta : numpy.ndarray
        Δ A, ascending z⁻¹ [1].
    j : int
        Prediction step [samples], >= 1.

    Returns
    -------
    E : ndarray, length j
    F : ndarray, length ``len(Ã) - 1``
    """
    a = np.asarray(A_delta, dtype=float)
    if a[0] != 1.0:
        raise ValueError(f"A_delta must be monic (A_delta[0] = 1), got A_delta[0] = {a[0]!r}")
    if j < 1:
        raise ValueError(f"prediction step j must be >= 1, got {j!r}")
    E = np.zeros(j)
    rem = np.zeros(j + len(a))
    rem[0] = 1.0
    for i in range(j):                 # long division of 1 by Ã
        E[i] = rem[i]
        rem[i:i + len(a)] -= E[i] * a
    return E, rem[j:j + len(a) - 1].copy()


def diophantine_gh(B: np.ndarray, E: np.ndarray, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Split ``B E_j = G_j + z⁻ʲ H_j`` with ``deg G_j = j-1``.

    Parameters
    ----------
    B : numpy.ndarray
        Model numerator, ascending z⁻¹ [s²].
    E : numpy.ndarray
        E_j of :func:`diophantine_ef` [1].
    j : int
        Prediction step [samples], >= 1.

    Returns
    -------
    G : ndarray, length j (step-response coefficients g_0..g_{j-1})
    H : ndarray, length ``len(B) - 1`` (at least 1)
    """
    be = np.convolve(np.asarray(B, dtype=float), E)
    be = np.concatenate([be, np.zeros(max(0, j + max(len(B) - 1, 1) - len(be)))])
    return be[:j].copy(), be[j:j + max(len(B) - 1, 1)].copy()


def _check_tuning(N1: int, N2: int, Nu: int, lam: float) -> None:
    for name, v in (("N1", N1), ("N2", N2), ("Nu", Nu)):
        if isinstance(v, bool) or int(v) != v:
            raise ValueError(f"{name} must be an integer, got {v!r}")
    if N1 < 1:
        raise ValueError(f"N1 must be >= 1, got {N1}")
    if N2 < N1:
        raise ValueError(f"N2 must be >= N1 = {N1}, got {N2}")
    if not 1 <= Nu <= N2:
        raise ValueError(f"Nu must be in [1, N2 = {N2}], got {Nu}")
    if not (math.isfinite(lam) and lam >= 0):
        raise ValueError(f"lam must be finite and >= 0, got {lam!r}")


def gpc_gain(G_step: np.ndarray, N1: int, N2: int, Nu: int, lam: float) -> np.ndarray:
    """First row k of ``(GᵀG + λI)⁻¹ Gᵀ``, G the (N2-N1+1)×Nu dynamic matrix.

    ``G[j-N1, i] = g_{j-1-i}`` (zero for negative index) from the step-response
    coefficients ``G_step = (g_0, g_1, ...)``; ``k[j-N1]`` multiplies ``r(t+j) - f(t+j)``.

    Parameters
    ----------
    G_step : numpy.ndarray
        Step-response coefficients g_1, g_2, ... of the model [s²].
    N1, N2 : int
        Output horizons [samples].
    Nu : int
        Control horizon [samples].
    lam : float
        Control weighting λ [m²/(m/s²)²].
    """
    G = np.zeros((N2 - N1 + 1, Nu))
    for row, j in enumerate(range(N1, N2 + 1)):
        for i in range(Nu):
            if j - 1 - i >= 0:
                G[row, i] = G_step[j - 1 - i]
    M = G.T @ G + lam * np.eye(Nu)
    if np.linalg.cond(M) > 1e14:
        raise ValueError(f"GᵀG + λI is singular (cond {np.linalg.cond(M):.3g}) for N1={N1}, "
                         f"N2={N2}, Nu={Nu}, lam={lam}: increase lam or N2, or reduce Nu")
    return np.linalg.solve(M, G.T)[0]


def gpc_rst(A, B, N1: int = 1, N2: int = 10, Nu: int = 1, lam: float = 1e-9,
            Te: float = SAMPLE_TIME) -> RstController:
    """GPC law of eq. 7 as an RST controller (eq. 8).

    Parameters
    ----------
    A, B : array_like
        CARIMA polynomials, A [1] monic, B [s²] with the delays as leading zeros (ascending z⁻¹).
    N1, N2 : int
        Output horizons [samples], ``1 <= N1 <= N2``. The delay-aware design for one
        extra sample uses N1 = 2, N2 = 11.
    Nu : int
        Control horizon [samples], ``1 <= Nu <= N2``.
    lam : float
        Control weighting λ [m²/(m/s²)²], >= 0.
    Te : float
        Sample period [s].

    Returns
    -------
    RstController
        ``T_lead = N2``; an :class:`~orthoglide_control.rst.RstFilter` needs
        ``preview_steps >= N2`` (paper tuning: counts (3, 2, 10), T_lead 10).
    """
    N1, N2, Nu, lam = int(N1), int(N2), int(Nu), float(lam)
    _check_tuning(N1, N2, Nu, lam)
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    A_delta = np.convolve(A, [1.0, -1.0])
    E, _ = diophantine_ef(A_delta, N2)
    G_step, _ = diophantine_gh(B, E, N2)
    k = gpc_gain(G_step, N1, N2, Nu, lam)
    R = np.zeros(len(A_delta) - 1)
    Hsum = np.zeros(max(len(B) - 1, 1))
    for kj, j in zip(k, range(N1, N2 + 1)):
        Ej, Fj = diophantine_ef(A_delta, j)
        _, Hj = diophantine_gh(B, Ej, j)
        R += kj * Fj
        Hsum += kj * Hj
    S = np.concatenate([[1.0], Hsum])
    T = k[::-1]                        # T[i] multiplies r(t + N2 - i)
    delay = int(np.argmax(B != 0)) if np.any(B != 0) else 0
    design = {"controller": "gpc", "N1": N1, "N2": N2, "Nu": Nu, "lam": lam,
              "model_delay_steps": delay, "A": A.tolist(), "B": B.tolist()}
    return RstController(R=tuple(R), S=tuple(S), T=tuple(T), T_lead=N2, Te=Te, design=design)
