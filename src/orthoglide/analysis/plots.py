"""Figures of the paper's §5-6 (Fig. 10-14 and the RGPC trade-off) from simulation results.

Every function takes result DataFrames (columns ``time`` [s] and ``<component>.<variable>``,
see :mod:`orthoglide.analysis.metrics`) or a metrics table, writes one PNG to ``out`` and returns
its path.  Figures are drawn with matplotlib's object-oriented API on an Agg canvas: no
screen, no pyplot state, safe to call from worker processes.

Lengths are plotted in mm, forces in N, times in s.  A missing column raises
:class:`orthoglide.analysis.metrics.MissingColumnsError` (a :class:`ValueError`) naming it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from orthoglide_model.parameters import NOMINAL_FORCE

from .metrics import (
    AXES,
    TIME,
    error_norm,
    force_columns,
    q_columns,
    q_ref_columns,
    require_columns,
    tracking_errors,
)

__all__ = [
    "NOMINAL_FORCE_N",
    "plot_force_noise",
    "plot_load_step",
    "plot_rmse_vs_acceleration",
    "plot_tracking_errors",
    "plot_tradeoff",
    "plot_workspace_paths",
]

#: Nominal actuator force quoted by the paper for Fig. 13 [N].
NOMINAL_FORCE_N = NOMINAL_FORCE

MM_PER_M = 1e3
_AXIS_NAMES = {1: "x", 2: "y", 3: "z"}
_TRAJECTORY_ORDER = ("triangle", "circle")  # Fig. 12 (a), (b)
_DPI = 120
_MARKERS = ("o", "s", "^", "D", "v")


def _figure(nrows: int = 1, ncols: int = 1, *, width: float = 7.0, height: float = 4.5,
            sharex: bool = False) -> tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=sharex)
    return fig, axes.ravel()


def _save(fig: Figure, out: str | Path) -> Path:
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="png", dpi=_DPI)
    return path


def _check_runs(runs: Mapping[str, pd.DataFrame], columns: list[str], what: str = "run") -> None:
    if not runs:
        raise ValueError(f"need at least one {what}, got an empty mapping")
    for name, df in runs.items():
        require_columns(df, columns, f"{what} {name!r}")
        if len(df) == 0:
            raise ValueError(f"{what} {name!r} is empty")


def plot_workspace_paths(runs: Mapping[str, pd.DataFrame], out: str | Path) -> Path:
    """Fig. 10 / 11(b): workspace path in the x-y plane, reference vs platform, in mm.

    Parameters
    ----------
    runs : mapping of str to pandas.DataFrame
        Controller name -> result with ``trajectory.x_ref``, ``trajectory.y_ref``,
        ``plant.x``, ``plant.y`` [m].  The reference is drawn from the first run.
    out : str or pathlib.Path
        PNG file to write.

    Returns
    -------
    pathlib.Path
        ``out``.
    """
    _check_runs(runs, ["trajectory.x_ref", "trajectory.y_ref", "plant.x", "plant.y"])
    fig, (ax,) = _figure(width=6.0, height=6.0)
    ref = next(iter(runs.values()))
    ax.plot(ref["trajectory.x_ref"] * MM_PER_M, ref["trajectory.y_ref"] * MM_PER_M,
            "k--", lw=1.2, label="reference")
    for name, df in runs.items():
        ax.plot(df["plant.x"] * MM_PER_M, df["plant.y"] * MM_PER_M, lw=1.0, label=name)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title("Fig. 10 / 11(b): workspace trajectory, reference vs platform")
    return _save(fig, out)


def plot_tracking_errors(runs: Mapping[str, pd.DataFrame], out: str | Path) -> Path:
    """Fig. 11(a): Euclidean norm of the joint tracking error over time per controller [mm].

    Parameters
    ----------
    runs : mapping of str to pandas.DataFrame
        Controller name -> result with ``time`` [s], ``trajectory.q_ref_1..3`` and
        ``plant.q_1..3`` [m].
    out : str or pathlib.Path
        PNG file to write.
    """
    _check_runs(runs, [TIME] + q_ref_columns() + q_columns())
    fig, (ax,) = _figure()
    for name, df in runs.items():
        ax.plot(df[TIME], error_norm(tracking_errors(df)) * MM_PER_M, lw=1.0, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("joint tracking error ‖q_ref − q‖ [mm]")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title("Fig. 11(a): joint tracking error")
    return _save(fig, out)


def plot_rmse_vs_acceleration(metrics: pd.DataFrame, out: str | Path) -> Path:
    """Fig. 12: eq.-22 RMSE [mm] against the maximum platform acceleration [m/s²].

    One panel per trajectory (triangle, then circle, then any other in order of
    appearance), one line per controller.

    Parameters
    ----------
    metrics : pandas.DataFrame
        Metrics table (:func:`orthoglide.analysis.table.metrics_table`) with the columns
        ``trajectory``, ``controller``, ``max_acceleration_mps2`` [m/s²], ``rmse_m`` [m].
    out : str or pathlib.Path
        PNG file to write.
    """
    require_columns(metrics, ["trajectory", "controller", "max_acceleration_mps2", "rmse_m"],
                    "metrics table")
    if len(metrics) == 0:
        raise ValueError("metrics table is empty")
    present = list(dict.fromkeys(metrics["trajectory"]))
    trajectories = [t for t in _TRAJECTORY_ORDER if t in present] + \
        [t for t in present if t not in _TRAJECTORY_ORDER]
    fig, axes = _figure(1, len(trajectories), width=4.5 * len(trajectories), height=4.2)
    controllers = list(dict.fromkeys(metrics["controller"]))
    for k, (ax, traj) in enumerate(zip(axes, trajectories)):
        sub = metrics[metrics["trajectory"] == traj]
        for j, ctrl in enumerate(controllers):
            rows = sub[sub["controller"] == ctrl].sort_values("max_acceleration_mps2")
            if len(rows):  # distinct markers keep coinciding lines (GPC, RGPC) visible
                ax.plot(rows["max_acceleration_mps2"], rows["rmse_m"] * MM_PER_M,
                        marker=_MARKERS[j % len(_MARKERS)], fillstyle="none", label=ctrl)
        ax.set_xlabel("max. platform acceleration [m/s²]")
        ax.set_ylabel("RMSE, eq. 22 as printed [mm]")
        ax.set_title(f"Fig. 12({chr(ord('a') + k)}): {traj}")
        ax.grid(True, alpha=0.3)
        ax.legend()
    return _save(fig, out)


def plot_force_noise(runs_noisy: Mapping[str, pd.DataFrame], runs_clean: Mapping[str, pd.DataFrame],
                     out: str | Path, axis: int | None = 1) -> Path:
    """Fig. 13: force noise (noisy minus noise-free force) over time per controller [N].

    One panel per controller, with the paper's nominal force of 400 N marked (±).

    Parameters
    ----------
    runs_noisy, runs_clean : mapping of str to pandas.DataFrame
        Controller name -> result with and without sensor noise (same keys, same time
        grid), columns ``time`` [s] and ``controller.force_1..3`` [N].
    out : str or pathlib.Path
        PNG file to write.
    axis : int or None
        Actuator axis 1..3 to plot, or ``None`` for all three.
    """
    if axis is not None and axis not in AXES:
        raise ValueError(f"axis must be one of {AXES} or None, got {axis!r}")
    cols = [TIME] + force_columns()
    _check_runs(runs_noisy, cols, "noisy run")
    _check_runs(runs_clean, cols, "clean run")
    missing = [name for name in runs_noisy if name not in runs_clean]
    if missing:
        raise ValueError(f"no noise-free run for controller(s) {missing}; "
                         f"clean runs given for {list(runs_clean)}")
    axes_to_plot = AXES if axis is None else (axis,)
    n = len(runs_noisy)
    fig, axes = _figure(n, 1, width=7.0, height=2.4 * n + 0.6, sharex=True)
    for ax, (name, noisy) in zip(axes, runs_noisy.items()):
        clean = runs_clean[name]
        if len(noisy) != len(clean) or not np.allclose(noisy[TIME], clean[TIME], rtol=0, atol=1e-9):
            raise ValueError(f"controller {name!r}: noisy and clean runs have different time grids "
                             f"({len(noisy)} vs {len(clean)} samples)")
        for i in axes_to_plot:
            col = f"controller.force_{i}"
            ax.plot(noisy[TIME], noisy[col] - clean[col], lw=0.6,
                    label=f"actuator {i} ({_AXIS_NAMES[i]})")
        for sign in (1.0, -1.0):
            ax.axhline(sign * NOMINAL_FORCE_N, color="r", ls="--", lw=1.0,
                       label=f"nominal force ±{NOMINAL_FORCE_N:.0f} N" if sign > 0 else None)
        ax.set_ylabel("force noise [N]")
        ax.set_title(name, loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Fig. 13: measurement-noise effect on the actuator forces")
    return _save(fig, out)


def plot_load_step(runs: Mapping[str, pd.DataFrame], load_time: float, out: str | Path,
                   before: float = 0.05) -> Path:
    """Fig. 14: joint errors after the 1 kg step load per controller [mm].

    One panel per controller (shared axes), the three actuator errors against the
    time since the load step, from ``before`` seconds before it to the end of the record.

    Parameters
    ----------
    runs : mapping of str to pandas.DataFrame
        Controller name -> result with ``time`` [s], ``trajectory.q_ref_1..3`` and
        ``plant.q_1..3`` [m].
    load_time : float
        Time the load is applied [s].
    out : str or pathlib.Path
        PNG file to write.
    before : float
        Time shown before the load step [s], ``>= 0``.
    """
    if not math.isfinite(load_time):
        raise ValueError(f"load_time must be finite, got {load_time!r}")
    if not (before >= 0):
        raise ValueError(f"before must be >= 0 s, got {before!r}")
    _check_runs(runs, [TIME] + q_ref_columns() + q_columns())
    n = len(runs)
    fig, axes = _figure(n, 1, width=7.0, height=2.4 * n + 0.6, sharex=True)
    for ax, (name, df) in zip(axes, runs.items()):
        t = df[TIME].to_numpy(dtype=float)
        shown = t >= load_time - before
        if not (t >= load_time - 1e-9).any():
            raise ValueError(f"run {name!r} ends at {t[-1]} s, before the load step at {load_time} s")
        e = tracking_errors(df)[shown] * MM_PER_M
        for i in AXES:
            ax.plot(t[shown] - load_time, e[:, i - 1], lw=1.0, label=f"e_{i} ({_AXIS_NAMES[i]})")
        ax.axvline(0.0, color="k", ls=":", lw=1.0)
        ax.set_ylabel("joint error [mm]")
        ax.set_title(name, loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("time since the load step [s]")
    fig.suptitle("Fig. 14: disturbance rejection of a 1 kg step load, joint errors")
    return _save(fig, out)


def plot_tradeoff(table: pd.DataFrame, out: str | Path) -> Path:
    """RGPC trade-off (paper §6): force noise vs load-step settling time, and tracking RMSE.

    Left panel: force noise RMS [N] against settling time [s], one point per setting,
    annotated with its name and coloured by the RMSE.  A setting that never settles
    (settling time ``inf`` or NaN) is drawn with an ``x`` at the top of the axis,
    labelled "not settled".  Right panel: eq.-22 RMSE [mm] per setting.

    Parameters
    ----------
    table : pandas.DataFrame
        Columns ``setting`` (str), ``force_noise_rms_N`` [N], ``settling_time_s`` [s],
        ``rmse_m`` [m].
    out : str or pathlib.Path
        PNG file to write.
    """
    require_columns(table, ["setting", "force_noise_rms_N", "settling_time_s", "rmse_m"],
                    "trade-off table")
    if len(table) == 0:
        raise ValueError("trade-off table is empty")
    settings = table["setting"].astype(str).to_numpy()
    noise = table["force_noise_rms_N"].to_numpy(dtype=float)
    settle = table["settling_time_s"].to_numpy(dtype=float)
    rmse_mm = table["rmse_m"].to_numpy(dtype=float) * MM_PER_M
    settled = np.isfinite(settle)
    top = 1.2 * settle[settled].max() if settled.any() and settle[settled].max() > 0 else 1.0
    y = np.where(settled, settle, top)

    fig, (ax, ax_rmse) = _figure(1, 2, width=11.0, height=4.5)
    finite_rmse = rmse_mm[np.isfinite(rmse_mm)]
    vmin, vmax = (finite_rmse.min(), finite_rmse.max()) if finite_rmse.size else (0.0, 1.0)
    if not (vmax > vmin):
        vmin, vmax = vmin - 1e-6, vmax + 1e-6
    sc = None
    for mask, marker in ((settled, "o"), (~settled, "x")):
        if mask.any():
            sc = ax.scatter(noise[mask], y[mask], c=rmse_mm[mask], cmap="viridis", vmin=vmin,
                            vmax=vmax, marker=marker, s=60)
    for xi, yi, name, ok in zip(noise, y, settings, settled):
        ax.annotate(name if ok else f"{name} (not settled)", (xi, yi), textcoords="offset points",
                    xytext=(5, 5), fontsize="small")
    fig.colorbar(sc, ax=ax, label="RMSE, eq. 22 as printed [mm]")
    ax.set_xlabel("force noise RMS [N]")
    ax.set_ylabel("load-step settling time [s]")
    ax.grid(True, alpha=0.3)
    ax.set_title("Noise rejection vs disturbance rejection")

    ax_rmse.bar(np.arange(len(settings)), rmse_mm)
    ax_rmse.set_xticks(np.arange(len(settings)), settings, rotation=30, ha="right")
    ax_rmse.set_ylabel("RMSE, eq. 22 as printed [mm]")
    ax_rmse.set_xlabel("setting")
    ax_rmse.grid(True, axis="y", alpha=0.3)
    ax_rmse.set_title("Tracking accuracy")
    fig.suptitle("RGPC trade-off (paper §6): noise rejection vs disturbance rejection")
    return _save(fig, out)
