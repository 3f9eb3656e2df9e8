"""The loops on the linear model: Fig. 9 (the Youla templates), the §5.2 Bode comparison and the
noise sensitivity, for the delay-0 designs of CTC, GPC and RGPC.

The math is in :mod:`orthoglide_control.frequency` and :mod:`orthoglide_control.templates`
(python-control); this module tabulates it, draws it (matplotlib, Agg canvas, same style as
:mod:`.plots`) and writes it into the campaign folder.

Figures: pulsations in rad/s up to the Nyquist pulsation π/Te, magnitudes in dB or in the
transfer's unit, phases in degrees, times in s, the y/d step response in m/m, the control in m/s²
and the measurement noise in µm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd

from orchestration.results import atomic_write_text

from .plots import _figure, _save

__all__ = ["LOOP_CONTROLLERS", "BANDWIDTH_TOLERANCE", "DAMPING_TOLERANCE", "LoopResults", "loop_designs",
           "loop_table", "template_checks", "plot_templates", "plot_reference_bode", "plot_noise_sensitivity",
           "write_loop_analysis", "same_loop_verdict"]

LOOP_CONTROLLERS = ("ctc", "gpc", "rgpc")
#: "The same bandwidth" (§5.2): within this share of CTC's −3 dB bandwidth [-]. On a Bode diagram's
#: log-frequency axis 20 % is 0.08 decade, about the smallest shift read by eye as a difference.
BANDWIDTH_TOLERANCE = 0.2
#: "The same damping ratio": within this absolute difference [-]. Δζ = 0.1 moves the step overshoot of a
#: second-order loop by a few per cent (ζ = 0.7: 4.6 %, 0.6: 9.5 %), visible on a step response.
DAMPING_TOLERANCE = 0.1

_MM = {"ctc": "C0", "gpc": "C1", "rgpc": "C2"}


def loop_designs(loop_delay_steps: int = 0) -> dict:
    """The built-in designs (controller -> RstController) for ``loop_delay_steps``."""
    from orthoglide_control.builtin import builtin_design

    return {c: builtin_design(c, loop_delay_steps) for c in LOOP_CONTROLLERS}


def loop_table(designs: Mapping) -> pd.DataFrame:
    """Per controller: −3 dB bandwidth [rad/s], resonance peak [dB] and its pulsation [rad/s], damping
    ratio [-] and natural pulsation [rad/s] of the dominant closed-loop pole, of r→y; then the feedback
    loop alone: the complementary sensitivity's −3 dB bandwidth [rad/s] and the open loop's gain margin
    [dB] and phase margin [deg] (the "open controlled loop" features of §5.2)."""
    from orthoglide_control.analysis import margins
    from orthoglide_control.frequency import loop_figures

    rows = []
    for name, rst in designs.items():
        f, m = loop_figures(rst), margins(rst)
        rows.append({"controller": name, "bandwidth_rad_s": f.bandwidth_rad_s,
                     "resonance_peak_dB": f.resonance_peak_db, "resonance_rad_s": f.resonance_rad_s,
                     "damping_ratio": f.damping_ratio, "natural_pulsation_rad_s": f.natural_pulsation_rad_s,
                     "feedback_bandwidth_rad_s": f.complementary_bandwidth_rad_s,
                     "gain_margin_dB": m["gain_margin_db"], "phase_margin_deg": m["phase_margin_deg"]})
    return pd.DataFrame(rows)


def template_checks(designs: Mapping) -> list:
    """GPC's and RGPC's y/d and u/b responses checked on RGPC's templates (TemplateCheck list)."""
    from orthoglide_control.templates import check_templates, templates_of

    templates = templates_of(designs["rgpc"])
    return [check for c in ("gpc", "rgpc") for check in check_templates(designs[c], templates)]


def _bounds(ax, t, upper, lower, label):
    ax.plot(t, upper, "k--", lw=1.0, drawstyle="steps-post", label=label)
    ax.plot(t, lower, "k--", lw=1.0, drawstyle="steps-post")


