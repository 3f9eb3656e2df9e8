"""Youla robustification of an RST controller (paper eq. 9-14 and 21) as an SOCP.

With the Youla parameter ``Q1 = N/D`` (``D = (1 - D_pole z⁻¹)^deg_D`` fixed, N free,
Q2 = 0) the robustified controller is (eq. 9)::

    R = R' D + Δ A N,    S = S' D - z⁻¹ B N,    T = T' D

(``B`` carries the model's delay as leading zeros; use the same (A, B) as the base design).
The closed-loop characteristic polynomial is ``D · (ΔA S' + z⁻¹ B R')``, so the poles of the
base loop are kept and ``y/r = z⁻¹ B T' / (ΔA S' + z⁻¹ B R')`` is unchanged.  Every other
closed-loop transfer is affine in the coefficients of N:

* ``P = -z⁻¹ B R / (D P_c)`` (eq. 10, seen by a multiplicative input uncertainty) — minimise
  ``||P W||∞`` (eq. 11) on a frequency grid with an epigraph variable γ (second-order cones);
* ``y/d = ΔA S / (D P_c)`` (sensitivity) — its step response stays inside an envelope (eq. 13-14);
* ``u/b = -A R / (D P_c)`` — its response to a fixed seeded white-noise realisation is bounded.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

from .rst import RstController
from .errors import YoulaDesignError

__all__ = ["YoulaDesignError", "youla_robustify", "YoulaProblem", "youla_problem", "envelope",
           "noise_realisation", "DEFAULT_YD_UPPER", "DEFAULT_YD_LOWER"]

#: Upper envelope of the y/d step response: ((t_end [s], bound [-]), ...), t < t_end.
DEFAULT_YD_UPPER = ((0.006, 1.0), (0.030, 0.6), (0.090, 0.15), (math.inf, 0.02))
#: Lower envelope of the y/d step response, same layout.
DEFAULT_YD_LOWER = ((0.060, -0.6), (0.090, -0.15), (math.inf, -0.02))


def _poly(*factors) -> np.ndarray:
    out = np.array([1.0])
    for f in factors:
        out = np.convolve(out, np.asarray(f, dtype=float))
    return out


def _add(a, b) -> np.ndarray:
    n = max(len(a), len(b))
    return np.pad(a, (0, n - len(a))) + np.pad(b, (0, n - len(b)))


def envelope(spec, t: np.ndarray, name: str) -> np.ndarray:
    """Piecewise-constant bound from ((t_end, value), ...); bound applies for t < t_end.

    Parameters
    ----------
    spec : sequence of (t_end, value)
        Segments: ``value`` [1] holds for t < t_end [s]; the last t_end is inf.
    t : numpy.ndarray
        Times [s].
    name : str
        Name of the envelope in messages.
    """
    spec = [(math.inf if te is None else float(te), float(v)) for te, v in spec]
    if not spec or spec[-1][0] != math.inf:
        raise ValueError(f"{name} must end with an open segment (inf, value), got {spec!r}")
    if any(b[0] <= a[0] for a, b in zip(spec, spec[1:])):
        raise ValueError(f"{name} segment end times must increase, got {spec!r}")
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        out[i] = next(v for te, v in spec if ti < te)
    return out


def noise_realisation(samples: int, variance: float, seed: int) -> np.ndarray:
    """The fixed white-noise realisation b(t) [m] of the u/b template: ``samples`` values of
    variance ``variance`` [m²] from ``numpy.random.default_rng(seed)``.

    Parameters
    ----------
    samples : int
        Number of values.
    variance : float
        Their variance [m²].
    seed : int
        Seed of ``numpy.random.default_rng``.
    """
    rng = np.random.default_rng(int(seed))
    return math.sqrt(float(variance)) * rng.standard_normal(int(samples))


def _freq_grid(n_freq: int) -> np.ndarray:
    """Normalised pulsations ω Te [rad/sample] in [0, π]: log-spaced plus linear."""
    half = max(n_freq // 2, 2)
    return np.unique(np.concatenate([[0.0], np.logspace(-4, np.log10(np.pi), half),
                                     np.linspace(0.0, np.pi, n_freq - half)]))


def _freqz(p: np.ndarray, zinv: np.ndarray) -> np.ndarray:
    return np.polyval(np.asarray(p)[::-1], zinv)


class YoulaProblem:
    """Affine maps N ↦ closed-loop responses, shared by the optimiser and the checks.

    Attributes (all for ``N = scale · n``): ``freq_a + freq_b @ n`` = P W on ``omega``;
    ``yd0 + yd_M @ n`` = y/d step response on ``t``; ``ub0 + ub_M @ n`` = u/b noise response.

    Parameters
    ----------
    base : RstController
        Nominal design.
    A, B : array_like
        Model polynomials, A [1], B [s²], ascending z⁻¹.
    D : numpy.ndarray
        Fixed denominator of Q1 [1].
    W : (num, den)
        Weighting W(z⁻¹) [1].
    omega : numpy.ndarray
        Normalised pulsations ω Te [rad].
    horizon_steps : int
        Length of the y/d step response [samples].
    noise : numpy.ndarray
        Noise realisation b(t) [m].
    """

    def __init__(self, base, A, B, D, W, omega, horizon_steps, noise):
        self.base, self.A, self.B, self.D = base, np.asarray(A, float), np.asarray(B, float), D
        self.A_delta = _poly(self.A, [1.0, -1.0])
        self.zB = np.concatenate([[0.0], self.B])                      # z⁻¹ B
        self.Pc = _add(_poly(self.A_delta, base.S), _poly(self.zB, base.R))
        self.den = _poly(D, self.Pc)                                   # D · P_c
        self.n_coef = None
        self.scale = 1.0 / float(np.sum(np.abs(self.B)))               # N = scale · n
        self.omega, self.t_steps, self.noise = omega, horizon_steps, noise
        self.W = W

    def build(self, deg_N: int) -> "YoulaProblem":
        """Fill the affine maps for ``deg_N + 1`` coefficients of N.

        Parameters
        ----------
        deg_N : int
            Degree of N.
        """
        base, sc = self.base, self.scale
        zinv = np.exp(-1j * self.omega)
        Wf = _freqz(self.W[0], zinv) / _freqz(self.W[1], zinv)
        den_f = _freqz(self.den, zinv)
        self.freq_a = -_freqz(_poly(self.zB, base.R, self.D), zinv) * Wf / den_f
        basis_f = -_freqz(_poly(self.zB, self.A_delta), zinv) * Wf / den_f * sc
        self.freq_b = np.stack([basis_f * zinv ** k for k in range(deg_N + 1)], axis=1)
        step = np.ones(self.t_steps)
        self.yd0 = lfilter(_poly(self.A_delta, base.S, self.D), self.den, step)
        g = lfilter(-_poly(self.zB, self.A_delta) * sc, self.den, step)
        self.yd_M = _shift_columns(g, deg_N)
        self.ub0 = lfilter(-_poly(self.A, base.R, self.D), self.den, self.noise)
        h = lfilter(-_poly(self.A, self.A_delta) * sc, self.den, self.noise)
        self.ub_M = _shift_columns(h, deg_N)
        self.n_coef = deg_N + 1
        return self

    def controller_polys(self, n: np.ndarray):
        """(R, S, T) coefficient arrays of eq. 9 for ``N = scale · n``.

        Parameters
        ----------
        n : numpy.ndarray
            Scaled coefficients of N (``N = scale · n``) [1].
        """
        N = np.asarray(n, float) * self.scale
        R = _add(_poly(self.base.R, self.D), _poly(self.A_delta, N))
        S = _add(_poly(self.base.S, self.D), -_poly(self.zB, N))
        T = _poly(self.base.T, self.D)
        return R, S, T


def _shift_columns(x: np.ndarray, deg_N: int) -> np.ndarray:
    cols = [np.concatenate([np.zeros(k), x[:len(x) - k]]) for k in range(deg_N + 1)]
    return np.stack(cols, axis=1)


def youla_problem(base: RstController, A, B, deg_N=4, D_pole=0.6, deg_D=5,
                  W=((1.0, -0.6), (0.4,)), noise_samples=400, noise_variance=1e-9,
                  noise_seed=2012, n_freq=800, horizon=0.5) -> YoulaProblem:
    """Build the affine maps of the robustification problem (no optimisation).

    Parameters
    ----------
    base : RstController
        Nominal design (e.g. the GPC) for the model (A, B).
    A, B : array_like
        Model polynomials, A [1], B [s²], ascending z⁻¹.
    deg_N : int
        Degree of the numerator N.
    D_pole : float
        Pole of the fixed denominator D [1].
    deg_D : int
        Degree of D.
    W : (num, den)
        Weighting W(z⁻¹) [1].
    noise_samples : int
        Length of the noise realisation.
    noise_variance : float
        Its variance [m²].
    noise_seed : int
        Its seed.
    n_freq : int
        Number of frequency points.
    horizon : float
        Length of the y/d step response [s].
    """
    Te = base.Te
    D = _poly(*([[1.0, -float(D_pole)]] * int(deg_D)))
    noise = noise_realisation(noise_samples, noise_variance, noise_seed)
    steps = int(round(horizon / Te))
    W = (np.asarray(W[0], float), np.asarray(W[1], float))
    return YoulaProblem(base, A, B, D, W, _freq_grid(int(n_freq)), steps, noise).build(int(deg_N))


def _check_settings(deg_N, D_pole, deg_D, noise_bound, noise_samples, noise_variance, n_freq, horizon):
    ints = {"deg_N": (deg_N, 0), "deg_D": (deg_D, 0), "noise_samples": (noise_samples, 1),
            "n_freq": (n_freq, 16)}
    for name, (v, lo) in ints.items():
        if isinstance(v, bool) or int(v) != v or v < lo:
            raise ValueError(f"{name} must be an integer >= {lo}, got {v!r}")
    if not (-1.0 < float(D_pole) < 1.0):
        raise ValueError(f"D_pole must be in (-1, 1) so that Q1 = N/D is stable, got {D_pole!r}")
    for name, v in (("noise_bound", noise_bound), ("noise_variance", noise_variance), ("horizon", horizon)):
        if not (math.isfinite(float(v)) and float(v) > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v!r}")


def _solve(prob: YoulaProblem, env: tuple | None, noise_bound: float | None, solver: str,
           objective: str = "hinf"):
    """Solve the SOCP; returns (status, n, gamma). ``env`` = (upper, lower) arrays or None."""
    import cvxpy as cp
    n = cp.Variable(prob.n_coef)
    gam = cp.Variable()
    fa, fb = prob.freq_a, prob.freq_b
    re = fa.real + fb.real @ n
    im = fa.imag + fb.imag @ n
    cons = [cp.norm(cp.vstack([re, im]), 2, axis=0) <= gam]
    if env is not None:
        s = prob.yd0 + prob.yd_M @ n
        cons += [s <= env[0], s >= env[1]]
    u = prob.ub0 + prob.ub_M @ n
    if noise_bound is not None:
        cons += [cp.abs(u) <= noise_bound]
    goal = gam if objective == "hinf" else cp.max(cp.abs(u))
    pb = cp.Problem(cp.Minimize(goal), cons)
    try:
        pb.solve(solver=solver)
    except cp.error.SolverError as exc:
        raise YoulaDesignError(f"solver {solver!r} failed on the Youla problem: {exc}") from exc
    value = None if n.value is None else np.array(n.value)
    return pb.status, value, (None if pb.value is None else float(pb.value))


def _diagnose(prob, env, noise_bound, solver) -> str:
    """Name the constraint that makes the problem infeasible."""
    ok_noise_only = _solve(prob, None, noise_bound, solver)[0] == "optimal"
    ok_env_only = _solve(prob, env, None, solver)[0] == "optimal"
    if not ok_env_only:
        return "the y/d step-response envelope (yd_upper/yd_lower) cannot be met even without the noise bound"
    status, _, best = _solve(prob, env, None, solver, objective="noise")
    extra = f"; the smallest bound compatible with the envelope is about {best:.4g} m/s²" if status == "optimal" else ""
    if not ok_noise_only:
        return (f"the noise bound |u| <= noise_bound = {noise_bound} m/s² cannot be met even without the "
                f"y/d envelope{extra}")
    return (f"the noise bound |u| <= noise_bound = {noise_bound} m/s² and the y/d envelope cannot be met "
            f"together{extra}")


def _spec_json(spec):
    return [[None if math.isinf(float(te)) else float(te), float(v)] for te, v in spec]


def youla_robustify(base: RstController, A, B, deg_N: int = 4, D_pole: float = 0.6, deg_D: int = 5,
                    W=((1.0, -0.6), (0.4,)), noise_bound: float = 4.5, noise_samples: int = 400,
                    noise_variance: float = 1e-9, noise_seed: int = 2012,
                    yd_upper=DEFAULT_YD_UPPER, yd_lower=DEFAULT_YD_LOWER, n_freq: int = 800,
                    horizon: float = 0.5, solver: str = "CLARABEL") -> RstController:
    """Robustify ``base`` with ``Q1 = N/D`` by solving eq. 11 with the templates of eq. 13-14.

    Parameters
    ----------
    base : RstController
        Nominal design (e.g. the GPC) for the model (A, B).
    A, B : array_like
        Model polynomials used by the base design, A [1], B [s²] with the delay's leading zeros.
    deg_N : int
        Degree of the numerator N (``deg_N + 1`` free coefficients).
    D_pole : float
        Pole of the fixed denominator ``D = (1 - D_pole z⁻¹)^deg_D`` [1], ``|D_pole| < 1``.
    deg_D : int
        Degree of D.
    W : (num, den)
        Weighting W(z⁻¹) of eq. 21 (default ``(1 - 0.6 z⁻¹)/0.4``).
    noise_bound : float
        Bound on |u(t)| [m/s²] for the u/b response to the noise realisation.
    noise_samples : int
        Length of the fixed white-noise realisation b(t).
    noise_variance : float
        Its variance [m²].
    noise_seed : int
        Its seed (``numpy.random.default_rng(noise_seed)``).
    yd_upper, yd_lower : sequence of (t_end [s], bound [-])
        Piecewise-constant envelopes of the y/d step response (bound holds for t < t_end;
        the last t_end is ``inf``). Times are sampled at ``t = k Te``.
    n_freq : int
        Number of frequency points on [0, π/Te].
    horizon : float
        Length of the y/d step response checked [s].
    solver : str
        cvxpy solver name.

    Returns
    -------
    RstController
        Robustified controller; ``design`` records every setting and ``gamma`` = min ||PW||∞.

    Raises
    ------
    YoulaDesignError
        The templates are infeasible (the message names the constraint) or the solver failed.
    """
    _check_settings(deg_N, D_pole, deg_D, noise_bound, noise_samples, noise_variance, n_freq, horizon)
    prob = youla_problem(base, A, B, deg_N, D_pole, deg_D, W, noise_samples, noise_variance,
                         noise_seed, n_freq, horizon)
    t = np.arange(prob.t_steps) * base.Te
    env = (envelope(yd_upper, t, "yd_upper"), envelope(yd_lower, t, "yd_lower"))
    if np.any(env[1] > env[0]):
        raise ValueError("yd_lower must lie below yd_upper at every time")
    status, n, gamma = _solve(prob, env, float(noise_bound), solver)
    if status in ("infeasible", "infeasible_inaccurate"):
        raise YoulaDesignError("Youla robustification infeasible: " + _diagnose(prob, env, noise_bound, solver))
    if status != "optimal" or n is None:
        raise YoulaDesignError(f"Youla robustification failed: solver {solver!r} returned status {status!r}")
    R, S, T = prob.controller_polys(n)
    design = {"controller": "rgpc" if base.name == "gpc" else f"youla({base.name})",
              "base": base.to_dict(), "deg_N": int(deg_N), "D_pole": float(D_pole), "deg_D": int(deg_D),
              "W_num": [float(v) for v in W[0]], "W_den": [float(v) for v in W[1]],
              "noise_bound": float(noise_bound), "noise_samples": int(noise_samples),
              "noise_variance": float(noise_variance), "noise_seed": int(noise_seed),
              "yd_upper": _spec_json(yd_upper), "yd_lower": _spec_json(yd_lower),
              "n_freq": int(n_freq), "horizon": float(horizon), "solver": solver,
              "gamma": gamma, "N": (n * prob.scale).tolist(), "D": prob.D.tolist()}
    return RstController(R=tuple(R), S=tuple(S), T=tuple(T), T_lead=base.T_lead, Te=base.Te, design=design)
