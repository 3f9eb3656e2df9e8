"""The two time-domain templates of the Youla program (paper Fig. 9, eq. 13-14) and the responses
of a loop on them.

- Φ_env1, Fig. 9(a): the step response of y/d (output disturbance → output, the sensitivity
  ``ΔA S / P_c``) stays between the piecewise-constant envelopes ``yd_lower ≤ s(t) ≤ yd_upper`` [-];
- Φ_env2, Fig. 9(b): the response of u/b (measurement noise → control, ``-A R / P_c``) to the fixed,
  seeded white-noise realisation b(t) of the design stays within ``|u(t)| ≤ noise_bound`` [m/s²].

The templates are read from an RGPC design (:func:`orthoglide_control.youla.youla_robustify` records
every setting in ``design``); the responses of any RST loop (GPC, RGPC, …) are computed with
python-control (``step_response``, ``forced_response``) on the sampled double integrator and
checked against them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import control
import numpy as np

from .analysis import closed_loop
from .rst import RstController
from .youla import envelope, noise_realisation

__all__ = ["Templates", "TemplateCheck", "templates_of", "yd_step_response", "ub_noise_response",
           "check_templates", "INSIDE_TOLERANCE"]

#: A response counts as inside while it exceeds its bound by at most this share of the bound [-]:
#: the SOCP solver meets the constraints to about 1e-8 relative, so a design on its bound is inside.
INSIDE_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Templates:
    """Sampled templates of one Youla design.

    Attributes
    ----------
    t : ndarray
        Sample times ``k Te`` of the y/d step response [s].
    yd_upper, yd_lower : ndarray
        Envelope of the y/d step response at ``t`` [-].
    t_noise : ndarray
        Sample times of the noise realisation [s].
    noise : ndarray
        The fixed measurement-noise realisation b(t) [m].
    noise_bound : float
        Bound on |u(t)| for the u/b response [m/s²].
    Te : float
        Sample period [s].
    """

    t: np.ndarray
    yd_upper: np.ndarray
    yd_lower: np.ndarray
    t_noise: np.ndarray
    noise: np.ndarray
    noise_bound: float
    Te: float


def templates_of(design: RstController | Mapping) -> Templates:
    """The templates recorded in an RGPC design (an RstController or its ``design`` dict).

    Parameters
    ----------
    design : RstController or mapping
        An RGPC design, or its ``design`` settings.
    """
    d = design.design if isinstance(design, RstController) else design
    Te = float(design.Te if isinstance(design, RstController) else d["Te"])
    missing = [k for k in ("yd_upper", "yd_lower", "noise_bound", "noise_samples", "noise_variance",
                           "noise_seed", "horizon") if k not in d]
    if missing:
        raise ValueError(f"design {d.get('controller', '?')!r} records no Youla template: missing {missing}")
    spec = {k: [(math.inf if te is None else te, v) for te, v in d[k]] for k in ("yd_upper", "yd_lower")}
    t = np.arange(int(round(float(d["horizon"]) / Te))) * Te
    noise = noise_realisation(d["noise_samples"], d["noise_variance"], d["noise_seed"])
    return Templates(t=t, yd_upper=envelope(spec["yd_upper"], t, "yd_upper"),
                     yd_lower=envelope(spec["yd_lower"], t, "yd_lower"),
                     t_noise=np.arange(len(noise)) * Te, noise=noise, noise_bound=float(d["noise_bound"]), Te=Te)


def yd_step_response(rst: RstController, t: np.ndarray, delay: int = 0) -> np.ndarray:
    """Response of y/d [-] to a unit output-disturbance step at t = 0, at the times ``t`` [s].

    Parameters
    ----------
    rst : RstController
        The controller.
    t : numpy.ndarray
        Sample times k Te [s].
    delay : int
        Extra loop delay of the host [samples].
    """
    return np.asarray(control.step_response(closed_loop(rst, "y/d", delay), T=t).outputs, float).ravel()


def ub_noise_response(rst: RstController, t: np.ndarray, noise: np.ndarray, delay: int = 0) -> np.ndarray:
    """Outer-loop control u [m/s²] caused by the measurement noise ``noise`` [m] sampled at ``t`` [s].

    Parameters
    ----------
    rst : RstController
        The controller.
    t : numpy.ndarray
        Sample times k Te [s].
    noise : numpy.ndarray
        Noise realisation b(t) [m].
    delay : int
        Extra loop delay of the host [samples].
    """
    resp = control.forced_response(closed_loop(rst, "u/b", delay), T=t, U=noise)
    return np.asarray(resp.outputs, float).ravel()


@dataclass(frozen=True)
class TemplateCheck:
    """Whether one response stays inside its template.

    Attributes
    ----------
    controller, template : str
        Controller name and ``"y/d"`` or ``"u/b"``.
    inside : bool
        True if the response exceeds its bound nowhere by more than ``INSIDE_TOLERANCE`` of it.
    largest_excess : float
        Largest amount by which the response crosses a bound (0 when inside) [-] for y/d,
        [m/s²] for u/b.
    excess_time : float
        Time of that largest excess [s] (nan when inside).
    peak : float
        max |s(t)| of the y/d response [-], or max |u(t)| of the u/b response [m/s²].
    """

    controller: str
    template: str
    inside: bool
    largest_excess: float
    excess_time: float
    peak: float

    def sentence(self) -> str:
        """One line for the report."""
        what = "y/d step response" if self.template == "y/d" else "u/b noise response"
        if self.inside:
            return f"{self.controller.upper()} {what}: stays inside its template"
        unit = "" if self.template == "y/d" else " m/s²"
        return (f"{self.controller.upper()} {what}: leaves its template, by up to {self.largest_excess:.3g}{unit} "
                f"(at t = {self.excess_time:.4g} s)")


def _check(name, template, t, s, upper, lower) -> TemplateCheck:
    excess = np.maximum(s - upper, lower - s)
    scale = np.maximum(np.abs(upper), np.abs(lower))
    outside = excess > INSIDE_TOLERANCE * scale
    k = int(np.argmax(excess))
    largest = float(max(excess[k], 0.0))
    peak = float(np.max(np.abs(s)))
    return TemplateCheck(name, template, not bool(outside.any()), largest,
                         float(t[k]) if outside.any() else math.nan, peak)


def check_templates(rst: RstController, templates: Templates, delay: int = 0) -> list[TemplateCheck]:
    """The y/d and u/b checks of ``rst`` against ``templates`` (same sample period).

    Parameters
    ----------
    rst : RstController
        The controller.
    templates : Templates
        The templates (:func:`templates_of`).
    delay : int
        Extra loop delay of the host [samples].
    """
    if not math.isclose(rst.Te, templates.Te, rel_tol=1e-12):
        raise ValueError(f"{rst.name}: sample period {rst.Te} s differs from the templates' {templates.Te} s")
    yd = yd_step_response(rst, templates.t, delay)
    ub = ub_noise_response(rst, templates.t_noise, templates.noise, delay)
    bound = np.full_like(ub, templates.noise_bound)
    return [_check(rst.name, "y/d", templates.t, yd, templates.yd_upper, templates.yd_lower),
            _check(rst.name, "u/b", templates.t_noise, ub, bound, -bound)]