def plot_templates(designs: Mapping, out: str | Path) -> Path:
    """Fig. 9: (a) the y/d step envelope with GPC's and RGPC's responses, (b)-(c) the u/b bound with
    their responses to the design's noise realisation (and the noise itself, in µm)."""
    from orthoglide_control.templates import templates_of, ub_noise_response, yd_step_response

    tpl = templates_of(designs["rgpc"])
    fig, (ax_yd, ax_r, ax_g) = _figure(3, 1, width=7.5, height=9.0)
    _bounds(ax_yd, tpl.t, tpl.yd_upper, tpl.yd_lower, "Φ_env1 envelope")
    for c in ("gpc", "rgpc"):
        ax_yd.plot(tpl.t, yd_step_response(designs[c], tpl.t), color=_MM[c], lw=1.2, label=c)
    ax_yd.set_xlabel("time [s]")
    ax_yd.set_ylabel("y/d step response [m/m]")
    ax_yd.set_title("(a) output disturbance → output: step response and template", loc="left")
    for ax, c in ((ax_r, "rgpc"), (ax_g, "gpc")):
        u = ub_noise_response(designs[c], tpl.t_noise, tpl.noise)
        bound = np.full_like(tpl.t_noise, tpl.noise_bound)
        _bounds(ax, tpl.t_noise, bound, -bound, f"Φ_env2 bound ±{tpl.noise_bound:g} m/s²")
        ax.plot(tpl.t_noise, u, color=_MM[c], lw=0.9, label=f"{c}: u")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("control u [m/s²]")
        ax.set_title(f"({'b' if c == 'rgpc' else 'c'}) measurement noise → control, {c.upper()}", loc="left")
        noise_ax = ax.twinx()
        noise_ax.plot(tpl.t_noise, tpl.noise * 1e6, color="0.6", lw=0.5, alpha=0.6)
        noise_ax.set_ylabel("noise b [µm] (grey)")
        ax.set_zorder(noise_ax.get_zorder() + 1)
        ax.patch.set_visible(False)
    for ax in (ax_yd, ax_r, ax_g):
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    fig.suptitle("Fig. 9: time-domain templates of the Youla program (delay-0 designs)")
    return _save(fig, out)


def _pulsations(Te: float) -> np.ndarray:
    from orthoglide_control.frequency import frequency_grid

    return frequency_grid(Te, n=1500, lowest=1.0)


def plot_reference_bode(designs: Mapping, out: str | Path, table: pd.DataFrame | None = None) -> Path:
    """§5.2: closed-loop r→y Bode diagram (magnitude [dB], phase [deg]) of every design, with the
    anticipation of T included, and each −3 dB bandwidth marked."""
    from orthoglide_control.frequency import reference_transfer

    table = loop_table(designs) if table is None else table
    bw = dict(zip(table["controller"], table["bandwidth_rad_s"]))
    fig, (ax_m, ax_p) = _figure(2, 1, width=7.5, height=6.5, sharex=True)
    for c, rst in designs.items():
        resp = reference_transfer(rst).frequency_response(_pulsations(rst.Te))
        omega = np.asarray(resp.omega).ravel()
        style = "--" if c == "rgpc" else "-"  # RGPC keeps GPC's r→y (Youla): dashed over it
        ax_m.semilogx(omega, 20 * np.log10(np.asarray(resp.magnitude).ravel()), style, color=_MM.get(c), lw=1.2,
                      label=f"{c} (−3 dB at {bw[c]:.0f} rad/s)")
        ax_p.semilogx(omega, np.degrees(np.unwrap(np.asarray(resp.phase).ravel())), style, color=_MM.get(c), lw=1.2,
                      label=c)
        ax_m.axvline(bw[c], color=_MM.get(c), ls=":", lw=1.0)
    ax_m.axhline(-3.0, color="k", ls="--", lw=0.8, label="−3 dB")
    ax_m.set_ylim(-80.0, 10.0)  # B(z⁻¹) has a zero at z = -1: |y/r| falls to -inf dB at Nyquist
    ax_m.set_ylabel("|y/r| [dB]")
    ax_p.set_ylim(-300.0, 300.0)
    ax_p.set_ylabel("phase of y/r [deg]")
    previews = sorted({rst.T_lead for rst in designs.values() if rst.T_lead})
    if previews:
        ax_p.set_title(f"phase with the reference preview (T_lead = {', '.join(map(str, previews))} samples: "
                       "a lead of ω·T_lead·Te, off the axis at high ω)", loc="left", fontsize="small")
    ax_p.set_xlabel("pulsation ω [rad/s] (up to Nyquist π/Te)")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="lower left", fontsize="small")
    fig.suptitle("§5.2: closed-loop reference → position, linear double-integrator model")
    return _save(fig, out)


