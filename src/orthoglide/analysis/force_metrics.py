"""Force metrics of a closed-loop run (paper Fig. 13): the noise on the actuator forces, their peak
and how often they exceed the nominal force. Plain numpy/pandas, columns as in :mod:`.metrics`."""

from __future__ import annotations

import numpy as np
import pandas as pd

from orthoglide_model.parameters import NOMINAL_FORCE

from .metrics import TIME, force_columns, require_columns, time_column

__all__ = ["force_excess_share", "force_noise_rms", "force_noise_rms_of", "force_peak"]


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
        tn, tc = time_column(noisy_df), time_column(clean_df)
        if not np.allclose(tn, tc, rtol=0.0, atol=1e-9):
            k = int(np.argmax(np.abs(tn - tc) > 1e-9))
            raise ValueError(
                f"noisy and clean runs must have the same time grid: sample {k} is at "
                f"{tn[k]} s vs {tc[k]} s"
            )
    return force_noise_rms_of(noisy_df[cols].to_numpy(dtype=float), clean_df[cols].to_numpy(dtype=float))


def force_noise_rms_of(noisy: np.ndarray, clean: np.ndarray) -> float:
    """:func:`force_noise_rms` of the force arrays of the two runs [N], shape (m, 3) each [N].

    The mean runs over the elements in memory order: arrays laid out as pandas' ``to_numpy()``
    gives them (columns contiguous, ``order="F"``) give :func:`force_noise_rms`'s value to the bit.

    Parameters
    ----------
    noisy, clean : numpy.ndarray
        ``controller.force_1..3`` of the run with and without sensor noise [N].
    """
    diff = noisy - clean
    return float(np.sqrt(np.mean(diff**2)))


def force_peak(df: pd.DataFrame) -> float:
    """Maximum of ``|controller.force_i|`` over the samples and the three axes [N]."""
    cols = force_columns()
    require_columns(df, cols)
    if len(df) == 0:
        raise ValueError("result is empty")
    return float(np.abs(df[cols].to_numpy(dtype=float)).max())


def force_excess_share(df: pd.DataFrame, limit: float = NOMINAL_FORCE) -> float:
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
