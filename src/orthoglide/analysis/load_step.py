"""Peak error and settling time after the step load (paper Fig. 14). Plain numpy/pandas, columns
as in :mod:`.metrics`."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .metrics import AXES, error_norm, time_column, tracking_errors

__all__ = ["SETTLING_ABS_FLOOR_M", "SETTLING_REL_BAND", "load_step_metrics", "load_step_metrics_of"]

#: Default relative settling band of :func:`load_step_metrics`: 5 % of the peak error.
SETTLING_REL_BAND = 0.05
#: Default absolute floor of the settling band of :func:`load_step_metrics` [m] (2 µm).
SETTLING_ABS_FLOOR_M = 2e-6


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
    return load_step_metrics_of(time_column(df), tracking_errors(df), load_time, band, axis,
                                rel_band=rel_band, abs_floor=abs_floor)


def load_step_metrics_of(
    t: np.ndarray,
    e: np.ndarray,
    load_time: float,
    band: float | None = None,
    axis: int | None = None,
    *,
    rel_band: float = SETTLING_REL_BAND,
    abs_floor: float = SETTLING_ABS_FLOOR_M,
) -> tuple[float, float]:
    """:func:`load_step_metrics` of the arrays of a run: its times and tracking errors.

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s], shape (m,).
    e : numpy.ndarray
        Tracking errors ``q_ref_i - q_i`` [m], shape (m, 3)
        (:func:`~orthoglide.analysis.metrics.tracking_errors`).
    load_time, band, axis, rel_band, abs_floor
        As :func:`load_step_metrics` ([s], [m], axis 1..3, [1], [m]).
    """
    if not math.isfinite(load_time):
        raise ValueError(f"load_time must be finite, got {load_time!r}")
    if axis is not None and axis not in AXES:
        raise ValueError(f"axis must be one of {AXES} or None, got {axis!r}")
    if band is not None and not (band > 0 and math.isfinite(band)):
        raise ValueError(f"band must be a positive finite distance in m, got {band!r}")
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