def plot_noise_sensitivity(designs: Mapping, out: str | Path) -> Path:
    """|u/b(e^{jωTe})| from measurement noise to control [(m/s²)/m] up to Nyquist, with the weighting W of
    eq. 21 and the weighted complementary sensitivity |P W| that the robustification minimises (eq. 11)."""
    from orthoglide_control.frequency import noise_to_control, weighted_complementary, weighting

    fig, (ax_u, ax_w) = _figure(2, 1, width=7.5, height=6.5, sharex=True)
    Te = next(iter(designs.values())).Te
    omega = _pulsations(Te)
    for c, rst in designs.items():
        mag = np.asarray(noise_to_control(rst).frequency_response(omega).magnitude).ravel()
        ax_u.loglog(omega, mag, color=_MM.get(c), lw=1.2, label=f"{c} (at Nyquist {mag[-1]:.3g} (m/s²)/m)")
        pw = np.asarray(weighted_complementary(rst).frequency_response(omega).magnitude).ravel()
        ax_w.loglog(omega, pw, color=_MM.get(c), lw=1.2, label=f"|P W|, {c} (peak {pw.max():.3g})")
    w = np.asarray(weighting(Te).frequency_response(omega).magnitude).ravel()
    ax_w.loglog(omega, w, "k--", lw=1.0, label="|W|, eq. 21: (1 − 0.6 z⁻¹)/0.4")
    ax_u.set_ylabel("|u/b| [(m/s²)/m]")
    ax_u.set_title("measurement noise → outer-loop control", loc="left")
    ax_w.set_ylim(1e-2, 10.0)  # B's zero at z = -1 takes |P W| to 0 at Nyquist
    ax_w.set_ylabel("magnitude [-]")
    ax_w.set_title("weighting W and weighted complementary sensitivity P W (eq. 10-11)", loc="left")
    ax_w.set_xlabel("pulsation ω [rad/s] (up to Nyquist π/Te)")
    for ax in (ax_u, ax_w):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    fig.suptitle("Noise sensitivity of the delay-0 designs")
    return _save(fig, out)


@dataclass(frozen=True)
class LoopResults:
    """What :func:`write_loop_analysis` produced."""

    table: pd.DataFrame
    checks: list
    figures: dict


def write_loop_analysis(out: str | Path, designs: Mapping | None = None) -> LoopResults:
    """Tables (``loops.csv``, ``templates.csv``) and figures (Fig. 9, Bode, noise) into ``out``."""
    out = Path(out)
    designs = loop_designs(0) if designs is None else designs
    table = loop_table(designs)
    checks = template_checks(designs)
    atomic_write_text(out / "loops.csv", table.to_csv(index=False, float_format="%.9g"))
    checks_df = pd.DataFrame([{"controller": c.controller, "template": c.template, "inside": c.inside,
                               "largest_excess": c.largest_excess, "excess_time_s": c.excess_time,
                               "peak": c.peak} for c in checks])
    atomic_write_text(out / "templates.csv", checks_df.to_csv(index=False, float_format="%.9g"))
    figures = {"templates": plot_templates(designs, out / "fig9_templates.png"),
               "bode": plot_reference_bode(designs, out / "bode_reference.png", table),
               "noise_sensitivity": plot_noise_sensitivity(designs, out / "noise_sensitivity.png")}
    return LoopResults(table, checks, figures)


def same_loop_verdict(table: pd.DataFrame) -> tuple[bool | None, str]:
    """Whether GPC has CTC's bandwidth (within BANDWIDTH_TOLERANCE) and damping (within DAMPING_TOLERANCE)."""
    t = table.set_index("controller")
    if not {"ctc", "gpc"} <= set(t.index):
        return None, "not measured"
    bw_c, bw_g = t.loc["ctc", "bandwidth_rad_s"], t.loc["gpc", "bandwidth_rad_s"]
    z_c, z_g = t.loc["ctc", "damping_ratio"], t.loc["gpc", "damping_ratio"]
    bw_ok = math.isfinite(bw_c) and abs(bw_g - bw_c) <= BANDWIDTH_TOLERANCE * bw_c
    z_ok = abs(z_g - z_c) <= DAMPING_TOLERANCE
    evidence = (f"−3 dB bandwidth of r→y: CTC {bw_c:.4g} rad/s, GPC {bw_g:.4g} rad/s (ratio {bw_g / bw_c:.3g}; "
                f"tolerance ±{BANDWIDTH_TOLERANCE:.0%}); dominant-pole damping: CTC {z_c:.3g}, GPC {z_g:.3g} "
                f"(tolerance ±{DAMPING_TOLERANCE:g}); resonance peak CTC {t.loc['ctc', 'resonance_peak_dB']:.3g} dB, "
                f"GPC {t.loc['gpc', 'resonance_peak_dB']:.3g} dB")
    if "feedback_bandwidth_rad_s" in t.columns:
        evidence += (f"; the feedback loops differ too: complementary-sensitivity bandwidth CTC "
                     f"{t.loc['ctc', 'feedback_bandwidth_rad_s']:.4g} rad/s, GPC {t.loc['gpc', 'feedback_bandwidth_rad_s']:.4g} "
                     f"rad/s, phase margin CTC {t.loc['ctc', 'phase_margin_deg']:.3g}°, GPC {t.loc['gpc', 'phase_margin_deg']:.3g}°")
    return bool(bw_ok and z_ok), evidence
