"""The metrics row of one run and the table of rows (paper Fig. 12-13): every number the paper
campaign reports per trajectory and controller, over the motion window of the run."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Sequence

import pandas as pd

from .force_metrics import force_noise_rms, force_peak
from .metrics import max_error, rmse_eq22, tracking_errors, window

__all__ = ["RunMetrics", "metrics_table", "run_metrics"]


@dataclass(frozen=True)
class RunMetrics:
    """One row of the metrics table (Fig. 12-13).

    Attributes
    ----------
    trajectory : str
        Workspace trajectory name (``"triangle"``, ``"circle"``).
    controller : str
        Controller name (``"ctc"``, ``"gpc"``, ``"rgpc"``).
    max_acceleration_mps2 : float
        Maximum platform acceleration of the trajectory [m/s²].
    rmse_m : float
        Eq. 22 as printed, :func:`rmse_eq22` [m].
    max_error_m : float
        :func:`max_error` [m].
    force_noise_rms_N : float
        :func:`force_noise_rms` [N]; NaN when no noise-free run was given.
    force_peak_N : float
        :func:`force_peak` [N].
    """

    trajectory: str
    controller: str
    max_acceleration_mps2: float
    rmse_m: float
    max_error_m: float
    force_noise_rms_N: float
    force_peak_N: float

    def as_dict(self) -> dict[str, float | str]:
        """The row as a dict, keys in the column order of the table."""
        return asdict(self)


def run_metrics(
    df: pd.DataFrame,
    *,
    trajectory: str,
    controller: str,
    max_acceleration_mps2: float,
    clean_df: pd.DataFrame | None = None,
    t_start: float | None = None,
    t_end: float | None = None,
) -> RunMetrics:
    """Metrics row of one run, restricted to the motion window ``[t_start, t_end]`` [s].

    Parameters
    ----------
    df : pandas.DataFrame
        The run evaluated (with sensor noise, as in the paper).
    trajectory, controller : str
        Labels of the row.
    max_acceleration_mps2 : float
        Maximum platform acceleration of the trajectory [m/s²].
    clean_df : pandas.DataFrame or None
        The same run without sensor noise, for :func:`force_noise_rms`; ``None`` gives NaN.
    t_start, t_end : float or None
        Motion window [s] (:func:`window`), applied to both runs.
    """
    run = window(df, t_start, t_end)
    e = tracking_errors(run)
    noise = math.nan
    if clean_df is not None:
        noise = force_noise_rms(run, window(clean_df, t_start, t_end))
    return RunMetrics(
        trajectory=str(trajectory),
        controller=str(controller),
        max_acceleration_mps2=float(max_acceleration_mps2),
        rmse_m=rmse_eq22(e),
        max_error_m=max_error(e),
        force_noise_rms_N=noise,
        force_peak_N=force_peak(run),
    )


def metrics_table(rows: Sequence[RunMetrics]) -> pd.DataFrame:
    """DataFrame of metrics rows, columns in :class:`RunMetrics` field order."""
    columns = list(RunMetrics.__dataclass_fields__)
    return pd.DataFrame([r.as_dict() for r in rows], columns=columns)
