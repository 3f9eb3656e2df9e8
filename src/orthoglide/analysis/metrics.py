"""Tracking-error metrics of a closed-loop run (paper §5-6: eq. 22, Fig. 12), and the column
conventions every metric and plot reads.

Every function takes a simulation result as a :class:`pandas.DataFrame` with the column
``time`` [s] and ``<component>.<variable>`` columns (``trajectory.q_ref_1..3`` [m],
``plant.q_1..3`` [m], ``controller.force_1..3`` [N], ...), or the error array
returned by :func:`tracking_errors`.  No FMI here: these are plain numpy/pandas functions.
The other numbers the campaigns report from a run are beside it, one concern each: the force
metrics (:mod:`.force_metrics`), the peak and settling time after the step load
(:mod:`.load_step`) and the metrics row and table of a run (:mod:`.table`).

The tracking error is ``e_i(k) = trajectory.q_ref_i(k) - plant.q_i(k)`` [m], the joint
reference minus the *true* actuator position (not the measured one, which carries the
sensor noise).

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

from typing import Iterable

import numpy as np
import pandas as pd
from ..errors import MissingColumnsError

__all__ = [
    "AXES",
    "TIME",
    "MissingColumnsError",
    "error_norm",
    "force_columns",
    "max_error",
    "q_columns",
    "q_ref_columns",
    "require_columns",
    "rms_error",
    "rmse_eq22",
    "time_column",
    "tracking_errors",
    "window",
]

#: Actuator axes, numbered as in the column names (``_1`` = x, ``_2`` = y, ``_3`` = z).
AXES: tuple[int, int, int] = (1, 2, 3)
#: Name of the time column [s].
TIME = "time"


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


def time_column(df: pd.DataFrame, what: str = "result") -> np.ndarray:
    """The ``time`` column of ``df`` [s] as a float array.

    Parameters
    ----------
    df : pandas.DataFrame
        Simulation result.
    what : str
        Name of the DataFrame in the message if the column is missing.
    """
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
    t = time_column(df)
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
