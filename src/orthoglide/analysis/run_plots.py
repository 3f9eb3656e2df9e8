"""The figures of any run: its joint tracking errors, forces and platform path against the
reference, several runs overlaid (``orthoglide plot``, :meth:`orthoglide.Run.plot`), and two runs
with their difference, where it exceeds the tolerance marked (``orthoglide compare --plot``).

Figures are drawn with matplotlib's object-oriented API on an Agg canvas (no screen, no pyplot
state), as the campaigns' figures (:mod:`.plots`). Lengths in mm, forces in N, times in s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..errors import FigureError
from .metrics import AXES, TIME, force_columns, q_columns, q_ref_columns, require_columns, tracking_errors

__all__ = ["FIGURE_FORMATS", "plot_runs", "plot_difference", "save_figure", "difference_columns"]

#: File suffixes a figure can be written to.
FIGURE_FORMATS = (".png", ".svg", ".pdf")
_MM = 1e3
_AXIS = {1: "x", 2: "y", 3: "z"}
_DPI = 120
_PATH = ["trajectory.x_ref", "trajectory.y_ref", "plant.x", "plant.y"]


def _figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, out: str | Path) -> Path:
    """Write ``fig`` to ``out`` in the format its suffix names (:data:`FIGURE_FORMATS`).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    out : str or pathlib.Path
        ``.png``, ``.svg`` or ``.pdf`` file.

    Raises
    ------
    FigureError
        For another suffix.
    """
    path = Path(out)
    if path.suffix.lower() not in FIGURE_FORMATS:
        raise FigureError(f"figure file {path}: the suffix must be one of {', '.join(FIGURE_FORMATS)}, "
                         f"got {path.suffix or 'none'!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format=path.suffix.lower()[1:], dpi=_DPI, metadata=_metadata(path.suffix.lower()))
    return path


def _metadata(suffix: str) -> dict:
    """No creation date or tool version in the file: the same runs give the same figure file."""
    return {".png": {"Software": None}, ".svg": {"Date": None, "Creator": None},
            ".pdf": {"CreationDate": None, "Producer": None, "Creator": None}}[suffix]


def plot_runs(runs: Mapping[str, pd.DataFrame]) -> Figure:
    """Joint tracking errors ``q_ref_i - q_i`` [mm] and forces [N] per axis against time, and the
    platform path in the x-y plane against the reference [mm], one colour per run.

    Parameters
    ----------
    runs : mapping of str to pandas.DataFrame
        Legend label -> result with ``time`` [s], ``trajectory.q_ref_1..3``, ``plant.q_1..3`` [m],
        ``controller.force_1..3`` [N]; the path panel needs ``trajectory.x_ref``,
        ``trajectory.y_ref``, ``plant.x``, ``plant.y`` [m] (left out if a run lacks them).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    if not runs:
        raise FigureError("need at least one run, got none")
    for name, df in runs.items():
        require_columns(df, [TIME, *q_ref_columns(), *q_columns(), *force_columns()], f"run {name!r}")
        if len(df) == 0:
            raise FigureError(f"run {name!r} is empty")
    with_path = all(set(_PATH) <= set(df.columns) for df in runs.values())
    fig = _figure(13.0 if with_path else 9.0, 7.5)
    mosaic = [[f"e{i}", f"f{i}"] + (["path"] if with_path else []) for i in AXES]
    ax = fig.subplot_mosaic(mosaic, width_ratios=[1, 1, 1.1] if with_path else None)
    colours = [f"C{k % 10}" for k in range(len(runs))]
    for (name, df), colour in zip(runs.items(), colours):
        t = df[TIME].to_numpy(float)
        e = tracking_errors(df) * _MM
        for i in AXES:
            ax[f"e{i}"].plot(t, e[:, i - 1], lw=0.9, color=colour, label=name)
            ax[f"f{i}"].plot(t, df[f"controller.force_{i}"], lw=0.8, color=colour, label=name)
    for i in AXES:
        ax[f"e{i}"].set_ylabel(f"error {_AXIS[i]} [mm]")
        ax[f"f{i}"].set_ylabel(f"force {_AXIS[i]} [N]")
        for key in (f"e{i}", f"f{i}"):
            ax[key].grid(True, alpha=0.3)
            if i < 3:
                ax[key].tick_params(labelbottom=False)
            else:
                ax[key].set_xlabel("time [s]")
    ax["e1"].set_title("joint tracking error q_ref - q")
    ax["f1"].set_title("actuator force")
    ax["e1"].legend(fontsize="small")
    if with_path:
        first = next(iter(runs.values()))
        p = ax["path"]
        p.plot(first["trajectory.x_ref"] * _MM, first["trajectory.y_ref"] * _MM, "k--", lw=1.2, label="reference")
        for (name, df), colour in zip(runs.items(), colours):
            p.plot(df["plant.x"] * _MM, df["plant.y"] * _MM, lw=0.9, color=colour, label=name)
        p.set_xlabel("x [mm]")
        p.set_ylabel("y [mm]")
        p.set_aspect("equal", adjustable="datalim")
        p.grid(True, alpha=0.3)
        p.legend(fontsize="small")
        p.set_title("platform path")
    return fig


