"""The statistics of a Monte Carlo campaign: per controller and metric the median and the 5th and
95th percentiles, and how often each of the paper's claims holds over the samples, with a 95 %
confidence interval on that frequency.

The interval is Wilson's score interval (``scipy.stats.binomtest(k, n).proportion_ci(0.95,
method="wilson")``, no continuity correction): unlike the normal approximation it stays inside
[0, 1] and has a non-zero width when a claim holds in every sample (k = n), and it is less
conservative than Clopper–Pearson's exact interval at the sample sizes of a campaign."""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
import pandas as pd

from .config import METRICS

__all__ = ["CONFIDENCE", "CI_METHOD", "summarize", "sample_claims", "wilson_interval"]

CONFIDENCE = 0.95
CI_METHOD = "wilson"


def wilson_interval(holds: int, checked: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a frequency ``holds / checked`` [1]; (nan, nan) when nothing was checked.

    Examples
    --------
    >>> low, high = wilson_interval(20, 20)
    >>> round(low, 4), high
    (0.8389, 1.0)
    """
    if checked <= 0:
        return math.nan, math.nan
    from scipy.stats import binomtest

    ci = binomtest(int(holds), int(checked)).proportion_ci(confidence_level=confidence, method=CI_METHOD)
    return float(ci.low), float(ci.high)


def _quantile(values: np.ndarray, q: float) -> float:
    """Linear-interpolated quantile that keeps ``inf`` (a run that never settled) meaningful."""
    x = np.sort(values[~np.isnan(values)])
    if x.size == 0:
        return math.nan
    pos = q * (x.size - 1)
    lo, hi = int(math.floor(pos)), int(math.ceil(pos))
    if x[lo] == x[hi] or pos == lo:
        return float(x[lo])
    return float(x[lo] + (x[hi] - x[lo]) * (pos - lo))


def summarize(samples: pd.DataFrame, controllers: Sequence[str]) -> pd.DataFrame:
    """Per controller and metric: number of samples, median, 5th and 95th percentiles.

    ``inf`` (a load step not settled within the run) is kept as a value: a percentile that falls
    among such samples is ``inf``.
    """
    rows = []
    for c in controllers:
        group = samples[samples["controller"] == c]
        for metric in METRICS:
            values = group[metric].to_numpy(dtype=float)
            rows.append({"controller": c, "metric": metric, "n": int(np.count_nonzero(~np.isnan(values))),
                         "median": _quantile(values, 0.5), "p05": _quantile(values, 0.05),
                         "p95": _quantile(values, 0.95)})
    return pd.DataFrame(rows, columns=["controller", "metric", "n", "median", "p05", "p95"])


def _first_unless_less(a, b):
    """Python's ``min(a, b)`` element by element: ``b`` where ``b < a``, else ``a`` (so a NaN is kept
    or passed over exactly as ``min`` does; np.minimum would always return it)."""
    return np.where(b < a, b, a)


def _claim_checks():
    from ...analysis.report import ACCURACY_FACTOR, NOISE_FACTOR

    return (
        ("gpc_better_than_ctc", "GPC tracks better than CTC (lower RMSE)", ("ctc", "gpc"),
         lambda m: m["gpc"]["rmse_m"] < m["ctc"]["rmse_m"]),
        ("rgpc_better_than_ctc", "RGPC tracks better than CTC (lower RMSE)", ("ctc", "rgpc"),
         lambda m: m["rgpc"]["rmse_m"] < m["ctc"]["rmse_m"]),
        ("rgpc_less_noise", f"RGPC has far less noise on the forces ({NOISE_FACTOR:g}x below CTC and GPC)",
         ("ctc", "gpc", "rgpc"),
         lambda m: m["rgpc"]["force_noise_rms_N"] * NOISE_FACTOR < _first_unless_less(m["ctc"]["force_noise_rms_N"],
                                                                                     m["gpc"]["force_noise_rms_N"])),
        ("rgpc_keeps_accuracy", f"RGPC keeps the tracking accuracy of GPC (RMSE within {ACCURACY_FACTOR:g}x)",
         ("gpc", "rgpc"), lambda m: m["rgpc"]["rmse_m"] <= ACCURACY_FACTOR * m["gpc"]["rmse_m"]),
        ("rgpc_slower_load", "RGPC rejects the 1 kg load step more slowly than GPC (longer settling)",
         ("gpc", "rgpc"), lambda m: m["rgpc"]["load_settling_time_s"] > m["gpc"]["load_settling_time_s"]),
    )


def _sample_index(samples: pd.DataFrame) -> pd.Index:
    return pd.Index(np.sort(samples["sample"].unique()).astype(int) if len(samples) else np.array([], dtype=int))


def _claim_column(samples: pd.DataFrame, needs: Sequence[str], check) -> list:
    """One claim over every sample, evaluated on whole columns (one row per sample and controller
    named in ``needs``): True or False where each of them finished on the sample, else None."""
    index = _sample_index(samples)
    by_controller = {c: samples[samples["controller"] == c].drop_duplicates("sample", keep="last")
                     .set_index("sample").reindex(index) for c in needs}
    checked = np.ones(len(index), dtype=bool)
    for c in needs:
        checked &= index.isin(samples.loc[samples["controller"] == c, "sample"])
    # as per sample before: a claim on no sample is not evaluated (its metrics may not be there)
    holds = np.asarray(check(by_controller), dtype=bool) if checked.any() else np.zeros(len(index), dtype=bool)
    return [bool(h) if ok else None for h, ok in zip(holds, checked)]


def sample_claims(samples: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The paper's claims (docs/design.md §10) per sample, and how often each holds.

    A claim is checked on a sample when every controller it names finished on that sample. The
    growth of the RMSE with the acceleration is not checked (one acceleration per campaign).
    Returns (per-sample table: ``sample`` and one boolean-or-empty column per claim; totals: claim,
    text, samples checked, samples where it holds, fraction, and the bounds ``ci95_low``,
    ``ci95_high`` of its 95 % Wilson interval).
    """
    checks = _claim_checks()
    table = pd.DataFrame({key: _claim_column(samples, needs, check) for key, _, needs, check in checks},
                         index=_sample_index(samples)).rename_axis("sample").reset_index()
    totals = []
    for key, text, _, _ in checks:
        column = table[key].dropna() if len(table) else pd.Series(dtype=object)
        holds = int(sum(bool(v) for v in column))
        low, high = wilson_interval(holds, len(column))
        totals.append({"claim": key, "text": text, "checked": int(len(column)), "holds": holds,
                       "fraction": holds / len(column) if len(column) else math.nan,
                       "ci95_low": low, "ci95_high": high})
    return table, pd.DataFrame(totals, columns=["claim", "text", "checked", "holds", "fraction", "ci95_low",
                                                "ci95_high"])
