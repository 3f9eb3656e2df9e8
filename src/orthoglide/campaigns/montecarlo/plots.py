"""The figure of a Monte Carlo campaign: box plots of every metric per controller (``boxplots.png``)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd

from .config import METRICS

__all__ = ["plot_distributions"]


_PLOT_LABELS = {"rmse_m": ("RMSE, eq. 22 as printed [mm]", 1e3), "max_error_m": ("max error [mm]", 1e3),
                "force_noise_rms_N": ("force noise RMS [N]", 1.0), "force_peak_N": ("force peak [N]", 1.0),
                "load_peak_error_m": ("load-step peak error [mm]", 1e3),
                "load_settling_time_s": ("load-step settling time [s]", 1.0)}


def plot_distributions(samples: pd.DataFrame, controllers: Sequence[str], out: Path) -> Path | None:
    """Box plots of every metric per controller (one panel per metric); None without samples."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    present = [c for c in controllers if (samples["controller"] == c).any()]
    if not present:
        return None
    fig = Figure(figsize=(12.0, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 3).ravel()
    for ax, metric in zip(axes, METRICS):
        label, scale = _PLOT_LABELS[metric]
        data, names = [], []
        for c in present:
            v = samples.loc[samples["controller"] == c, metric].to_numpy(dtype=float) * scale
            finite = v[np.isfinite(v)]
            unsettled = v.size - finite.size
            data.append(finite if finite.size else np.array([np.nan]))
            names.append(c.upper() + (f"\n({unsettled} not settled)" if unsettled else ""))
        ax.boxplot(data, tick_labels=names, showfliers=True)
        allv = np.concatenate([d[np.isfinite(d)] for d in data]) if data else np.array([])
        if allv.size and allv.min() > 0 and allv.max() / allv.min() > 20:
            ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
    n = samples["sample"].nunique()
    fig.suptitle(f"Monte Carlo robustness: distributions over {n} drawn plant(s)")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="png", dpi=110)
    return out