def difference_columns(a: pd.DataFrame, b: pd.DataFrame, failing: Sequence[str] = ()) -> list[str]:
    """The columns :func:`plot_difference` draws by default: the failing ones (at most 6), else the
    actuator positions and forces the two have in common, else their first 6 common columns."""
    if failing:
        return list(failing)[:6]
    common = [c for c in b.columns if c != TIME and c in a.columns]
    tracked = [c for c in (*q_columns(), *force_columns()) if c in common]
    return tracked or common[:6]


def plot_difference(a: pd.DataFrame, b: pd.DataFrame, columns: Sequence[str], labels: Sequence[str] = ("a", "b"),
                    rtol: float = 1e-6, atol: float = 1e-9, units: Mapping[str, str | None] | None = None) -> Figure:
    """Both runs and their difference ``a - b`` per column, the tolerance band
    ``±(atol + rtol·|b|)`` shaded and the samples beyond it marked in red.

    Parameters
    ----------
    a, b : pandas.DataFrame
        The result and the reference, on the same time grid (``time`` [s]).
    columns : sequence of str
        Columns to draw (one row each).
    labels : sequence of str
        Legend labels of ``a`` and ``b``.
    rtol : float
        Relative tolerance [1].
    atol : float
        Absolute tolerance, in each column's unit.
    units : mapping or None
        Column -> unit, for the axis labels.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    if not columns:
        raise FigureError("no column to draw")
    require_columns(a, [TIME, *columns], labels[0])
    require_columns(b, [TIME, *columns], labels[1])
    units = units or {}
    fig = _figure(11.0, 2.2 * len(columns) + 0.6)
    axes = fig.subplots(len(columns), 2, squeeze=False, sharex=True)
    t = b[TIME].to_numpy(float)
    for row, col in zip(axes, columns):
        x, y = a[col].to_numpy(float), b[col].to_numpy(float)
        unit = f" [{units[col]}]" if units.get(col) else ""
        row[0].plot(t, x, lw=1.0, label=labels[0])
        row[0].plot(t, y, "--", lw=1.0, label=labels[1])
        row[0].set_ylabel(f"{col}{unit}", fontsize="small")
        diff = x - y
        allowed = atol + rtol * np.abs(y)
        row[1].fill_between(t, -allowed, allowed, color="0.85", label="tolerance")
        row[1].plot(t, diff, lw=0.9, color="C2", label=f"{labels[0]} - {labels[1]}")
        out = np.abs(diff) > allowed
        if out.any():
            row[1].plot(t[out], diff[out], "o", ms=3, color="red", label=f"beyond ({int(out.sum())} samples)")
        row[1].set_ylabel(f"difference{unit}", fontsize="small")
        row[1].legend(fontsize="x-small", loc="upper right")
        for axis in row:
            axis.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize="small")
    axes[0][0].set_title("both runs")
    axes[0][1].set_title(f"difference (rtol = {rtol:g}, atol = {atol:g})")
    for axis in axes[-1]:
        axis.set_xlabel("time [s]")
    return fig
