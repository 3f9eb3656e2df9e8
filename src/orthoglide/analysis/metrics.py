"""Performance metrics of a closed-loop run (paper §5-6: eq. 22, Fig. 12-14).

Every function takes a simulation result as a :class:`pandas.DataFrame` with the column
``time`` [s] and ``<component>.<variable>`` columns (``trajectory.q_ref_1..3`` [m],
``plant.q_1..3`` [m], ``controller.force_1..3`` [N], ...), or the error array
returned by :func:`tracking_errors`.  No FMI here: these are plain numpy/pandas functions.

The tracking error is ``e_i(k) = trajectory.q_ref_i(k) - plant.q_i(k)`` [m], the joint
reference minus the *true* actuator position (not the measured one, which carries the
sensor noise).

Kept whole (about 470 lines, most of them numpydoc): one concept, every number the campaigns
report from a run, each metric beside the column conventions and the motion window it reads.

Examples
--------
>>> import pandas as pd
>>> df = pd.DataFrame({"time": [0.0, 0.0025],
...                    "trajectory.q_ref_1": [0.003, 0.003], "plant.q_1": [0.0, 0.0],
...                    "trajectory.q_ref_2": [0.004, 0.004], "plant.q_2": [0.0, 0.0],
...                    "trajectory.q_ref_3": [0.0, 0.0], "plant.q_3": [0.0, 0.0]})
>>> e = tracking_errors(df)            # (3, 4, 0) mm on every sample: norm 5 mm
>>> round(rmse_eq22(e) * 1e3, 6)       # eq. 22 as printed: 5 mm / 3
1.666667
>>> round(max_error(e) * 1e3, 6)
5.0
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Iterable, Sequence

import numpy as np
import pandas as pd

__all__ = [
    "AXES",
    "TIME",
    "MissingColumnsError",
    "RunMetrics",
    "SETTLING_ABS_FLOOR_M",
    "SETTLING_REL_BAND",
    "error_norm",
    "force_columns",
    "force_noise_rms",
    "force_peak",
    "force_excess_share",
    "load_step_metrics",
    "max_error",
    "metrics_table",
    "q_columns",
    "q_ref_columns",
    "require_columns",
    "rms_error",
    "rmse_eq22",
    "run_metrics",
    "tracking_errors",
    "window",
]

#: Actuator axes, numbered as in the column names (``_1`` = x, ``_2`` = y, ``_3`` = z).
AXES: tuple[int, int, int] = (1, 2, 3)
#: Name of the time column [s].
TIME = "time"

#: Default relative settling band of :func:`load_step_metrics`: 5 % of the peak error.
SETTLING_REL_BAND = 0.05
#: Default absolute floor of the settling band of :func:`load_step_metrics` [m] (2 µm).
SETTLING_ABS_FLOOR_M = 2e-6


class MissingColumnsError(ValueError):
    """A result DataFrame lacks columns that a metric or plot needs."""


def q_ref_columns() -> list[str]:
    """Column names of the joint reference now, ``trajectory.q_ref_1..3`` [m]."""
    return [f"trajectory.q_ref_{i}" for i in AXES]


def q_columns() -> list[str]:
    """Column names of the true actuator positions, ``plant.q_1..3`` [m]."""
    return [f"plant.q_{i}" for i in AXES]


def force_columns() -> list[str]:
    """Column names of the actuator forces, ``controller.force_1..3`` [N]."""
    return [f"controller.force_{i}" for i in AXES]


def require_columns(df: pd.DataFrame, columns: Iterable[str], what: str = "result") -> None:
    """Raise :class:`MissingColumnsError` naming every column of ``columns`` absent from ``df``.

    Parameters
    ----------
    df : pandas.DataFrame
        Simulation result.
    columns : iterable of str
        Required column names.
    what : str
        Name of the DataFrame in the message (e.g. ``"noisy run"``).
    """
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise MissingColumnsError(
            f"{what} is missing column(s) {missing}; expected {list(columns)}, "
            f"got columns {list(df.columns)}"
        )


def _time(df: pd.DataFrame, what: str = "result") -> np.ndarray:
    require_columns(df, [TIME], what)
    return df[TIME].to_numpy(dtype=float)


def _errors_array(errors: np.ndarray) -> np.ndarray:
    e = np.asarray(errors, dtype=float)
    if e.ndim != 2 or e.shape[1] != len(AXES) or e.shape[0] == 0:
        raise ValueError(f"errors must have shape (m, 3) with m >= 1, got shape {e.shape}")
    return e


def window(df: pd.DataFrame, t_start: float | None = None, t_end: float | None = None) -> pd.DataFrame:
    """Restrict a result to the samples with ``t_start <= time <= t_end``.

    Parameters
    ----------
    df : pandas.DataFrame
        Simulation result with a ``time`` column [s].
    t_start, t_end : float or None
        Window bounds [s], both inclusive; ``None`` leaves that side open.

    Returns
    -------
    pandas.DataFrame
        The selected rows (a copy, index reset to 0..n-1).

    Raises
    ------
    ValueError
        If ``t_end < t_start`` or the window holds no sample.
    """
    t = _time(df)
    if t_start is not None and t_end is not None and t_end < t_start:
        raise ValueError(f"window end {t_end} s is before its start {t_start} s")
    mask = np.ones(len(t), dtype=bool)
    if t_start is not None:
        mask &= t >= t_start
    if t_end is not None:
        mask &= t <= t_end
    if not mask.any():
        span = f"[{t[0]}, {t[-1]}] s" if len(t) else "empty"
        raise ValueError(f"window [{t_start}, {t_end}] s holds no sample (record: {span})")
    return df.loc[mask].reset_index(drop=True)


def tracking_errors(df: pd.DataFrame) -> np.ndarray:
    """Joint tracking errors ``e_i(k) = q_ref_i(k) - q_i(k)`` [m].

    Parameters
    ----------
    df : pandas.DataFrame
        Result with ``trajectory.q_ref_1..3`` and ``plant.q_1..3`` [m].

    Returns
    -------
    numpy.ndarray, shape (m, 3)
        Error of the actuators x, y, z on each of the m samples [m].
    """
    require_columns(df, q_ref_columns() + q_columns())
    ref = df[q_ref_columns()].to_numpy(dtype=float)
    q = df[q_columns()].to_numpy(dtype=float)
    return ref - q


def error_norm(errors: np.ndarray) -> np.ndarray:
    """Euclidean norm ``sqrt(e(k)ᵀ e(k))`` of each error vector [m], shape (m,)."""
    return np.linalg.norm(_errors_array(errors), axis=1)


def rmse_eq22(errors: np.ndarray) -> float:
    """The paper's "RMSE" of eq. 22 *as printed*: ``(1/(3m)) Σ_k sqrt(e(k)ᵀ e(k))`` [m].

    This is **not** a root-mean-square: it is the mean over the m samples of the
    Euclidean norm of the 3-actuator error vector, divided by 3 (the number of
    actuators).  It is kept as printed so that numbers compare with Fig. 12; see
    :func:`rms_error` for a true RMS.

    Parameters
    ----------
    errors : array_like, shape (m, 3)
        Joint tracking errors [m] (:func:`tracking_errors`).

    Returns
    -------
    float
        Eq. 22 value [m].

    Examples
    --------
    >>> round(rmse_eq22([[0.003, 0.004, 0.0], [0.0, 0.0, 0.0]]) * 1e3, 6)  # norms 5 mm, 0
    0.833333
    """
    e = _errors_array(errors)
    return float(error_norm(e).sum() / (len(AXES) * e.shape[0]))


def rms_error(errors: np.ndarray) -> float:
    """Root-mean-square error ``sqrt(mean over k and axes of e²)`` [m], for comparison with eq. 22.

    Examples
    --------
    >>> round(rms_error([[0.003, 0.004, 0.0]]) * 1e3, 6)   # sqrt((9 + 16 + 0) / 3) mm
    2.886751
    """
    e = _errors_array(errors)
    return float(np.sqrt(np.mean(e**2)))


def max_error(errors: np.ndarray) -> float:
    """Maximum over the samples of the Euclidean norm of the error vector [m]."""
    return float(error_norm(errors).max())


def force_noise_rms(noisy_df: pd.DataFrame, clean_df: pd.DataFrame) -> float:
    """RMS of the force noise: ``controller.force_i`` of a run with sensor noise minus the same run without [N].

    The RMS is taken over all samples and the three axes together:
    ``sqrt(mean_{k,i} (F_i^noisy(k) - F_i^clean(k))²)``.

    Parameters
    ----------
    noisy_df, clean_df : pandas.DataFrame
        The same run (trajectory, controller, time grid) with and without sensor noise.

    Returns
    -------
    float
        Force noise RMS [N].

    Raises
    ------
    ValueError
        If a force column is missing (:class:`MissingColumnsError`), the runs have
        different lengths, or their ``time`` columns differ (when both have one).
    """
    cols = force_columns()
    require_columns(noisy_df, cols, "noisy run")
    require_columns(clean_df, cols, "clean run")
    if len(noisy_df) != len(clean_df):
        raise ValueError(
            f"noisy and clean runs must have the same grid: {len(noisy_df)} vs {len(clean_df)} samples"
        )
    if len(noisy_df) == 0:
        raise ValueError("noisy and clean runs are empty")
    if TIME in noisy_df.columns and TIME in clean_df.columns:
        tn, tc = _time(noisy_df), _time(clean_df)
        if not np.allclose(tn, tc, rtol=0.0, atol=1e-9):
            k = int(np.argmax(np.abs(tn - tc) > 1e-9))
            raise ValueError(
                f"noisy and clean runs must have the same time grid: sample {k} is at "
                f"{tn[k]} s vs {tc[k]} s"
            )
    diff = noisy_df[cols].to_numpy(dtype=float) - clean_df[cols].to_numpy(dtype=float)
    return float(np.sqrt(np.mean(diff**2)))


def force_peak(df: pd.DataFrame) -> float:
    """Maximum of ``|controller.force_i|`` over the samples and the three axes [N]."""
    cols = force_columns()
    require_columns(df, cols)
    if len(df) == 0:
        raise ValueError("result is empty")
    return float(np.abs(df[cols].to_numpy(dtype=float)).max())


def force_excess_share(df: pd.DataFrame, limit: float = 400.0) -> float:
    """Share [1] of the samples in which some ``|controller.force_i|`` exceeds ``limit`` [N].

    The paper (Fig. 13) calls the noise on GPC's forces "very high since the nominal actuator force
    is 400 N": this says how often that force is exceeded.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"time": [0, 1], "controller.force_1": [0.0, 500.0],
    ...                    "controller.force_2": [10.0, 0.0], "controller.force_3": [-450.0, 0.0]})
    >>> force_excess_share(df)
    1.0
    """
    cols = force_columns()
    require_columns(df, cols)
    if len(df) == 0:
        raise ValueError("result is empty")
    return float((np.abs(df[cols].to_numpy(dtype=float)) > limit).any(axis=1).mean())


def load_step_metrics(
    df: pd.DataFrame,
    load_time: float,
    band: float | None = None,
    axis: int | None = None,
    *,
    rel_band: float = SETTLING_REL_BAND,
    abs_floor: float = SETTLING_ABS_FLOOR_M,
) -> tuple[float, float]:
    """Peak error and settling time after the step load (Fig. 14).

    The signal is, after ``load_time`` (samples with ``time >= load_time``):

    - ``axis=None`` (default): the Euclidean norm of the joint error vector, which
      includes the coupling into the x and z actuators;
    - ``axis=1, 2 or 3``: ``|e_axis|`` of that actuator only (the load is a weight
      along -y, so ``axis=2``, the y actuator, sees it most).

    The **settling band** is ``band`` [m] if given, else
    ``max(rel_band * peak, abs_floor)``, by default ``max(5 % of the peak, 2 µm)``.
    The floor keeps the band meaningful when the peak is small.  The settling time is
    ``t_s - load_time`` where ``t_s`` is the first sample time after which the signal
    stays within the band (``<= band``) up to the end of the record; it is ``0.0`` if
    the signal never leaves the band and ``math.inf`` if the last sample is still
    outside it (not settled within the record).

    Sensor noise moves the true position by much more than 2 µm (variance 1e-9 m²
    on the position sensors): evaluate the default band on runs without sensor noise,
    or pass a ``band`` above the noise level.

    Parameters
    ----------
    df : pandas.DataFrame
        Result with ``time`` [s], ``trajectory.q_ref_1..3`` and ``plant.q_1..3`` [m].
    load_time : float
        Time the load is applied [s].
    band : float or None
        Absolute settling band [m], ``> 0``; ``None`` for the default rule above.
    axis : int or None
        Actuator axis 1..3, or ``None`` for the Euclidean norm.
    rel_band : float
        Relative band (fraction of the peak), used when ``band`` is ``None``.
    abs_floor : float
        Absolute band floor [m], used when ``band`` is ``None``.

    Returns
    -------
    peak_error_m : float
        Maximum of the signal after ``load_time`` [m].
    settling_time_s : float
        Settling time after ``load_time`` [s] (``math.inf`` if not settled).

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> t = np.arange(0, 1.0, 0.0025)
    >>> e = np.where(t >= 0.5, 1e-4 * np.exp(-(t - 0.5) / 0.02), 0.0)  # decay, tau 20 ms
    >>> z = np.zeros_like(t)
    >>> df = pd.DataFrame({"time": t, "trajectory.q_ref_1": z, "trajectory.q_ref_2": e,
    ...     "trajectory.q_ref_3": z, "plant.q_1": z, "plant.q_2": z, "plant.q_3": z})
    >>> peak, ts = load_step_metrics(df, 0.5)        # band 5 µm: 20 ms * ln(20) = 59.9 ms
    >>> round(peak * 1e6, 3), round(ts, 4)
    (100.0, 0.06)
    """
    if not math.isfinite(load_time):
        raise ValueError(f"load_time must be finite, got {load_time!r}")
    if axis is not None and axis not in AXES:
        raise ValueError(f"axis must be one of {AXES} or None, got {axis!r}")
    if band is not None and not (band > 0 and math.isfinite(band)):
        raise ValueError(f"band must be a positive finite distance in m, got {band!r}")
    t = _time(df)
    e = tracking_errors(df)
    after = t >= load_time - 1e-9  # tolerate a grid point rounded just below load_time
    if not after.any():
        span = f"[{t[0]}, {t[-1]}] s" if len(t) else "empty"
        raise ValueError(f"no sample at or after load_time {load_time} s (record: {span})")
    t_after = t[after]
    e_after = e[after]
    signal = error_norm(e_after) if axis is None else np.abs(e_after[:, axis - 1])
    peak = float(signal.max())
    limit = band if band is not None else max(rel_band * peak, abs_floor)
    outside = np.flatnonzero(signal > limit)
    if outside.size == 0:
        return peak, 0.0
    last = int(outside[-1])
    if last == len(signal) - 1:
        return peak, math.inf
    return peak, float(t_after[last + 1] - load_time)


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
