"""The outputs of a Monte Carlo campaign from its finished tasks: ``samples.csv``,
``failures.csv``, ``summary.csv``, ``claims.csv`` (claim frequencies with 95 % intervals),
``claims_per_sample.csv``, ``boxplots.png`` and ``SUMMARY.md``."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from .config import MonteCarloConfig
from .draws import PARAMETER_MEANINGS
from .plots import plot_distributions
from .statistics import sample_claims, summarize
from .store import Store, export

__all__ = ["write_tables"]


def _short_error(text) -> str:
    """The first line of an error and, if the FMU logged one, its first error line (the reason)."""
    lines = [line.strip() for line in str(text or "").splitlines() if line.strip()]
    if not lines:
        return ""
    reason = next((line for line in lines[1:] if line.startswith(("[ERROR]", "[FATAL]"))), None)
    return lines[0] + (f" -- {reason}" if reason else "")


_MAX_LISTED_FAILURES = 50  # SUMMARY.md lists at most this many failed tasks; failures.csv has them all


def _ranges_table(config: MonteCarloConfig) -> list[str]:
    """The sampled uncertainty: one row per drawn parameter, its meaning, unit and uniform range."""
    lines = ["| parameter | meaning | unit | low | high |", "|---|---|---|---|---|"]
    for name, (low, high) in config.ranges.items():
        meaning, unit = PARAMETER_MEANINGS.get(name, ("", ""))
        lines.append(f"| `{name}` | {meaning} | {unit} | {low:g} | {high:g} |")
    return lines


def _claims_table(totals: pd.DataFrame) -> list[str]:
    lines = ["| claim | holds in | of samples | frequency | 95 % interval (Wilson) |", "|---|---|---|---|---|"]
    for _, t in totals.iterrows():
        if t["checked"]:
            lines.append(f"| {t['text']} | {t['holds']} | {t['checked']} | {t['fraction'] * 100:.1f} % | "
                         f"{t['ci95_low'] * 100:.1f} – {t['ci95_high'] * 100:.1f} % |")
        else:
            lines.append(f"| {t['text']} | 0 | 0 | not measured | |")
    return lines


def _write_summary_md(out: Path, config: MonteCarloConfig, samples: pd.DataFrame, failures: pd.DataFrame,
                      summary: pd.DataFrame, totals: pd.DataFrame, figure: Path | None) -> Path:
    from orchestration.results import atomic_write_text

    from ...analysis.report import markdown_table

    finished = samples.groupby("controller").size().to_dict() if len(samples) else {}
    lines = [
        "# Monte Carlo robustness campaign", "",
        f"{config.samples} drawn plant(s) x {len(config.controllers)} controller(s) "
        f"({', '.join(c.upper() for c in config.controllers)}); {config.trajectory} of size "
        f"{config.size * 1e3:g} mm at a peak acceleration of {config.max_acceleration:g} m/s²; seed {config.seed}.",
        "",
        "## Sampled uncertainty", "",
        "Each plant differs from the controllers' nominal model by parameters drawn independently and "
        "uniformly in these ranges (true value = nominal × (1 + relative error); true leg length = L + error):",
        "", *_ranges_table(config), "",
        "Sample i's draw comes from `default_rng(SeedSequence(seed, spawn_key=(i,)))` and does not depend on "
        "the number of samples; it also draws the seed of the sample's sensor noise.", "",
        f"Per plant and controller: the tracking run with position-sensor noise (variance "
        f"{config.noise_variance:g} m²) and without (force noise = RMS difference of the forces), and a "
        f"noise-free hold run with a {config.load_mass:g} kg step load at {config.load_time:g} s "
        "(settling to within max(5 % of the peak, 2 µm) of the joint-error norm; inf: not settled "
        f"by {config.load_stop_time:g} s). RMSE is eq. 22 as printed (a mean of norms divided by 3).", "",
        "Finished: " + (", ".join(f"{c.upper()} {finished.get(c, 0)}/{config.samples}" for c in config.controllers))
        + f"; failed tasks: {len(failures)}.", "",
        "## How often the paper's claims hold", "",
        "Frequency over the samples on which every controller a claim names finished, with its 95 % "
        "confidence interval (Wilson score interval, `scipy.stats.binomtest(...).proportion_ci(method=\"wilson\")`).",
        "", *_claims_table(totals), "",
        "(The growth of the RMSE with the acceleration is a claim over accelerations: see the paper campaign.)",
        "", "## Distributions (median, 5th and 95th percentiles)", "",
        markdown_table(summary, {"median": ".4g", "p05": ".4g", "p95": ".4g"}), "",
    ]
    if figure is not None:
        lines += [f"![Distributions per controller]({figure.name})", ""]
    if len(failures):
        lines += ["## Failed tasks", "", "Each with the sample's parameters in `failures.csv`.", ""]
        lines += [f"- sample {int(f['sample'])}, {f['controller']} ({f['stage']}): {_short_error(f['error'])}"
                  for _, f in failures.head(_MAX_LISTED_FAILURES).iterrows()]
        if len(failures) > _MAX_LISTED_FAILURES:
            lines += [f"- ... and {len(failures) - _MAX_LISTED_FAILURES} more in `failures.csv`"]
        lines += [""]
    lines += ["Files: `samples.csv` (one row per sample x controller), `summary.csv`, `claims.csv` (each claim's "
              "frequency and 95 % interval), `claims_per_sample.csv` (each claim per sample), `failures.csv`, "
              "`boxplots.png`, `campaign.sqlite` (the settings and every finished or failed task, one SQLite "
              "database; `--resume` skips the finished tasks).", ""]
    path = out / "SUMMARY.md"
    atomic_write_text(path, "\n".join(lines))
    return path


def write_tables(config: MonteCarloConfig, out: Path, store: Store):
    """Export the store's rows into the tables, then the statistics, the figure and SUMMARY.md.

    Returns (samples, failures, summary, claim totals, per-sample claims) as written."""
    from orchestration.results import atomic_write_text

    samples_csv, failures_csv, _, _ = export(config, store, out)
    samples = pd.read_csv(samples_csv)  # the metrics only (one row per task), not the runs
    failures = pd.read_csv(failures_csv)
    summary = summarize(samples, config.controllers)
    per_sample, totals = sample_claims(samples)
    for name, df in (("summary.csv", summary), ("claims.csv", totals), ("claims_per_sample.csv", per_sample)):
        atomic_write_text(out / name, df.to_csv(index=False, float_format="%.10g"))
    figure = plot_distributions(samples, config.controllers, out / "boxplots.png")
    _write_summary_md(out, config, samples, failures, summary, totals, figure)
    return samples, failures, summary, totals, per_sample
