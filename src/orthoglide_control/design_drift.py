"""How far a re-solved design moved from the committed one, quantity by quantity.

Used by ``orthoglide design --update-builtins`` (which prints every deviation) and by the test
that re-solves every built-in design: a new numpy, cvxpy or Clarabel that moves a design is caught
and named there, and cannot silently change the FMUs (they carry the committed design).

The quantities and their tolerances (:data:`TOLERANCES`):

- the R, S and T coefficients, relative to the polynomial's largest coefficient magnitude [-];
- the closed-loop poles, as the coefficients of their characteristic polynomial (eq. 12, on the
  sampled double integrator) relative to its largest one [-], and the largest pole modulus |z| [-],
  absolute, with a looser tolerance: the RGPC's poles include the five-fold pole of the Youla
  denominator D, and a root of multiplicity m moves like the m-th root of a coefficient change
  (measured: 1.3e-7 on R moved the computed |z| near 0.6 by 1.5e-4, while the polynomial, which
  theory says does not depend on the Youla numerator at all, moved by less than 1e-6);
- the gain margin (relative [-]) and the phase margin [deg];
- for a design with Youla templates (RGPC, paper Fig. 9): the y/d step response (Φ_env1), absolute
  [-], and the u/b noise response (Φ_env2), relative to the noise bound [-]; both designs must stay
  inside both templates, the noise bound included.

The SOCP solver meets its constraints to about 1e-8 relative; a numpy dispatch change was measured
to move the RGPC coefficients by 1.4e-8 relative. The tolerances leave two orders of magnitude
above that and stay far below what the closed loop can feel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .analysis import characteristic_polynomial, closed_loop_poles, margins
from .rst import RstController

__all__ = ["TOLERANCES", "Drift", "design_drift", "drift_lines"]

#: Largest accepted deviation per quantity (units in the module docstring).
TOLERANCES = {"coefficients": 1e-6, "poles": 1e-6, "pole_radius": 1e-3, "gain_margin": 1e-6, "phase_margin_deg": 1e-4,
              "yd_step": 1e-6,
              "ub_noise": 1e-6, "templates": 0.0}


@dataclass(frozen=True)
class Drift:
    """One compared quantity.

    Attributes
    ----------
    quantity : str
        A key of :data:`TOLERANCES`.
    name : str
        What exactly was compared (``"R"``, ``"poles"``, ``"y/d inside"``...).
    deviation : float
        The largest deviation found [1] (relative) or [deg] (phase margin), as the module docstring
        says per quantity; inf: not comparable (e.g. other counts).
    detail : str
        Where it is largest, with both values.
    """

    quantity: str
    name: str
    deviation: float
    detail: str

    @property
    def tolerance(self) -> float:
        """The accepted deviation of :attr:`quantity`."""
        return TOLERANCES[self.quantity]

    @property
    def ok(self) -> bool:
        """True if the deviation is within the tolerance."""
        return self.deviation <= self.tolerance


def _coefficients(name, a, b) -> Drift:
    if len(a) != len(b):
        return Drift("coefficients", name, math.inf, f"{len(a)} coefficients committed, {len(b)} re-solved")
    scale = max(abs(c) for c in a) or 1.0
    rel = [abs(x - y) / scale for x, y in zip(a, b)]
    i = int(np.argmax(rel))
    return Drift("coefficients", name, rel[i], f"{name}[{i}]: {a[i]!r} -> {b[i]!r}")


def _poles(a: RstController, b: RstController, delay: int) -> list[Drift]:
    ca, cb = characteristic_polynomial(a, delay), characteristic_polynomial(b, delay)
    if len(ca) != len(cb):
        return [Drift("poles", "closed-loop poles", math.inf, f"{len(ca) - 1} poles committed, {len(cb) - 1} re-solved")]
    rel = np.abs(ca - cb) / np.max(np.abs(ca))
    i = int(np.argmax(rel))
    ra, rb = (float(np.max(np.abs(closed_loop_poles(x, delay)))) for x in (a, b))
    return [Drift("poles", "closed-loop poles", float(rel[i]),
                  f"characteristic polynomial, z^-{i}: {float(ca[i])!r} -> {float(cb[i])!r}"),
            Drift("pole_radius", "largest pole |z|", abs(ra - rb), f"{ra:.9f} -> {rb:.9f}"),
            Drift("templates", "stable (re-solved)", 0.0 if rb < 1.0 else math.inf, f"largest |z| = {rb:.9f}")]


def _margins(a: RstController, b: RstController, delay: int) -> list[Drift]:
    ma, mb = margins(a, delay), margins(b, delay)
    gm = (abs(ma["gain_margin"] - mb["gain_margin"]) / abs(ma["gain_margin"])
          if math.isfinite(ma["gain_margin"]) else (0.0 if ma["gain_margin"] == mb["gain_margin"] else math.inf))
    pm = abs(ma["phase_margin_deg"] - mb["phase_margin_deg"])
    return [Drift("gain_margin", "gain margin", gm, f"{ma['gain_margin']!r} -> {mb['gain_margin']!r}"),
            Drift("phase_margin_deg", "phase margin", pm,
                  f"{ma['phase_margin_deg']!r} deg -> {mb['phase_margin_deg']!r} deg")]


def _templates(a: RstController, b: RstController, delay: int) -> list[Drift]:
    from .templates import check_templates, templates_of, ub_noise_response, yd_step_response

    tpl = templates_of(a)
    yd = np.abs(yd_step_response(a, tpl.t, delay) - yd_step_response(b, tpl.t, delay))
    ub = np.abs(ub_noise_response(a, tpl.t_noise, tpl.noise, delay)
                - ub_noise_response(b, tpl.t_noise, tpl.noise, delay)) / tpl.noise_bound
    out = [Drift("yd_step", "y/d step response", float(yd.max()), f"largest at t = {tpl.t[int(yd.argmax())]:.4g} s"),
           Drift("ub_noise", "u/b noise response", float(ub.max()),
                 f"largest at t = {tpl.t_noise[int(ub.argmax())]:.4g} s, relative to noise_bound = {tpl.noise_bound} m/s²")]
    for which, rst in (("committed", a), ("re-solved", b)):
        for check in check_templates(rst, tpl, delay):
            out.append(Drift("templates", f"{check.template} inside ({which})", 0.0 if check.inside else math.inf,
                             check.sentence()))
    return out


def design_drift(committed: RstController, resolved: RstController, delay: int) -> list[Drift]:
    """Every compared quantity of ``resolved`` against ``committed``.

    Parameters
    ----------
    committed : RstController
        The committed design (:func:`orthoglide_control.builtin.builtin_design`).
    resolved : RstController
        The same design solved now (:func:`orthoglide_control.designs.design`).
    delay : int
        The loop delay both are designed for [samples].

    Returns
    -------
    list of Drift
        Coefficients, poles, margins and, for an RGPC, its two templates.
    """
    out = [_coefficients(name, getattr(committed, name), getattr(resolved, name)) for name in ("R", "S", "T")]
    if any(math.isinf(d.deviation) for d in out):
        return out
    out += _poles(committed, resolved, delay)
    out += _margins(committed, resolved, delay)
    if "noise_bound" in committed.design:
        out += _templates(committed, resolved, delay)
    return out


def drift_lines(title: str, drifts: list[Drift]) -> list[str]:
    """Readable lines: one per quantity with its deviation, tolerance and where it is largest.

    Parameters
    ----------
    title : str
        First line (e.g. ``"rgpc, loop_delay_steps = 0"``).
    drifts : list of Drift
        Of :func:`design_drift`.
    """
    lines = [title]
    for d in drifts:
        flag = "ok" if d.ok else "MOVED"
        lines.append(f"  {flag:5s} {d.name:28s} {d.deviation:10.3g} (tolerance {d.tolerance:g})  {d.detail}")
    return lines
