"""REPORT.md of the paper campaign: each claim of the paper (docs/design.md §10) beside what was
measured, the tables and the figures. A claim that does not hold is said so plainly."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import pandas as pd

from orchestration.results import atomic_write_text

from ..simulation.scenarios import PAPER_UNCERTAINTY

__all__ = ["Claim", "evaluate_claims", "write_report", "markdown_table"]

NOISE_FACTOR = 3.0  # "far less noise": at least this factor below both other controllers
ACCURACY_FACTOR = 1.5  # "keeps the tracking accuracy": RMSE within this factor of GPC's


@dataclass(frozen=True)
class Claim:
    """A claim of the paper, whether our measurement supports it (None: not measured), and why."""

    text: str
    holds: bool | None
    evidence: str


def _mm(x: float) -> str:
    return f"{x * 1e3:.4g} mm"


def _pivot(metrics: pd.DataFrame, column: str) -> dict[tuple[str, str], pd.Series]:
    """(trajectory, controller) -> series over max_acceleration_mps2."""
    out = {}
    for (traj, ctrl), group in metrics.groupby(["trajectory", "controller"]):
        out[(traj, ctrl)] = group.set_index("max_acceleration_mps2")[column].sort_index()
    return out


def _claim_growth(rmse) -> Claim:
    bad, parts = [], []
    for (traj, ctrl), s in sorted(rmse.items()):
        increasing = bool((s.diff().dropna() > 0).all())
        parts.append(f"{traj}/{ctrl}: {_mm(s.iloc[0])} -> {_mm(s.iloc[-1])}")
        if not increasing:
            bad.append(f"{traj}/{ctrl}")
    evidence = "; ".join(parts) + (f". Not monotonic: {', '.join(bad)}" if bad else "")
    return Claim("RMSE grows with the acceleration for all controllers", not bad, evidence)


def _claim_growth_least(rmse) -> Claim:
    holds, parts = True, []
    for traj in sorted({t for t, _ in rmse}):
        growth = {c: s.iloc[-1] - s.iloc[0] for (t, c), s in rmse.items() if t == traj}
        if not {"ctc", "gpc", "rgpc"} <= set(growth):
            continue
        ok = growth["gpc"] < growth["ctc"] and growth["rgpc"] < growth["ctc"]
        holds &= ok
        parts.append(f"{traj}: increase CTC {_mm(growth['ctc'])}, GPC {_mm(growth['gpc'])}, "
                     f"RGPC {_mm(growth['rgpc'])}")
    return Claim("... and grows least for GPC and RGPC", holds if parts else None, "; ".join(parts))


def _claim_better_than_ctc(metrics) -> Claim:
    worst = {}
    for ctrl in ("gpc", "rgpc"):
        ratios = []
        for (traj, a), group in metrics.groupby(["trajectory", "max_acceleration_mps2"]):
            r = group.set_index("controller")["rmse_m"]
            if ctrl in r and "ctc" in r:
                ratios.append(r[ctrl] / r["ctc"])
        worst[ctrl] = max(ratios) if ratios else math.nan
    holds = all(v < 1 for v in worst.values()) if all(math.isfinite(v) for v in worst.values()) else None
    return Claim("GPC and RGPC track better than CTC (lower RMSE at every acceleration)", holds,
                 f"largest RMSE ratio to CTC over all cases: GPC {worst['gpc']:.3g}, RGPC {worst['rgpc']:.3g}")


def _claim_noise(metrics) -> Claim:
    mean = metrics.groupby("controller")["force_noise_rms_N"].mean()
    if not {"ctc", "gpc", "rgpc"} <= set(mean.index):
        return Claim("RGPC has far less noise on the control signal", None, "not measured")
    holds = bool(mean["rgpc"] * NOISE_FACTOR < min(mean["ctc"], mean["gpc"]))
    return Claim(f"RGPC has far less noise on the control signal than CTC and GPC (at least "
                 f"{NOISE_FACTOR:g}x lower)", holds,
                 f"mean RMS force noise: CTC {mean['ctc']:.3g} N, GPC {mean['gpc']:.3g} N, "
                 f"RGPC {mean['rgpc']:.3g} N (nominal actuator force 400 N)")


def _claim_keeps_accuracy(metrics) -> Claim:
    ratios = []
    for _, group in metrics.groupby(["trajectory", "max_acceleration_mps2"]):
        r = group.set_index("controller")["rmse_m"]
        if "rgpc" in r and "gpc" in r:
            ratios.append(r["rgpc"] / r["gpc"])
    if not ratios:
        return Claim("RGPC keeps the tracking accuracy", None, "not measured")
    holds = max(ratios) <= ACCURACY_FACTOR
    return Claim(f"RGPC keeps the tracking accuracy of GPC (RMSE within {ACCURACY_FACTOR:g}x)", holds,
                 f"RMSE ratio RGPC/GPC from {min(ratios):.3g} to {max(ratios):.3g}")


def _claim_load(disturbance) -> Claim:
    d = disturbance.set_index("controller")
    if not {"gpc", "rgpc"} <= set(d.index):
        return Claim("RGPC rejects the load step more slowly than GPC", None, "not measured")
    g, r = d.loc["gpc", "settling_time_s"], d.loc["rgpc", "settling_time_s"]
    return Claim("RGPC rejects the 1 kg load step more slowly than GPC", bool(r > g),
                 f"settling time GPC {g:.3g} s, RGPC {r:.3g} s; peak error GPC {_mm(d.loc['gpc', 'peak_error_m'])}, "
                 f"RGPC {_mm(d.loc['rgpc', 'peak_error_m'])}")


def _claim_same_loop(loops: pd.DataFrame) -> Claim:
    from .loops import BANDWIDTH_TOLERANCE, DAMPING_TOLERANCE, same_loop_verdict

    holds, evidence = same_loop_verdict(loops)
    return Claim(f"GPC has the bandwidth and damping of CTC (§5.2; r→y on the linear model, bandwidth within "
                 f"±{BANDWIDTH_TOLERANCE:.0%}, damping ratio within ±{DAMPING_TOLERANCE:g})", holds, evidence)


def evaluate_claims(metrics: pd.DataFrame, disturbance: pd.DataFrame,
                    loops: pd.DataFrame | None = None) -> list[Claim]:
    """The paper's claims (docs/design.md §10) checked against the campaign's tables.

    ``loops`` (:func:`orthoglide.analysis.loops.loop_table`) adds the §5.2 claim on bandwidth and damping.
    """
    rmse = _pivot(metrics, "rmse_m") if len(metrics) else {}
    claims = [_claim_growth(rmse), _claim_growth_least(rmse), _claim_better_than_ctc(metrics),
              _claim_noise(metrics), _claim_keeps_accuracy(metrics), _claim_load(disturbance)]
    if loops is not None:
        claims.append(_claim_same_loop(loops))
    return claims


def markdown_table(df: pd.DataFrame, formats: Mapping[str, str] | None = None) -> str:
    """A GitHub-flavoured Markdown table of ``df`` (``formats``: column -> format spec)."""
    formats = formats or {}
    head = "| " + " | ".join(str(c).replace("|", "\\|") for c in df.columns) + " |"
    rule = "|" + "|".join("---" for _ in df.columns) + "|"
    lines = [head, rule]
    for _, row in df.iterrows():
        cells = []
        for col in df.columns:
            value = row[col]
            fmt = formats.get(col)
            text = format(value, fmt) if fmt and isinstance(value, (int, float)) else str(value)
            cells.append(text.replace("|", "\\|"))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _loop_section(loops) -> list[str]:
    """The §5.2 Bode comparison, Fig. 9 and the noise sensitivity (delay-0 designs, linear model)."""
    fig = {k: Path(v).name for k, v in loops.figures.items()}
    lines = ["## The loops on the linear model (§5.2, Fig. 9)", "",
             "One decoupled axis after the computed-torque inner loop: the exactly sampled double integrator "
             "with the delay-0 designs; every response from python-control. Closed-loop reference → position "
             "(the GPC's reference preview of T_lead samples included), −3 dB bandwidth, peak of |y/r| above "
             "its DC gain, and the damping ratio and natural pulsation of the slowest closed-loop pole; then "
             "the feedback loop alone: the −3 dB bandwidth of the complementary sensitivity and the open "
             "loop's margins. The CTC's RST form has T = R (eq. 5): its PID acts on the error, so the "
             "reference sees the PID's zeros (hence CTC's peak above 0 dB and the wide r→y band); GPC's T "
             "filters the reference, so its r→y is much narrower than its feedback loop.", "",
             markdown_table(loops.table, {"bandwidth_rad_s": ".4g", "resonance_peak_dB": ".3g",
                                          "resonance_rad_s": ".4g", "damping_ratio": ".3g",
                                          "natural_pulsation_rad_s": ".4g", "feedback_bandwidth_rad_s": ".4g",
                                          "gain_margin_dB": ".3g", "phase_margin_deg": ".3g"}), ""]
    if "bode" in fig:
        lines += [f"![§5.2: closed-loop r→y Bode diagrams]({fig['bode']})", ""]
    lines += ["Fig. 9: the Youla program's templates (RGPC's design settings) with the GPC and RGPC responses, "
              "checked sample by sample (inside: no bound exceeded by more than 1e-6 of it):", ""]
    lines += [f"- {c.sentence()} (peak {c.peak:.3g}{'' if c.template == 'y/d' else ' m/s²'})" for c in loops.checks]
    lines += [""]
    if "templates" in fig:
        lines += [f"![Fig. 9: time-domain templates]({fig['templates']})", ""]
    if "noise_sensitivity" in fig:
        lines += ["Noise sensitivity |u/b(e^{jωTe})| up to Nyquist, with the weighting W of eq. 21 and the "
                  "weighted complementary sensitivity |P W| that the robustification minimises (eq. 11):", "",
                  f"![noise sensitivity]({fig['noise_sensitivity']})", ""]
    return lines


def _verdict(holds: bool | None) -> str:
    return {True: "holds", False: "**does not hold**", None: "not measured"}[holds]


def write_report(out: Path, metrics: pd.DataFrame, disturbance: pd.DataFrame, tradeoff: pd.DataFrame,
                 figures: Mapping[str, Path], failures: Mapping[str, str], infeasible: Mapping[str, str],
                 quick: bool = False, force_excess: pd.DataFrame | None = None, loops=None,
                 cross_check: str | None = None) -> Path:
    """Write ``out/REPORT.md`` and return its path (``loops``: a :class:`~.loops.LoopResults`;
    ``cross_check``: the Markdown section comparing the two FMU flavours,
    :func:`orthoglide.analysis.cross_check.cross_check_markdown`)."""
    claims = evaluate_claims(metrics, disturbance, None if loops is None else loops.table)
    fig = {k: Path(v).name for k, v in figures.items()}
    lines = ["# Paper reproduction: CTC, GPC and robustified GPC on the Orthoglide", ""]
    if quick:
        lines += ["*Quick campaign (accelerations 1 and 5 m/s² only): a pipeline check, not the full "
                  "reproduction.*", ""]
    lines += [
        "Lara-Molina, Rosário, Dumur & Wenger (2012), §5-6, reproduced with the FMUs of this build "
        "co-simulated by our FMPy master (dependency-ordered exchange, Te = 2.5 ms).", "",
        "Conditions: the plant differs from the controllers' nominal model by "
        + ", ".join(f"`{k}` = {v:g}" for k, v in PAPER_UNCERTAINTY.items())
        + " (relative errors [1], leg-length errors [m]; proposed values, the paper gives none); "
        "the controllers' identified friction estimate is 80 % of the true friction; Coulomb friction "
        "smoothed by tanh(q̇/v_ε) with v_ε = 0.01 m/s; position-sensor noise variance 1e-9 m², seed 0. "
        "RMSE is the paper's eq. 22 as printed, (1/(3m)) Σ_k ||e(k)|| (a mean of norms divided by 3, "
        "not a root-mean-square), over the motion; force noise is the RMS difference of the forces "
        "between the run with sensor noise and the same run without.", "",
        "## The paper's claims", "",
        "| claim | verdict | measured |", "|---|---|---|",
        *[f"| {c.text} | {_verdict(c.holds)} | {c.evidence} |" for c in claims], "",
    ]
    if loops is not None:
        lines += _loop_section(loops)
    lines += ["## Tracking (Fig. 10-13)", "",
              markdown_table(metrics, {"rmse_m": ".4g", "max_error_m": ".4g", "force_noise_rms_N": ".4g",
                                       "force_peak_N": ".4g", "max_acceleration_mps2": "g"}), ""]
    if force_excess is not None and len(force_excess):
        lines += ["Share of the samples (noisy tracking runs, all accelerations) in which some actuator force "
                  "exceeds the nominal 400 N (the paper's \"very high\" noise of Fig. 13):", "",
                  markdown_table(force_excess, {"share_of_samples_above": ".3g", "force_limit_N": "g"}), ""]
    for key, title in (("rmse", "Fig. 12: RMSE against the peak acceleration"),
                       ("paths_triangle", "Fig. 10: workspace paths, triangle, 5 m/s²"),
                       ("paths_circle", "Fig. 10: workspace paths, circle, 5 m/s²"),
                       ("errors_triangle", "Fig. 11: tracking errors, triangle, 5 m/s²"),
                       ("errors_circle", "Fig. 11: tracking errors, circle, 5 m/s²"),
                       ("noise_triangle", "Fig. 13: noise on the forces, triangle, 5 m/s²"),
                       ("noise_circle", "Fig. 13: noise on the forces, circle, 5 m/s²")):
        if key in fig:
            lines += [f"![{title}]({fig[key]})", ""]
    lines += ["## Disturbance rejection (Fig. 14)", "",
              "1 kg step load on the platform at rest at t = 0.1 s, runs without sensor noise; settling "
              "time to within max(5 % of the peak, 2 µm) of the Euclidean joint-error norm.", "",
              markdown_table(disturbance, {"peak_error_m": ".4g", "settling_time_s": ".4g"}), ""]
    if "load" in fig:
        lines += [f"![Fig. 14: joint errors after the load step]({fig['load']})", ""]
    lines += ["## RGPC trade-off (§6)", "",
              "RGPC designs over Youla templates (noise bound |u| on the response to a fixed noise "
              "realisation [m/s²], pole of D, time scale of the y/d step envelope): noise on the forces and "
              "tracking on the 5 m/s² triangle, settling after the load step. Looser noise bounds buy "
              "nothing in tracking; the y/d envelope trades the noise on the forces against the speed of "
              "the load rejection. The default keeps the force noise low without losing the tracking of "
              "GPC.", "",
              markdown_table(tradeoff, {"force_noise_rms_N": ".4g", "settling_time_s": ".4g", "rmse_m": ".4g",
                                        "load_peak_error_m": ".4g"}), ""]
    if infeasible:
        lines += ["Infeasible templates (the Youla program proves it):", ""]
        lines += [f"- `{label}`: {reason}" for label, reason in infeasible.items()] + [""]
    if "tradeoff" in fig:
        lines += [f"![RGPC trade-off]({fig['tradeoff']})", ""]
    if cross_check:
        lines += [cross_check, ""]
    if failures:
        lines += ["## Failed runs", ""] + [f"- `{k}`: {e.splitlines()[0]}" for k, e in sorted(failures.items())] + [""]
    lines += ["Files: `metrics.csv`, `disturbance.csv`, `tradeoff.csv`, `loops.csv`, `templates.csv`, every run in `runs/` (CSV + JSON "
              "side-car), the RGPC trade-off designs in `designs/`.", ""]
    path = out / "REPORT.md"
    atomic_write_text(path, "\n".join(lines))
    return path
