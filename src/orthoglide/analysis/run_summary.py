"""The metrics of one run per actuator axis and in total: what ``orthoglide run`` prints, what its
side-car records and what :meth:`orthoglide.Run.metrics` returns.

The totals are computed by the very functions of the paper campaign's REPORT.md, over the same
windows: eq. 22 (:func:`.metrics.rmse_eq22`) and the peak error norm (:func:`.metrics.max_error`)
over the motion of the figure, the force noise (:func:`.force_metrics.force_noise_rms`) against the
same run without sensor noise, the peak force (:func:`.force_metrics.force_peak`), and the peak
error and settling time after the step load (:func:`.load_step.load_step_metrics`) on the run
without sensor noise. The rows ``x``, ``y`` and ``z`` are the same numbers for one actuator:
eq. 22 of one axis is ``(1/m) Σ_k |e_i(k)|`` (the norm of a one-element vector, one actuator).
Plain numpy/pandas, columns as in :mod:`.metrics`.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .force_metrics import force_noise_rms, force_peak
from .load_step import load_step_metrics
from .metrics import AXES, force_columns, max_error, rmse_eq22, tracking_errors, window

__all__ = ["METRIC_UNITS", "ROWS", "MetricsTable", "run_summary", "format_summary", "summary_to_dict"]

#: Column of the summary -> its SI unit.
METRIC_UNITS = {"rmse_m": "m", "max_error_m": "m", "force_noise_rms_N": "N", "force_peak_N": "N",
                "load_peak_error_m": "m", "settling_time_s": "s"}
#: Row labels of the summary: the actuators x, y, z (``_1``, ``_2``, ``_3``) and the total.
ROWS = ("x", "y", "z", "total")

_HEADINGS = {"rmse_m": ("RMSE eq.22", "mm", 1e3), "max_error_m": ("peak error", "mm", 1e3),
             "force_noise_rms_N": ("force noise RMS", "N", 1.0), "force_peak_N": ("peak force", "N", 1.0),
             "load_peak_error_m": ("load peak error", "mm", 1e3), "settling_time_s": ("settling", "s", 1.0)}


class MetricsTable(pd.DataFrame):
    """A :func:`run_summary` table: a :class:`pandas.DataFrame` (SI units, ``attrs["units"]``) that
    prints as :func:`format_summary` (mm, N, s); its copies and slices are plain DataFrames."""

    @property
    def _constructor(self):
        return pd.DataFrame

    def __repr__(self) -> str:
        return format_summary(self)

    __str__ = __repr__


def run_summary(df: pd.DataFrame, clean_df: pd.DataFrame | None = None, *, t_start: float | None = None,
                t_end: float | None = None, load_time: float | None = None) -> pd.DataFrame:
    """The metrics of one run per axis and in total.

    Parameters
    ----------
    df : pandas.DataFrame
        The run (with sensor noise, as in the paper): ``time`` [s], ``trajectory.q_ref_1..3``,
        ``plant.q_1..3`` [m], ``controller.force_1..3`` [N].
    clean_df : pandas.DataFrame or None
        The same run without sensor noise: the force noise is measured against it and the load
        step on it. ``None``: force noise NaN, the load step measured on ``df``.
    t_start, t_end : float or None
        Window of the tracking and force metrics [s] (the motion of the figure in REPORT.md);
        ``None`` leaves that side open.
    load_time : float or None
        Time of the step load [s]; ``None``: no load step, its two columns are NaN.

    Returns
    -------
    MetricsTable
        Index :data:`ROWS`, columns :data:`METRIC_UNITS` (SI units, in ``attrs["units"]``);
        ``settling_time_s`` is ``inf`` if the error has not settled by the end of the record.
    """
    run = window(df, t_start, t_end)
    e = tracking_errors(run)
    forces = np.abs(run[force_columns()].to_numpy(dtype=float))
    table = MetricsTable(index=list(ROWS), columns=list(METRIC_UNITS), dtype=float)
    table.loc["total", "rmse_m"] = rmse_eq22(e)
    table.loc["total", "max_error_m"] = max_error(e)
    table.loc["total", "force_peak_N"] = force_peak(run)
    for axis, row in zip(AXES, ROWS):
        table.loc[row, "rmse_m"] = float(np.abs(e[:, axis - 1]).mean())
        table.loc[row, "max_error_m"] = float(np.abs(e[:, axis - 1]).max())
        table.loc[row, "force_peak_N"] = float(forces[:, axis - 1].max())
    if clean_df is not None:
        clean = window(clean_df, t_start, t_end)
        table.loc["total", "force_noise_rms_N"] = force_noise_rms(run, clean)
        diff = run[force_columns()].to_numpy(dtype=float) - clean[force_columns()].to_numpy(dtype=float)
        for axis, row in zip(AXES, ROWS):
            table.loc[row, "force_noise_rms_N"] = float(np.sqrt(np.mean(diff[:, axis - 1] ** 2)))
    if load_time is not None:
        loaded = df if clean_df is None else clean_df
        for axis, row in zip((*AXES, None), ROWS):
            peak, settling = load_step_metrics(loaded, load_time, axis=axis)
            table.loc[row, "load_peak_error_m"] = peak
            table.loc[row, "settling_time_s"] = settling
    table.attrs["units"] = dict(METRIC_UNITS)
    return table


def _cell(value: float, scale: float) -> str:
    if isinstance(value, float) and math.isnan(value):
        return "-"
    if math.isinf(value):
        return "not settled"
    return f"{value * scale:.4g}"


def format_summary(table: pd.DataFrame) -> str:
    """The summary as a text table (lengths in mm, forces in N, times in s); NaN columns left out.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`run_summary` table.
    """
    columns = [c for c in METRIC_UNITS if c in table.columns and not table[c].isna().all()]
    heads = [f"{_HEADINGS[c][0]} [{_HEADINGS[c][1]}]" for c in columns]
    rows = [[str(r), *[_cell(float(table.loc[r, c]), _HEADINGS[c][2]) for c in columns]] for r in table.index]
    widths = [max(len(x) for x in col) for col in zip(["axis", *heads], *rows)]
    lines = ["  ".join(t.ljust(w) if i == 0 else t.rjust(w) for i, (t, w) in enumerate(zip(line, widths)))
             for line in (["axis", *heads], *rows)]
    return "\n".join(lines)


def summary_to_dict(table: pd.DataFrame) -> dict:
    """The summary as JSON-ready data: ``{"units": {...}, "x": {...}, ..., "total": {...}}``, NaN as
    ``None`` and an unsettled error as the string ``"inf"``.

    Parameters
    ----------
    table : pandas.DataFrame
        A :func:`run_summary` table.
    """
    def plain(value: float):
        if math.isnan(value):
            return None
        return "inf" if math.isinf(value) else float(value)

    out: dict = {"units": dict(METRIC_UNITS)}
    for row in table.index:
        out[str(row)] = {c: plain(float(table.loc[row, c])) for c in table.columns}
    return out
