"""The outputs of a Monte Carlo campaign from its finished tasks: ``samples.csv``,
``failures.csv``, ``summary.csv``, ``claims.csv``, ``boxplots.png`` and ``SUMMARY.md``."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .config import MonteCarloConfig
from .plots import plot_distributions
from .statistics import sample_claims, summarize
from .store import merge

__all__ = ["write_tables"]


def _short_error(text) -> str:
    """The first line of an error and, if the FMU logged one, its first error line (the reason)."""
    lines = [line.strip() for line in str(text or "").splitlines() if line.strip()]
    if not lines:
        return ""
    reason = next((line for line in lines[1:] if line.startswith(("[ERROR]", "[FATAL]"))), None)
    return lines[0] + (f" -- {reason}" if reason else "")


def _write_summary_md(out: Path, config: MonteCarloConfig, samples: pd.DataFrame, failures: pd.DataFrame,
                      summary: pd.DataFrame, totals: pd.DataFrame, figure: Path | None) -> Path:
    from orchestration.results import atomic_write_text

    from ...analysis.report import markdown_table

    ranges = ", ".join(f"`{k}` in [{lo:g}, {hi:g}]" for k, (lo, hi) in config.ranges.items())
    finished = samples.groupby("controller").size().to_dict() if len(samples) else {}
    lines = [
        "# Monte Carlo robustness campaign", "",
        f"{config.samples} drawn plant(s) x {len(config.controllers)} controller(s) "
        f"({', '.join(c.upper() for c in config.controllers)}); {config.trajectory} of size "
        f"{config.size * 1e3:g} mm at a peak acceleration of {config.max_acceleration:g} m/s²; seed {config.seed}.",
        "",
        "Each plant differs from the controllers' nominal model by uniformly drawn parameters: " + ranges
        + " (relative errors [1], leg-length errors [m]). Sample i's draw comes from "
        "`default_rng(SeedSequence(seed, spawn_key=(i,)))` and does not depend on the number of samples; "
        "it also draws the seed of the sample's sensor noise.", "",
        f"Per plant and controller: the tracking run with position-sensor noise (variance "
        f"{config.noise_variance:g} m²) and without (force noise = RMS difference of the forces), and a "
        f"noise-free hold run with a {config.load_mass:g} kg step load at {config.load_time:g} s "
        "(settling to within max(5 % of the peak, 2 µm) of the joint-error norm; inf: not settled "
        f"by {config.load_stop_time:g} s). RMSE is eq. 22 as printed (a mean of norms divided by 3).", "",
        "Finished: " + (", ".join(f"{c.upper()} {finished.get(c, 0)}/{config.samples}" for c in config.controllers))
        + f"; failed tasks: {len(failures)}.", "",
        "## How often the paper's claims hold", "",
        "| claim | holds in | of samples | fraction |", "|---|---|---|---|",
    ]
    for _, t in totals.iterrows():
        fraction = f"{t['fraction'] * 100:.0f} %" if t["checked"] else "not measured"
        lines.append(f"| {t['text']} | {t['holds']} | {t['checked']} | {fraction} |")
    lines += ["", "(The growth of the RMSE with the acceleration is a claim over accelerations: see the paper "
              "campaign.)", "", "## Distributions (median, 5th and 95th percentiles)", "",
              markdown_table(summary, {"median": ".4g", "p05": ".4g", "p95": ".4g"}), ""]
    if figure is not None:
        lines += [f"![Distributions per controller]({figure.name})", ""]
    if len(failures):
        lines += ["## Failed tasks", "", "Each with the sample's parameters in `failures.csv`.", ""]
        lines += [f"- sample {int(f['sample'])}, {f['controller']} ({f['stage']}): {_short_error(f['error'])}"
                  for _, f in failures.iterrows()]
        lines += [""]
    lines += ["Files: `samples.csv` (one row per sample x controller), `summary.csv`, `claims.csv` (each claim "
              "per sample), `failures.csv`, `boxplots.png`, `campaign.json` (settings), `samples/` (one file per "
              "finished task; `--resume` skips them).", ""]
    path = out / "SUMMARY.md"
    atomic_write_text(path, "\n".join(lines))
    return path


def write_tables(config: MonteCarloConfig, out: Path, samples_dir: Path):
    from orchestration.results import atomic_write_text

    samples, failures = merge(config, samples_dir)
    summary = summarize(samples, config.controllers)
    claims, totals = sample_claims(samples)
    for name, df in (("samples.csv", samples), ("failures.csv", failures), ("summary.csv", summary),
                     ("claims.csv", claims)):
        atomic_write_text(out / name, df.to_csv(index=False, float_format="%.10g"))
    figure = plot_distributions(samples, config.controllers, out / "boxplots.png")
    _write_summary_md(out, config, samples, failures, summary, totals, figure)
    return samples, failures, summary, claims
